// A video file that appears only when complete: frames go to a partial file
// that keeps the container's extension (the encoder picks the format by it),
// renamed onto the final name by Commit(); an uncommitted one is removed.
//
// The container follows the extension:
//   .avi   Motion JPEG (quality 85) by OpenCV's own writer: every frame is
//          on disk once the next 32 KiB block is, so after a kill the partial
//          file plays up to its last frame or two (FFmpeg-based players read
//          it without its index). The run's annotated log uses it: about 90 KB
//          a 640x360 frame, three times mp4v's.
//   other  MPEG-4 (mp4v) through FFmpeg: nothing plays before Commit (the
//          index comes last, and FFmpeg writes in 256 KiB blocks).
#pragma once

#include <string>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace agronav {

// Not thread-safe: one writer, frames in order.
class AtomicVideoWriter {
 public:
  // At `fps` (10 when not positive); opened with the first frame's size.
  AtomicVideoWriter(std::string path, double fps);
  ~AtomicVideoWriter();
  AtomicVideoWriter(const AtomicVideoWriter&) = delete;
  AtomicVideoWriter& operator=(const AtomicVideoWriter&) = delete;

  // Throws OutputError when the writer cannot open or the size changes.
  void Write(const cv::Mat& frame);
  // Renames the finished file into place; false when no frame was written.
  bool Commit();
  const std::string& path() const { return path_; }
  // Where the frames go until Commit: "<dir>/.<stem>.partial<ext>".
  static std::string PartialPath(const std::string& path);

 private:
  std::string path_;
  std::string partial_;
  double fps_;
  bool motion_jpeg_;
  cv::VideoWriter writer_;
  cv::Size size_;
  bool committed_ = false;
};

}  // namespace agronav
