# How a robot's proxy is doing driving the nav_msgs/Path last received on /<robot>/plan.
uint8 IDLE=0
uint8 FOLLOWING=1
uint8 REACHED=2
uint8 STOPPED=3
Header header
uint8 state
string state_name
float32 progress            # fraction of the path's length behind the robot
float32 distance_remaining  # metres along the path still to go
float32 distance_to_goal    # metres, straight line
geometry_msgs/Pose2D pose   # dead-reckoned pose in the path's frame
string message              # why it stopped (bump, cliff, lost link, operator) or what it does
