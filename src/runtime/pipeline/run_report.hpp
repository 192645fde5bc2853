// The report.html of `agronav run`: gathered frame by frame as the run goes,
// written at its end. Its memory stays bounded on a camera that runs for
// hours: the curves keep every k-th frame (k doubling as they fill), the
// state changes are kept whole up to a cap, and a few key frames as pictures.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/navigator.hpp"
#include "agronav/runner.hpp"

namespace agronav {

class RunReport {
 public:
  // over_time: the frames are a tracked sequence (x axis in seconds),
  // otherwise stills (x axis: the image's index).
  explicit RunReport(bool over_time);

  // Whether this frame's picture belongs in the report: the first frame, and
  // the first of each stop, up to a handful.
  bool WantsPicture(const NavState& state) const;
  // A processed frame; `picture`: its annotated drawing when WantsPicture
  // said so (asked before this call), else empty.
  void AddFrame(const std::string& source, long long index, const NavState& state, const cv::Mat& picture);
  // A camera that gave no frame in time (a "no frames" stop).
  void AddMissing(const NavState& state);

  void Write(const std::string& path, const RunSummary& summary, const std::string& input,
             const Navigator& navigator) const;

 private:
  struct Point {
    double x;
    double frame_offset, tracked_offset, frame_heading, tracked_heading;  // NaN: none
    double confidence, cross_track_m, total_ms;
  };
  struct Picture {
    cv::Mat image;
    std::string caption;
  };
  void AddState(double x, const NavState& state);
  void AddPoint(const Point& point);

  bool over_time_;
  long long seen_ = 0;  // frames offered to the curves
  long long stride_ = 1;
  std::vector<Point> points_;
  std::vector<double> state_starts_;
  std::vector<std::string> states_;
  bool states_truncated_ = false;
  double last_x_ = 0;
  std::vector<Picture> pictures_;
  std::vector<std::string> no_lane_;  // stills without a lane (the first few)
  long long no_lane_count_ = 0;
  std::vector<std::pair<std::string, long long>> stops_;  // reason -> how many stops began
  bool has_ground_ = false;
};

}  // namespace agronav
