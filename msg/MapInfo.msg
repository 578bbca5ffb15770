# One version of a served map.
string name
uint32 version
time created
float32 resolution         # m/cell
uint32 width
uint32 height
geometry_msgs/Pose origin
string job_id
string[] robots
string base_map            # lineage: the version this one refines (NAME@VERSION), empty if built anew
string[] bag_ids           # lineage: the bags this version added
