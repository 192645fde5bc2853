// An image message as the navigator's 8-bit BGR frame, checked first: a
// message whose encoding the node cannot read, or whose data do not hold
// its height x step bytes, is refused with the reason (never read past).
#pragma once

#include <string>

#include <opencv2/core.hpp>
#include <sensor_msgs/Image.h>

namespace agronav::ros_node {

struct DecodedImage {
  cv::Mat bgr;          // empty when refused
  std::string problem;  // why it was refused, else empty
};

// Encodings: bgr8, rgb8, bgra8, rgba8, mono8 (the frame is a copy).
DecodedImage BgrFromMessage(const sensor_msgs::Image& message);

}  // namespace agronav::ros_node
