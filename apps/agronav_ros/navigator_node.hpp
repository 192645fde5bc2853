// The ROS 1 node over one Navigator: images in (always the newest: queue 1),
// the navigator's JSON record, the annotated frame and, when asked, the
// velocity command out; a watchdog that stops the vehicle when the camera
// goes quiet ("no frames").
//
//   subscribes  image               sensor_msgs/Image, raw (remap it: image:=/camera/image_raw)
//   publishes   agronav/nav         std_msgs/String: one results.jsonl record per frame
//               agronav/annotated   sensor_msgs/Image (bgr8), while someone listens
//               cmd_vel             geometry_msgs/Twist, with ~publish_cmd_vel only
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include "agronav/navigator.hpp"
#include "node_parameters.hpp"
#include "velocity_command.hpp"

namespace agronav::ros_node {

class NavigatorNode {
 public:
  // Throws ConfigError / InputError (the models are loaded here).
  NavigatorNode(ros::NodeHandle& node, const Parameters& parameters);

 private:
  void OnImage(const sensor_msgs::ImageConstPtr& message);
  void OnWatchdog(const ros::TimerEvent&);
  void Publish(const NavState& state, const std_msgs::Header& header);

  NodeOptions options_;
  Navigator navigator_;
  VelocityCommand velocity_;
  ros::Subscriber images_;
  ros::Publisher records_, annotated_, cmd_vel_;
  ros::Timer watchdog_;
  std::string source_;
  long long frames_ = 0, refused_ = 0;
  // The navigator's clock is the images' stamps; a stall is measured on the
  // node's clock since the last image arrived.
  std::optional<double> last_stamp_;
  ros::Time last_arrival_;
  bool stalled_ = false;
};

}  // namespace agronav::ros_node
