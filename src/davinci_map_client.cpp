// davinci_map_client: runs on a robot. Fetches a DAvinCi map (or the section around a pose) from the
// server once, again whenever /davinci/map_updated announces a new version of it, and republishes it
// latched as `map` (+ `map_metadata`) for the robot's own navigation stack, exactly as map_server
// would. The server's master URI is the robot's ROS_MASTER_URI (one master for the team).
//
// Parameters (private): map_name (default "building"), center_x, center_y, radius (metres; radius 0
// = the whole map), frame_id (default "map"), retry_period (s, while the server has no map).
#include <davinci/GetMapSection.h>
#include <davinci/MapInfo.h>
#include <nav_msgs/MapMetaData.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>

#include <cstdio>
#include <string>

class MapClient {
 public:
  MapClient() : private_nh_("~") {
    private_nh_.param<std::string>("map_name", map_name_, "building");
    private_nh_.param("center_x", center_x_, 0.0);
    private_nh_.param("center_y", center_y_, 0.0);
    private_nh_.param("radius", radius_, 0.0);
    private_nh_.param<std::string>("frame_id", frame_id_, "map");
    double retry_period;
    private_nh_.param("retry_period", retry_period, 2.0);

    map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
    metadata_pub_ = nh_.advertise<nav_msgs::MapMetaData>("map_metadata", 1, true);
    section_ = nh_.serviceClient<davinci::GetMapSection>("/davinci/get_map_section");
    updated_sub_ = nh_.subscribe("/davinci/map_updated", 10, &MapClient::onMapUpdated, this);
    // Until the first map arrives, keep asking: the server may start later or have no map yet.
    retry_timer_ = nh_.createTimer(ros::Duration(retry_period), &MapClient::onRetry, this);
  }

 private:
  bool fetch() {
    davinci::GetMapSection call;
    call.request.map_name = map_name_;
    call.request.version = 0;  // the latest
    if (radius_ > 0) {
      call.request.x = center_x_ - radius_;
      call.request.y = center_y_ - radius_;
      call.request.width = 2 * radius_;
      call.request.height = 2 * radius_;
    }
    if (!section_.call(call)) {
      ROS_WARN_THROTTLE(10, "davinci_map_client: /davinci/get_map_section is not available yet");
      return false;
    }
    if (!call.response.success) {
      ROS_WARN_THROTTLE(10, "davinci_map_client: server says: %s", call.response.message.c_str());
      return false;
    }
    nav_msgs::OccupancyGrid& grid = call.response.map;
    grid.header.frame_id = frame_id_;
    map_pub_.publish(grid);
    metadata_pub_.publish(grid.info);
    have_map_ = true;
    // The server's message names the map, its version and its size in cells.
    ROS_INFO("davinci_map_client: received %s at %.3f m/cell; published on %s",
             call.response.message.c_str(), grid.info.resolution, map_pub_.getTopic().c_str());
    return true;
  }

  void onMapUpdated(const davinci::MapInfo& info) {
    if (info.name == map_name_) {
      fetch();
    }
  }

  void onRetry(const ros::TimerEvent&) {
    if (!have_map_) {
      fetch();
    }
  }

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  ros::Publisher map_pub_;
  ros::Publisher metadata_pub_;
  ros::ServiceClient section_;
  ros::Subscriber updated_sub_;
  ros::Timer retry_timer_;
  std::string map_name_;
  std::string frame_id_;
  double center_x_ = 0, center_y_ = 0, radius_ = 0;
  bool have_map_ = false;
};

int main(int argc, char** argv) {
  // Line-buffered even into a log file or a pipe (roslaunch output="log"), so each received map
  // shows when it arrives, not when the buffer fills.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  ros::init(argc, argv, "davinci_map_client");
  MapClient client;
  ros::spin();
  return 0;
}
