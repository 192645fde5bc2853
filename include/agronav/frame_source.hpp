// Frames from an image file, a directory of images, a video file or a camera.
// A bad item inside a batch (a corrupt image in a directory) is reported as
// an item with an error and the batch goes on; an input that cannot be opened
// at all throws InputError.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace agronav {

struct FrameItem {
  std::string source;  // file path, or "video.mp4" / "camera:0" for streams
  long long index = 0; // 0-based position in the input
  cv::Mat bgr;         // 8-bit BGR; empty when error is set
  std::string error;   // why this item could not be read
  double capture_s = -1;  // live sources: when it was captured (seconds since the source opened)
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

  // Live sources (cameras) run on their own clock: Next gives the newest
  // frame, frames replaced by a newer one before they were taken are
  // dropped (and counted), and NextWithin waits a bounded time.
  virtual bool IsLive() const { return false; }
  virtual long long Dropped() const { return 0; }
  enum class Wait { kFrame, kEnd, kTimeout };
  // The next frame within timeout_s (live sources; the others never time out).
  virtual Wait NextWithin(FrameItem& item, double timeout_s) {
    (void)timeout_s;
    return Next(item) ? Wait::kFrame : Wait::kEnd;
  }
};

// What a live source's grab function returns.
enum class Grab { kFrame, kNone, kEnd };  // a frame; none this time (retried); the source ended

// A live source over `grab` (called on a thread of its own until kEnd or
// destruction; it may block until a frame arrives): always the newest frame,
// the stale ones dropped. Cameras open as one of these.
std::unique_ptr<FrameSource> OpenLiveSource(std::function<Grab(cv::Mat&)> grab, std::string name);

// "7" opens camera 7; a directory, its images in natural order ("2.jpg"
// before "10.jpg"); a video extension, the video; anything else, one image.
std::unique_ptr<FrameSource> OpenFrameSource(const std::string& input);

// The items [begin, end) of a file or video source (end -1: to its end),
// keeping their positions as `index`: one drive split by time, its first
// part to learn from and the rest to check on (agronav adapt). Not for live
// sources (ConfigError); begin past the end gives no items.
std::unique_ptr<FrameSource> OpenFrameRange(std::unique_ptr<FrameSource> source, long long begin, long long end);

// Natural ordering of file names: digit runs compare as numbers.
bool NaturalLess(const std::string& a, const std::string& b);

}  // namespace agronav
