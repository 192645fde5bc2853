// A live source: a grabber thread keeps the newest frame (frame_source.hpp).
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "agronav/error.hpp"
#include "agronav/frame_source.hpp"
#include "agronav/image_io.hpp"

namespace agronav {
namespace {

class LiveSource : public FrameSource {
 public:
  LiveSource(std::function<Grab(cv::Mat&)> grab, std::string name)
      : grab_(std::move(grab)), name_(std::move(name)), start_(std::chrono::steady_clock::now()), thread_([this] { Loop(); }) {}

  ~LiveSource() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    arrived_.notify_all();
    thread_.join();
  }

  bool Next(FrameItem& item) override {
    for (;;) {
      const Wait w = NextWithin(item, 3600);
      if (w != Wait::kTimeout) return w == Wait::kFrame;
    }
  }

  Wait NextWithin(FrameItem& item, double timeout_s) override {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!arrived_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return fresh_ || ended_; }))
      return Wait::kTimeout;
    if (!fresh_) return Wait::kEnd;
    fresh_ = false;
    item = FrameItem{};
    item.source = name_;
    item.index = newest_index_;
    item.capture_s = newest_time_;
    try {
      item.bgr = ToBgr8(newest_, name_);
    } catch (const InputError& e) {
      item.error = e.what();
    }
    return Wait::kFrame;
  }

  long long Total() const override { return -1; }
  bool IsStream() const override { return true; }
  bool IsLive() const override { return true; }
  long long Dropped() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

 private:
  void Loop() {
    for (long long grabbed = 0;;) {
      cv::Mat frame;
      Grab g = Grab::kNone;
      try {
        g = grab_(frame);
      } catch (const cv::Exception&) {
        g = Grab::kNone;
      }
      const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stop_) return;
        if (g == Grab::kEnd) {
          ended_ = true;
        } else if (g == Grab::kFrame && !frame.empty()) {
          if (fresh_) ++dropped_;  // the one waiting was never taken
          newest_ = frame;
          newest_index_ = grabbed++;
          newest_time_ = now;
          fresh_ = true;
        }
      }
      if (g == Grab::kEnd) {
        arrived_.notify_all();
        return;
      }
      if (g == Grab::kFrame) arrived_.notify_all();
      else std::this_thread::sleep_for(std::chrono::milliseconds(10));  // a camera that gives nothing: do not spin
    }
  }

  std::function<Grab(cv::Mat&)> grab_;
  std::string name_;
  std::chrono::steady_clock::time_point start_;
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  cv::Mat newest_;
  long long newest_index_ = 0;
  double newest_time_ = 0;
  bool fresh_ = false, ended_ = false, stop_ = false;
  long long dropped_ = 0;
  std::thread thread_;  // last: starts once everything above exists
};

}  // namespace

std::unique_ptr<FrameSource> OpenLiveSource(std::function<Grab(cv::Mat&)> grab, std::string name) {
  return std::make_unique<LiveSource>(std::move(grab), std::move(name));
}

}  // namespace agronav
