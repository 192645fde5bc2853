// The field kinds: each renders its own structure with exact classes and a
// lane where its camera stands in one; the walls' ray cast by hand.
#include <cmath>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "agronav/classes.hpp"
#include "agronav/error.hpp"
#include "agronav/tools/synth.hpp"
#include "tools/synth/walls.hpp"

namespace agronav {
namespace {

constexpr FieldKind kKinds[] = {FieldKind::kRowCrop, FieldKind::kRidges, FieldKind::kSeedlings, FieldKind::kCanopy,
                                FieldKind::kMulch,   FieldKind::kVineyard, FieldKind::kTrack};

double MeanGreyAlong(const cv::Mat& grey, const Line& line, int from_row) {
  double sum = 0;
  int n = 0;
  for (int y = from_row; y < grey.rows; ++y) {
    const auto x = XAtRow(line, y);
    if (!x || *x < 2 || *x > grey.cols - 3) continue;
    sum += grey.at<std::uint8_t>(y, static_cast<int>(std::lround(*x)));
    ++n;
  }
  return n ? sum / n : 0;
}

TEST(FieldKind, NamesRoundTripAndUnknownIsRefused) {
  for (int i = 0; i <= static_cast<int>(FieldKind::kMixed); ++i) {
    const auto kind = static_cast<FieldKind>(i);
    EXPECT_EQ(ParseFieldKind(ToString(kind)), kind);
  }
  EXPECT_THROW(ParseFieldKind("orchard-ish"), ConfigError);
}

TEST(FieldKind, RowCropIsTheDefaultAndDrawsAsBefore) {
  for (std::uint32_t seed : {3u, 17u}) {
    const FieldScene a = SampleScene(Preset::kGround, {160, 90}, seed);
    const FieldScene b = SampleScene(Preset::kGround, {160, 90}, seed, false, FieldKind::kRowCrop);
    EXPECT_EQ(a.field.kind, FieldKind::kRowCrop);
    EXPECT_EQ(a.camera.lateral_offset_m, b.camera.lateral_offset_m);
    EXPECT_EQ(a.field.row_spacing_m, b.field.row_spacing_m);
    EXPECT_EQ(a.look.noise_sigma, b.look.noise_sigma);
  }
}

// Every kind, ground cameras: the lane is in view in most scenes, its
// boundaries inside the image, the classes only those of the kind.
TEST(FieldKind, EveryKindShowsItsLaneFromTheGround) {
  for (FieldKind kind : kKinds) {
    SCOPED_TRACE(ToString(kind));
    int lanes = 0, with_rows = 0;
    std::set<int> classes;
    constexpr int kScenes = 10;
    for (std::uint32_t seed = 1; seed <= kScenes; ++seed) {
      const FieldScene scene = SampleScene(Preset::kGround, {192, 108}, seed, false, kind);
      EXPECT_EQ(scene.field.kind, kind);
      const RenderedField f = RenderFieldScene(scene);
      lanes += f.truth.lane_visible;
      with_rows += !f.truth.row_lines.empty();
      for (int c = 0; c < agroscapes::kCount; ++c)
        if (cv::countNonZero(f.labels == c) > 0) classes.insert(c);
    }
    // Canopy lanes are narrow (leaves nearly touch): fewer of them pass the
    // lane's width rule; a 2-3.5 m track seen from 0.4-1.6 m leaves the image
    // through its sides, tilted past the lane's 75 degrees in some views.
    EXPECT_GE(lanes, kind == FieldKind::kCanopy ? 3 : kind == FieldKind::kTrack ? 5 : 7);
    // Rows 1.1-7 m apart (beds, vines, hedges) can lie outside a low camera's view.
    EXPECT_GE(with_rows, kScenes / 2);
    EXPECT_TRUE(classes.count(agroscapes::kSoil) || kind == FieldKind::kCanopy);
    if (kind == FieldKind::kVineyard) {
      EXPECT_TRUE(classes.count(agroscapes::kCrop));   // canopy walls and trunks
      EXPECT_TRUE(classes.count(agroscapes::kFence));  // trellis posts
    }
    if (kind == FieldKind::kTrack) {
      EXPECT_TRUE(classes.count(agroscapes::kWeed));  // grass verges
    }
  }
}

TEST(FieldKind, MixedDrawsEveryKind) {
  std::set<FieldKind> seen;
  for (std::uint32_t seed = 1; seed <= 80; ++seed)
    seen.insert(SampleScene(Preset::kMixed, {96, 54}, seed, false, FieldKind::kMixed).field.kind);
  EXPECT_EQ(seen.size(), std::size(kKinds));
  EXPECT_FALSE(seen.count(FieldKind::kMixed));
}

// Bare ridges under an overcast sky: the crests (the truth's rows) are lit,
// the furrows between them (the lanes' centres) lie in their shade.
TEST(FieldKind, RidgesAreSeenByTheirRelief) {
  FieldScene scene;
  scene.size = {320, 180};
  scene.field.kind = FieldKind::kRidges;
  scene.field.row_spacing_m = 0.8;
  scene.field.ridge_height_m = 0.2;
  scene.field.growth = 0;  // bare
  scene.field.weed_density = scene.field.stone_density = 0;
  scene.field.soil = SoilKind::kDry;
  scene.look.cloud_cover = 1;
  scene.camera.height_m = 1.2;
  scene.camera.pitch_deg = 30;
  const RenderedField f = RenderFieldScene(scene);
  EXPECT_EQ(cv::countNonZero(f.labels == agroscapes::kCrop), 0);
  ASSERT_TRUE(f.truth.lane_visible);
  cv::Mat grey;
  cv::cvtColor(f.image, grey, cv::COLOR_BGR2GRAY);
  const Line& left = f.truth.lane.left;
  const Line& right = f.truth.lane.right;
  const Line furrow{{0.5 * (left.p1.x + right.p1.x), 0.5 * (left.p1.y + right.p1.y)},
                    {0.5 * (left.p2.x + right.p2.x), 0.5 * (left.p2.y + right.p2.y)}};
  const double crest = 0.5 * (MeanGreyAlong(grey, left, 120) + MeanGreyAlong(grey, right, 120));
  EXPECT_GT(crest, 1.15 * MeanGreyAlong(grey, furrow, 120));
}

// A track between hedges: its boundaries are where dirt meets the grass verge.
TEST(FieldKind, TrackBoundariesAreTheTracksEdges) {
  FieldScene scene;
  scene.size = {320, 180};
  scene.field.kind = FieldKind::kTrack;
  scene.field.row_spacing_m = 5;
  scene.field.wall_half_width_m = 0.6;
  scene.field.wall_top_m = 2;
  scene.field.track_half_width_m = 1.3;
  scene.field.grass_cover = 0.2;  // no middle strip
  scene.field.weed_density = scene.field.stone_density = 0;
  scene.camera.height_m = 1.2;
  scene.camera.pitch_deg = 25;
  const RenderedField f = RenderFieldScene(scene);
  ASSERT_TRUE(f.truth.lane_visible);
  int edges = 0, samples = 0;
  for (int y = 120; y < 180; y += 4) {
    const int l = static_cast<int>(std::lround(*XAtRow(f.truth.lane.left, y)));
    const int r = static_cast<int>(std::lround(*XAtRow(f.truth.lane.right, y)));
    if (l < 4 || r > 315) continue;
    ++samples;
    edges += f.labels.at<std::uint8_t>(y, l - 3) == agroscapes::kWeed && f.labels.at<std::uint8_t>(y, l + 3) == agroscapes::kSoil &&
             f.labels.at<std::uint8_t>(y, r + 3) == agroscapes::kWeed && f.labels.at<std::uint8_t>(y, r - 3) == agroscapes::kSoil;
  }
  ASSERT_GT(samples, 5);
  EXPECT_GT(edges, 0.9 * samples);
}

FieldLayout Vineyard() {
  FieldLayout f;
  f.kind = FieldKind::kVineyard;
  f.row_spacing_m = 2.5;      // walls centred at x = +-1.25
  f.wall_half_width_m = 0.25;  // ragged: 0.2-0.3
  f.wall_bottom_m = 0.5;
  f.wall_top_m = 1.8;          // ragged: +-0.125
  f.plant_spacing_m = 1.2;
  f.post_spacing_m = 5;
  return f;
}

TEST(CastToWalls, AHorizontalRayMeetsTheCanopysInnerFace) {
  const synth::Sunlight sun{{0, 0, 1}, 0.5};
  const double origin[3] = {0, 3.3, 1.0};
  for (double sign : {1.0, -1.0}) {
    const double right[3] = {sign, 0, 0};
    synth::WallHit hit;
    ASSERT_TRUE(synth::CastToWalls(Vineyard(), 7, sun, origin, right, hit));
    // The inner face at 1.25 - half, half in [0.2, 0.3].
    EXPECT_EQ(hit.label, agroscapes::kCrop);
    EXPECT_GE(hit.distance, 0.95 - 1e-9);
    EXPECT_LE(hit.distance, 1.05 + 1e-9);
  }
}

TEST(CastToWalls, RaysOverTheWallsOrToTheGroundFirstMissThem) {
  const synth::Sunlight sun{{0, 0, 1}, 0.5};
  const double origin[3] = {0, 0, 1.0};
  synth::WallHit hit;
  // Rising at 45 degrees: 2 m up at the inner face, above the 1.93 m top.
  const double up[3] = {std::sqrt(0.5), 0, std::sqrt(0.5)};
  EXPECT_FALSE(synth::CastToWalls(Vineyard(), 7, sun, origin, up, hit));
  // Steeply down: the ground at x = 0.25, before the first face at 0.95.
  const double down[3] = {0.242535625, 0, -0.9701425};
  EXPECT_FALSE(synth::CastToWalls(Vineyard(), 7, sun, origin, down, hit));
  // Along the lane: never a wall.
  const double along[3] = {0, 0.995, -0.0998749};
  EXPECT_FALSE(synth::CastToWalls(Vineyard(), 7, sun, origin, along, hit));
  // A field without walls: never.
  EXPECT_FALSE(synth::CastToWalls(FieldLayout{}, 7, sun, origin, up, hit));
}

TEST(CastToWalls, UnderTheCanopyOnlyTrunksAndPostsAreMet) {
  const synth::Sunlight sun{{0, 0, 1}, 0.5};
  int trunks = 0, posts = 0, first_row = 0;
  for (int i = 0; i < 400; ++i) {
    const double origin[3] = {0, 0.05 * i, 0.3};  // below the 0.5 m canopy
    const double right[3] = {1, 0, 0};
    synth::WallHit hit;
    ASSERT_TRUE(synth::CastToWalls(Vineyard(), 7, sun, origin, right, hit));  // some trunk stops it
    ASSERT_TRUE(hit.label == agroscapes::kCrop || hit.label == agroscapes::kFence) << int(hit.label);
    (hit.label == agroscapes::kCrop ? trunks : posts) += 1;
    // On a row's centre plane (x = 1.25 + 2.5 k), never a canopy face.
    const double k = (hit.distance - 1.25) / 2.5;
    EXPECT_NEAR(k, std::round(k), 1e-9);
    first_row += k < 0.5;
  }
  EXPECT_GT(trunks, posts);  // trunks every 1.2 m, posts every 5 m
  EXPECT_GT(posts, 0);
  EXPECT_GT(first_row, 0);
  EXPECT_LT(first_row, 400);  // and between the first row's trunks the ray runs on
}

}  // namespace
}  // namespace agronav
