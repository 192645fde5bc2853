// Frames from an image file, a directory of images, a video file or a camera.
// A bad item inside a batch (a corrupt image in a directory) is reported as
// an item with an error and the batch goes on; an input that cannot be opened
// at all throws InputError.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace agronav {

struct FrameItem {
  std::string source;  // file path, or "video.mp4" / "camera:0" for streams
  long long index = 0; // 0-based position in the input
  cv::Mat bgr;         // 8-bit BGR; empty when error is set
  std::string error;   // why this item could not be read
};

// Not thread-safe: one reader per source (Next advances a decoder).
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Fills `item` with the next frame; false at the end.
  virtual bool Next(FrameItem& item) = 0;
  // Number of items, or -1 when unknown (camera).
  virtual long long Total() const = 0;
  // Whether the frames form one stream (video, camera) rather than files.
  virtual bool IsStream() const = 0;
  // Frames per second of a stream (0 when unknown).
  virtual double Fps() const { return 0; }
  // A note on how the input ended, e.g. a video shorter than its header says.
  virtual std::string EndNote() const { return ""; }
};

// "7" opens camera 7; a directory, its images in natural order ("2.jpg"
// before "10.jpg"); a video extension, the video; anything else, one image.
std::unique_ptr<FrameSource> OpenFrameSource(const std::string& input);

// Natural ordering of file names: digit runs compare as numbers.
bool NaturalLess(const std::string& a, const std::string& b);

}  // namespace agronav
