#include "navigator_node.hpp"

#include <cv_bridge/cv_bridge.h>
#include <std_msgs/String.h>

#include "agronav/annotate.hpp"
#include "agronav/error.hpp"
#include "agronav/results.hpp"
#include "image_message.hpp"

namespace agronav::ros_node {

NavigatorNode::NavigatorNode(ros::NodeHandle& node, const Parameters& parameters)
    : options_(parameters.node),
      navigator_(parameters.navigator),
      velocity_(options_.speed_mps, options_.lookahead_m) {
  records_ = node.advertise<std_msgs::String>("agronav/nav", 10);
  annotated_ = node.advertise<sensor_msgs::Image>("agronav/annotated", 1);
  if (options_.publish_cmd_vel) cmd_vel_ = node.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  images_ = node.subscribe("image", 1, &NavigatorNode::OnImage, this, ros::TransportHints().tcpNoDelay());
  source_ = "ros:" + images_.getTopic();
  watchdog_ = node.createTimer(ros::Duration(1.0 / options_.watchdog_hz), &NavigatorNode::OnWatchdog, this);
  ROS_INFO("agronav: %s -> agronav/nav, agronav/annotated%s; tracking %s", images_.getTopic().c_str(),
           options_.publish_cmd_vel ? ", cmd_vel" : "", ToString(navigator_.options().tracking).c_str());
}

void NavigatorNode::OnImage(const sensor_msgs::ImageConstPtr& message) {
  const DecodedImage image = BgrFromMessage(*message);
  if (!image.problem.empty()) {
    ++refused_;
    // Each of the first few, then at most one line every 5 s.
    if (refused_ <= 10) ROS_WARN("agronav: image skipped (%lld so far): %s", refused_, image.problem.c_str());
    else ROS_WARN_THROTTLE(5, "agronav: image skipped (%lld so far): %s", refused_, image.problem.c_str());
    return;
  }
  const double stamp = message->header.stamp.isZero() ? ros::Time::now().toSec() : message->header.stamp.toSec();
  if (last_stamp_ && stamp <= *last_stamp_) {
    ROS_WARN("agronav: image stamps went back (%.3f after %.3f s): the track starts again", stamp, *last_stamp_);
    navigator_.Reset();
  }
  last_stamp_ = stamp;
  last_arrival_ = ros::Time::now();
  stalled_ = false;
  try {
    Publish(navigator_.tracking() ? navigator_.Update(image.bgr, stamp) : navigator_.Still(image.bgr), message->header);
  } catch (const Error& e) {
    ROS_ERROR("agronav: frame %lld: %s", frames_, e.what());
  }
  ++frames_;
}

void NavigatorNode::OnWatchdog(const ros::TimerEvent&) {
  if (!last_stamp_) return;  // nothing to drive on yet, nothing moving
  const double quiet = (ros::Time::now() - last_arrival_).toSec();
  if (quiet < navigator_.options().stops.no_frames_s) return;
  const NavState state = navigator_.Missing(*last_stamp_ + quiet);
  if (!stalled_) {
    ROS_WARN("agronav: no image for %.1f s: stop", quiet);
    std_msgs::Header header;
    header.stamp = ros::Time::now();
    Publish(state, header);
    stalled_ = true;
  } else if (options_.publish_cmd_vel) {
    cmd_vel_.publish(VelocityCommand::Zero());
  }
}

void NavigatorNode::Publish(const NavState& state, const std_msgs::Header& header) {
  std_msgs::String record;
  record.data = ResultRecordJson(source_, frames_, state);
  records_.publish(record);
  if (options_.publish_cmd_vel) cmd_vel_.publish(velocity_.Update(state));
  if (annotated_.getNumSubscribers() > 0 && !state.frame.overlay.empty())
    annotated_.publish(cv_bridge::CvImage(header, "bgr8", DrawState(state)).toImageMsg());
}

}  // namespace agronav::ros_node
