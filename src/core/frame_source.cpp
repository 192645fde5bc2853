#include "agronav/frame_source.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <vector>

#include <opencv2/videoio.hpp>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {

class ImageFiles : public FrameSource {
 public:
  explicit ImageFiles(std::vector<std::string> paths) : paths_(std::move(paths)) {}

  bool Next(FrameItem& item) override {
    if (next_ >= paths_.size()) return false;
    item = FrameItem{};
    item.index = static_cast<long long>(next_);
    item.source = paths_[next_++];
    try {
      item.bgr = ReadImage(item.source);
    } catch (const InputError& e) {
      item.error = e.what();
    }
    return true;
  }
  long long Total() const override { return static_cast<long long>(paths_.size()); }
  bool IsStream() const override { return false; }

 private:
  std::vector<std::string> paths_;
  size_t next_ = 0;
};

class VideoStream : public FrameSource {
 public:
  VideoStream(cv::VideoCapture capture, std::string name) : capture_(std::move(capture)), name_(std::move(name)) {
    const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    expected_ = !(count > 0) ? -1 : static_cast<long long>(count);
    fps_ = capture_.get(cv::CAP_PROP_FPS);
  }

  bool Next(FrameItem& item) override {
    cv::Mat frame;
    bool ok = false;
    try {
      ok = capture_.read(frame);
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok || frame.empty()) {
      if (read_ == 0) throw InputError(name_ + ": no frame could be decoded (corrupt or empty video)");
      ended_ = true;
      return false;
    }
    item = FrameItem{};
    item.source = name_;
    item.index = read_++;
    try {
      item.bgr = ToBgr8(frame, name_);
    } catch (const InputError& e) {
      item.error = e.what();
    }
    return true;
  }
  long long Total() const override { return expected_; }
  bool IsStream() const override { return true; }
  double Fps() const override { return fps_ > 0 && fps_ < 1000 ? fps_ : 0; }
  std::string EndNote() const override {
    // Only a video read to its end is short; a reader that stopped early is not.
    if (ended_ && expected_ > 0 && read_ < expected_)
      return name_ + ": video ended after " + std::to_string(read_) + " of the " + std::to_string(expected_) +
             " frames its header announces (truncated?)";
    return "";
  }

 private:
  cv::VideoCapture capture_;
  std::string name_;
  long long expected_ = -1;
  long long read_ = 0;
  bool ended_ = false;
  double fps_ = 0;
};

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool HasVideoExtension(const std::string& path) {
  const std::string ext = Lower(fs::path(path).extension().string());
  static const char* kExtensions[] = {".mp4", ".avi", ".mkv", ".mov", ".webm", ".m4v", ".mpg", ".mpeg", ".wmv"};
  return std::any_of(std::begin(kExtensions), std::end(kExtensions), [&](const char* e) { return ext == e; });
}

bool IsCameraIndex(const std::string& input) {
  return !input.empty() && input.size() <= 3 &&
         std::all_of(input.begin(), input.end(), [](unsigned char c) { return std::isdigit(c); });
}

}  // namespace

bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t i_end = i, j_end = j;
      while (i_end < a.size() && std::isdigit(static_cast<unsigned char>(a[i_end]))) ++i_end;
      while (j_end < b.size() && std::isdigit(static_cast<unsigned char>(b[j_end]))) ++j_end;
      // Compare digit runs by value: strip leading zeros, then length, then text.
      std::string da = a.substr(i, i_end - i), db = b.substr(j, j_end - j);
      da.erase(0, std::min(da.find_first_not_of('0'), da.size()));
      db.erase(0, std::min(db.find_first_not_of('0'), db.size()));
      if (da.size() != db.size()) return da.size() < db.size();
      if (da != db) return da < db;
      i = i_end;
      j = j_end;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

namespace {

class FrameRange : public FrameSource {
 public:
  FrameRange(std::unique_ptr<FrameSource> source, long long begin, long long end)
      : source_(std::move(source)), begin_(begin), end_(end) {}
  bool Next(FrameItem& item) override {
    while (source_->Next(item)) {
      if (end_ >= 0 && item.index >= end_) return false;
      if (item.index >= begin_) return true;
    }
    return false;
  }
  long long Total() const override {
    const long long total = source_->Total();
    const long long end = end_ < 0 || total < end_ ? total : end_;
    return std::max(0LL, end - begin_);
  }
  bool IsStream() const override { return source_->IsStream(); }
  double Fps() const override { return source_->Fps(); }
  std::string EndNote() const override { return source_->EndNote(); }

 private:
  std::unique_ptr<FrameSource> source_;
  long long begin_, end_;
};

}  // namespace

std::unique_ptr<FrameSource> OpenFrameRange(std::unique_ptr<FrameSource> source, long long begin, long long end) {
  if (source->IsLive()) throw ConfigError("a frame range needs a file or video source, not a live camera");
  if (begin < 0 || (end >= 0 && end < begin))
    throw ConfigError("frame range [" + std::to_string(begin) + ", " + std::to_string(end) + "): not a range");
  return std::make_unique<FrameRange>(std::move(source), begin, end);
}

std::unique_ptr<FrameSource> OpenFrameSource(const std::string& input) {
  if (IsCameraIndex(input) && !fs::exists(input)) {
    auto camera = std::make_shared<cv::VideoCapture>(std::stoi(input));
    if (!camera->isOpened()) throw InputError("camera " + input + ": cannot open (no such device or busy)");
    return OpenLiveSource([camera](cv::Mat& frame) { return camera->read(frame) ? Grab::kFrame : Grab::kNone; },
                          "camera:" + input);
  }
  std::error_code ec;
  if (!fs::exists(input, ec)) throw InputError(input + ": no such file or directory");
  if (fs::is_directory(input, ec)) {
    std::vector<std::string> paths;
    for (const auto& entry : fs::directory_iterator(input, ec))
      if (entry.is_regular_file() && HasImageExtension(entry.path().string())) paths.push_back(entry.path().string());
    if (ec) throw InputError(input + ": cannot list directory (" + ec.message() + ")");
    if (paths.empty()) throw InputError(input + ": directory has no images (.jpg, .jpeg, .png, .bmp, .tif, .webp)");
    std::sort(paths.begin(), paths.end(), NaturalLess);
    return std::make_unique<ImageFiles>(std::move(paths));
  }
  if (HasVideoExtension(input)) {
    cv::VideoCapture video;
    try {
      video.open(input, cv::CAP_FFMPEG);  // files: FFmpeg only (the other backends only add noise and leaks)
    } catch (const cv::Exception&) {
    }
    if (!video.isOpened()) throw InputError(input + ": cannot open video (corrupt file or unsupported codec)");
    return std::make_unique<VideoStream>(std::move(video), input);
  }
  return std::make_unique<ImageFiles>(std::vector<std::string>{input});
}

}  // namespace agronav
