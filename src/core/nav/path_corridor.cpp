// The corridor ahead and what the segmentation shows inside it (stops.hpp).
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "agronav/camera.hpp"
#include "agronav/classes.hpp"
#include "agronav/error.hpp"
#include "agronav/stops.hpp"

namespace agronav {
namespace {

// x of a line at image row y; nothing for a line too close to horizontal to
// bound a lane.
std::optional<double> XAt(const Line& line, double y) {
  const double dy = line.p2.y - line.p1.y;
  if (std::abs(dy) < 1e-6 * (std::abs(line.p2.x - line.p1.x) + 1)) return std::nullopt;
  return line.p1.x + (y - line.p1.y) * (line.p2.x - line.p1.x) / dy;
}

// The image row (of a frame of `size`) that sees the ground `distance_m`
// ahead of a calibrated camera; the ideal camera of its intrinsics (the
// distortion moves a row near the image centre little).
std::optional<double> RowAhead(const CameraCalibration& camera, double distance_m, ImageSize size) {
  const auto p = PinholeCamera(camera.IdealPose(), camera.image).Project(0, distance_m, 0);
  if (!p) return std::nullopt;
  return p->y * size.height / camera.image.height;
}

}  // namespace

void StopOptions::Validate() const {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    throw ConfigError(fmt::format("stops.{} = {}: {}", field, value, rule));
  };
  if (!(corridor_margin >= 0 && corridor_margin <= 2)) fail("corridor_margin", corridor_margin, "must be in [0, 2]");
  if (!(lookahead_m > 0)) fail("lookahead_m", lookahead_m, "must be > 0");
  if (!(lookahead_fraction > 0 && lookahead_fraction <= 1))
    fail("lookahead_fraction", lookahead_fraction, "must be in (0, 1]");
  if (min_hazard_pixels < 1) fail("min_hazard_pixels", min_hazard_pixels, "must be >= 1");
  if (hazard_frames < 1) fail("hazard_frames", hazard_frames, "must be >= 1");
  if (!(clear_s >= 0)) fail("clear_s", clear_s, "must be >= 0");
  if (row_bands < 4) fail("row_bands", row_bands, "must be >= 4");
  if (!(row_end_ratio > 0 && row_end_ratio < 1)) fail("row_end_ratio", row_end_ratio, "must be in (0, 1)");
  if (!(min_row_cover > 0 && min_row_cover < 1)) fail("min_row_cover", min_row_cover, "must be in (0, 1)");
  if (row_end_frames < 1) fail("row_end_frames", row_end_frames, "must be >= 1");
  if (!(no_frames_s > 0)) fail("no_frames_s", no_frames_s, "must be > 0");
}

std::optional<PathCorridor> CorridorOf(const LaneBoundaries& lane, ImageSize size, const StopOptions& options,
                                       const CameraCalibration* camera) {
  const double bottom = size.height - 1;
  const auto left_b = XAt(lane.left, bottom), right_b = XAt(lane.right, bottom);
  if (!left_b || !right_b || *right_b <= *left_b) return std::nullopt;
  // Where the lane's lines meet (its vanishing point); the top of the frame
  // when they do not meet above the bottom row.
  double vanishing_y = 0;
  const auto left_t = XAt(lane.left, 0), right_t = XAt(lane.right, 0);
  const double width_b = *right_b - *left_b, width_t = *right_t - *left_t;
  if (width_t < width_b) vanishing_y = std::max(0.0, bottom - bottom * width_b / (width_b - width_t));
  double far_y = bottom - options.lookahead_fraction * (bottom - vanishing_y);
  if (camera) {
    const auto row = RowAhead(*camera, options.lookahead_m, size);
    far_y = row ? *row : vanishing_y;
  }
  // Never beyond the vanishing point, where the corridor has no width, nor
  // above the frame.
  far_y = std::max({far_y, 0.0, vanishing_y + 0.02 * (bottom - vanishing_y)});
  if (far_y > bottom - 2) return std::nullopt;
  const double left_f = *XAt(lane.left, far_y), right_f = *XAt(lane.right, far_y);
  const double m_b = options.corridor_margin * width_b, m_f = options.corridor_margin * (right_f - left_f);
  PathCorridor c;
  c.corners = {Point{*left_b - m_b, bottom}, Point{*right_b + m_b, bottom}, Point{right_f + m_f, far_y},
               Point{left_f - m_f, far_y}};
  c.far_y = far_y;
  return c;
}

namespace {

// The corridor's left and right edges at row y (linear between its corners).
std::pair<double, double> EdgesAt(const PathCorridor& c, double y) {
  const auto& [bl, br, fr, fl] = c.corners;
  const double s = (bl.y - y) / std::max(1e-9, bl.y - c.far_y);
  return {bl.x + s * (fl.x - bl.x), br.x + s * (fr.x - br.x)};
}

// Pixels of the objects of class `label` that stand in the corridor: each
// connected object of at least min_pixels whose lowest row (where it meets
// the ground) overlaps the corridor. A tall object rises above the
// corridor's far row when it stands inside the lookahead; its foot decides.
long long PixelsStandingIn(const cv::Mat& labels, std::uint8_t label, const PathCorridor& c, int min_pixels) {
  const cv::Mat mask = labels == label;
  if (cv::countNonZero(mask) < min_pixels) return 0;  // the usual frame: nothing to label
  cv::Mat ids, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, ids, stats, centroids, 8, CV_32S);
  long long pixels = 0;
  for (int k = 1; k < n; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < min_pixels) continue;
    const int y = stats.at<int>(k, cv::CC_STAT_TOP) + stats.at<int>(k, cv::CC_STAT_HEIGHT) - 1;
    if (y < c.far_y || y > c.corners[0].y) continue;
    const int left = stats.at<int>(k, cv::CC_STAT_LEFT), right = left + stats.at<int>(k, cv::CC_STAT_WIDTH) - 1;
    int x0 = right + 1, x1 = left - 1;  // the object's extent on its lowest row
    const int* row = ids.ptr<int>(y);
    for (int x = left; x <= right; ++x)
      if (row[x] == k) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
      }
    const auto [edge_left, edge_right] = EdgesAt(c, y);
    if (x1 >= edge_left && x0 <= edge_right) pixels += area;
  }
  return pixels;
}

}  // namespace

PathObservation ObservePath(const cv::Mat& labels, const PathCorridor& corridor, const StopOptions& options) {
  CV_Assert(labels.type() == CV_8UC1);
  PathObservation o;
  const int bands = options.row_bands;
  std::vector<long long> band_pixels(bands, 0), band_vegetation(bands, 0), band_soil(bands, 0);
  const double bottom = corridor.corners[0].y, far_y = corridor.far_y;
  const int y0 = std::max(0, static_cast<int>(std::ceil(far_y))), y1 = std::min(labels.rows - 1, static_cast<int>(bottom));
  for (int y = y0; y <= y1; ++y) {
    const auto [edge_left, edge_right] = EdgesAt(corridor, y);
    const int x0 = std::max(0, static_cast<int>(std::ceil(edge_left)));
    const int x1 = std::min(labels.cols - 1, static_cast<int>(std::floor(edge_right)));
    if (x1 < x0) continue;
    const double s = (bottom - y) / std::max(1e-9, bottom - far_y);
    const int band = std::min(bands - 1, static_cast<int>(s * bands));
    const std::uint8_t* row = labels.ptr<std::uint8_t>(y);
    for (int x = x0; x <= x1; ++x) {
      band_vegetation[band] += row[x] == adaptation::kVegetation;
      band_soil[band] += row[x] == adaptation::kSoil;
    }
    band_pixels[band] += x1 - x0 + 1;
    o.corridor_pixels += x1 - x0 + 1;
  }
  o.human_pixels = PixelsStandingIn(labels, adaptation::kHuman, corridor, options.min_hazard_pixels);
  o.vehicle_pixels = PixelsStandingIn(labels, adaptation::kVehicle, corridor, options.min_hazard_pixels);
  o.human = o.human_pixels > 0;
  o.vehicle = o.vehicle_pixels > 0;
  std::vector<double> soil(bands, 0.0);
  for (int b = 0; b < bands; ++b) {
    o.vegetation_cover.push_back(band_pixels[b] > 0 ? double(band_vegetation[b]) / band_pixels[b] : 0.0);
    soil[b] = band_pixels[b] > 0 ? double(band_soil[b]) / band_pixels[b] : 0.0;
  }
  // The rows end where every band from there to the lookahead has little of
  // the near bands' cover and is mostly soil (the headland; not something
  // standing in front of the rows).
  const long long near_pixels = band_pixels[0] + band_pixels[1];
  const double near_cover = near_pixels > 0 ? double(band_vegetation[0] + band_vegetation[1]) / near_pixels : 0.0;
  // A person or a vehicle in the path hides what lies behind it: no judgement.
  if (near_cover >= options.min_row_cover && band_pixels[bands - 1] > 0 && !o.human && !o.vehicle) {
    const double low = options.row_end_ratio * near_cover;
    int first_low = bands;
    while (first_low > 2 && o.vegetation_cover[first_low - 1] < low && soil[first_low - 1] >= 0.5) --first_low;
    o.rows_end = first_low < bands;
  }
  return o;
}

}  // namespace agronav
