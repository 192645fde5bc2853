// When the vehicle must stop: a person or a vehicle in its path, the end of
// the row ahead (the headland), the lane lost, no frames arriving.
//
// The path is the corridor ahead in the image: the lane between its two
// lines, widened by a margin on each side (the vehicle is wider than the
// soil between its rows), from the bottom of the frame up to the lookahead
// (metres on the ground with a calibrated camera, else a share of the way to
// the lane's vanishing point). A frame's segmentation is read inside it:
// people and vehicles there are hazards; vegetation that ends inside it is
// the end of the row (people and vehicles count where they stand: their
// lowest pixels). StopMonitor turns the frames' observations into a
// decision over time: a hazard must be seen in consecutive frames (one
// noisy frame does not stop the vehicle) and must be gone for clear_s before
// it lets the vehicle on; the end of the row holds until Reset.
//
// No torch here: the labels come from whatever segmented the frame.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/ground_steering.hpp"
#include "agronav/lane.hpp"

namespace agronav {

enum class StopReason { kHumanInPath, kVehicleInPath, kEndOfRow, kLaneLost, kNoFrames };
// "human in path" | "vehicle in path" | "end of row" | "lane lost" | "no frames"
std::string ToString(StopReason reason);

struct StopOptions {
  bool enabled = true;  // false: only lane lost and no frames stop the vehicle
  // The corridor: the lane widened by this share of its width on each side.
  double corridor_margin = 0.25;
  // How far ahead to look: on the ground (a calibrated camera) ...
  double lookahead_m = 5.0;
  // ... or, uncalibrated, this share of the way from the bottom of the frame
  // to the lane's vanishing point (the top of the frame for parallel lines).
  double lookahead_fraction = 0.5;
  // A hazard: a person (or a vehicle) of at least this many connected
  // pixels whose lowest row, where it stands on the ground, overlaps the
  // corridor (its body may rise above the corridor's far row).
  int min_hazard_pixels = 20;
  // Consecutive frames with a hazard before the stop; seconds without one
  // before the vehicle may go on.
  int hazard_frames = 2;
  double clear_s = 1.0;
  // End of the row: the corridor's vegetation, near-to-far in `row_bands`
  // bands, falls below `row_end_ratio` of the nearest bands' cover and stays
  // there to the lookahead, those bands mostly soil (a bare headland, not a
  // person or a vehicle in front of the rows), while the nearest bands have
  // at least `min_row_cover` (the vehicle is still in the rows) and no
  // hazard hides the view; in `row_end_frames` consecutive frames. A grassed headland is vegetation to
  // the segmentation and is not seen as the end.
  int row_bands = 8;
  double row_end_ratio = 0.2;
  double min_row_cover = 0.05;
  int row_end_frames = 3;
  // No frame for this long (a live camera): stop with "no frames".
  double no_frames_s = 1.0;

  // Throws ConfigError naming the field, the value and the rule.
  void Validate() const;
};

// The corridor ahead in frame pixels: a quadrilateral, bottom-left,
// bottom-right, far-right, far-left.
struct PathCorridor {
  std::array<Point, 4> corners;
  double far_y = 0;  // the image row of the lookahead
};

// The corridor of a lane in a frame of `size`; with `camera`, its lookahead
// is options.lookahead_m on the ground. Nothing when the lane's lines do not
// reach the bottom part of the frame.
std::optional<PathCorridor> CorridorOf(const LaneBoundaries& lane, ImageSize size, const StopOptions& options,
                                       const CameraCalibration* camera = nullptr);

// What a frame's segmentation shows inside the corridor.
struct PathObservation {
  long long corridor_pixels = 0;
  long long human_pixels = 0;    // of the people standing in the corridor
  long long vehicle_pixels = 0;  // of the vehicles standing in it
  std::vector<double> vegetation_cover;  // per band, near to far
  bool human = false;                    // over the hazard thresholds
  bool vehicle = false;
  bool rows_end = false;                 // the vegetation ends inside the corridor
};

// labels: adaptation classes (classes.hpp), CV_8UC1 of the frame's size.
PathObservation ObservePath(const cv::Mat& labels, const PathCorridor& corridor, const StopOptions& options);

// Not thread-safe: one monitor per camera, updated in frame order.
class StopMonitor {
 public:
  explicit StopMonitor(StopOptions options = {});

  // The stop for this frame, or nothing. observation: the frame's path
  // (nothing when it has no corridor); lane_lost: the lane tracker has no
  // lane (lost, or not found yet).
  std::optional<StopReason> Update(double timestamp_s, const std::optional<PathObservation>& observation,
                                   bool lane_lost);
  // Forgets the hazards and the end of the row (e.g. after the turn into the next row).
  void Reset();

  const StopOptions& options() const { return options_; }

 private:
  struct Hazard {
    int frames = 0;            // consecutive frames seen
    bool active = false;
    double last_seen_s = 0;
    void Update(bool seen, double t, const StopOptions& o);
  };

  StopOptions options_;
  Hazard human_, vehicle_;
  int row_end_frames_ = 0;
  bool end_of_row_ = false;
};

}  // namespace agronav
