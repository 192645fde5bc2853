#include "image_message.hpp"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

namespace agronav::ros_node {
namespace {

struct Encoding {
  const char* name;
  int channels;
  int to_bgr;  // cv::cvtColor code, -1: already BGR
};

constexpr Encoding kEncodings[] = {
    {"bgr8", 3, -1},
    {"rgb8", 3, cv::COLOR_RGB2BGR},
    {"bgra8", 4, cv::COLOR_BGRA2BGR},
    {"rgba8", 4, cv::COLOR_RGBA2BGR},
    {"mono8", 1, cv::COLOR_GRAY2BGR},
};

}  // namespace

DecodedImage BgrFromMessage(const sensor_msgs::Image& m) {
  const Encoding* encoding = nullptr;
  for (const Encoding& e : kEncodings)
    if (m.encoding == e.name) encoding = &e;
  if (!encoding)
    return {{}, fmt::format("encoding '{}' is not one of bgr8, rgb8, bgra8, rgba8, mono8", m.encoding)};
  if (m.width == 0 || m.height == 0) return {{}, fmt::format("empty image ({}x{})", m.width, m.height)};
  const size_t row_bytes = static_cast<size_t>(m.width) * encoding->channels;
  if (m.step < row_bytes)
    return {{}, fmt::format("step {} is shorter than a row of {} {} pixels ({} bytes)", m.step, m.width, m.encoding,
                            row_bytes)};
  const size_t needed = static_cast<size_t>(m.step) * m.height;
  if (m.data.size() < needed)
    return {{}, fmt::format("{} bytes of data for {} rows of step {} ({} bytes)", m.data.size(), m.height, m.step, needed)};
  const cv::Mat view(static_cast<int>(m.height), static_cast<int>(m.width), CV_8UC(encoding->channels),
                     const_cast<std::uint8_t*>(m.data.data()), m.step);
  DecodedImage out;
  if (encoding->to_bgr < 0) out.bgr = view.clone();
  else cv::cvtColor(view, out.bgr, encoding->to_bgr);
  return out;
}

}  // namespace agronav::ros_node
