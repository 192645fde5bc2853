// agronav_ros: the ROS 1 node (navigator_node.hpp). Parameters: ~config (a
// run.yaml), ~threads, ~publish_cmd_vel, ~speed_mps, ~lookahead_m,
// ~watchdog_hz and any key of configs/run.yaml (node_parameters.hpp).
//
//   rosrun agronav agronav_ros image:=/camera/image_raw _config:=configs/run.yaml
//   roslaunch apps/agronav_ros/launch/agronav.launch image:=/camera/image_raw
#include <cstdio>

#include <ros/ros.h>

#include "agronav/error.hpp"
#include "agronav/process.hpp"
#include "navigator_node.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "agronav");
  ros::NodeHandle node;
  try {
    XmlRpc::XmlRpcValue own;
    ros::param::get(ros::this_node::getName(), own);
    const agronav::ros_node::Parameters parameters =
        agronav::ros_node::ReadParameters(own, ros::this_node::getName());
    // Before the models load (process.hpp).
    agronav::ProcessOptions process;
    process.threads = parameters.node.threads;
    const agronav::ProcessSettings settings = agronav::SetUpProcess(process);
    ROS_INFO("agronav: %s, %d threads", settings.report.c_str(), settings.threads);
    agronav::ros_node::NavigatorNode navigator(node, parameters);
    ros::spin();
  } catch (const agronav::Error& e) {
    ROS_FATAL("agronav: %s", e.what());
    std::fprintf(stderr, "agronav_ros: %s\n", e.what());
    return 2;
  }
  return 0;
}
