// A video file that appears only when complete: frames go to a partial file
// that keeps the container's extension (the encoder picks the format by it),
// renamed onto the final name by Commit(); an uncommitted one is removed.
#pragma once

#include <string>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace agronav {

// Not thread-safe: one writer, frames in order.
class AtomicVideoWriter {
 public:
  // mp4v at `fps` (10 when not positive); opened with the first frame's size.
  AtomicVideoWriter(std::string path, double fps);
  ~AtomicVideoWriter();
  AtomicVideoWriter(const AtomicVideoWriter&) = delete;
  AtomicVideoWriter& operator=(const AtomicVideoWriter&) = delete;

  // Throws OutputError when the writer cannot open or the size changes.
  void Write(const cv::Mat& frame);
  // Renames the finished file into place; false when no frame was written.
  bool Commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string partial_;
  double fps_;
  cv::VideoWriter writer_;
  cv::Size size_;
  bool committed_ = false;
};

}  // namespace agronav
