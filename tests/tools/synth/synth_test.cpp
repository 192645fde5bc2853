#include "agronav/tools/synth.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "agronav/camera.hpp"
#include "agronav/classes.hpp"
#include "agronav/error.hpp"
#include "agronav/ground_steering.hpp"
#include "agronav/tools/datasets.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
namespace fs = std::filesystem;

// Fraction of sampled points along `line` (lower half, inside the image) for
// which the pixel `side` px to the left is crop and `side` px to the right
// soil (or the other way round when `crop_left` is false).
double TransitionShare(const RenderedField& f, const Line& line, bool crop_left, int side) {
  int hits = 0, samples = 0;
  for (int y = f.labels.rows / 2; y < f.labels.rows; y += 3) {
    const double x = *XAtRow(line, y);
    const int l = static_cast<int>(std::lround(x)) - side, r = static_cast<int>(std::lround(x)) + side;
    if (l < 0 || r >= f.labels.cols) continue;
    ++samples;
    const std::uint8_t a = f.labels.at<std::uint8_t>(y, l), b = f.labels.at<std::uint8_t>(y, r);
    const std::uint8_t crop = agroscapes::kCrop, soil = agroscapes::kSoil;
    hits += crop_left ? (a == crop && b == soil) : (a == soil && b == crop);
  }
  return samples ? double(hits) / samples : 0.0;
}

FieldScene PlainGroundScene() {
  FieldScene scene;
  scene.field.look = CropLook::kDense;  // a continuous band: edges everywhere
  scene.field.gap_probability = 0;
  scene.field.weed_density = 0;
  scene.field.stone_density = 0;
  scene.look.tree_line = false;
  scene.camera.height_m = 1.0;
  scene.camera.pitch_deg = 40;
  return scene;
}

TEST(RenderFieldScene, LaneBoundariesLieOnCropSoilTransitions) {
  const RenderedField f = RenderFieldScene(PlainGroundScene());
  ASSERT_TRUE(f.truth.lane_visible);
  // Left boundary: crop on its left, soil on its right; mirrored on the right.
  // Lobed plant edges wander around the mean width, so most, not all, points.
  EXPECT_GT(TransitionShare(f, f.truth.lane.left, true, 6), 0.6);
  EXPECT_GT(TransitionShare(f, f.truth.lane.right, false, 6), 0.6);
  // A line shifted to the middle of the lane is not a transition.
  const Line middle{{0.5 * (f.truth.lane.left.p1.x + f.truth.lane.right.p1.x), f.truth.lane.left.p1.y},
                    {0.5 * (f.truth.lane.left.p2.x + f.truth.lane.right.p2.x), f.truth.lane.left.p2.y}};
  EXPECT_LT(TransitionShare(f, middle, true, 6), 0.1);
}

TEST(RenderFieldScene, RowLinesRunThroughCrop) {
  const RenderedField f = RenderFieldScene(PlainGroundScene());
  ASSERT_GE(f.truth.row_lines.size(), 4u);
  for (const Line& row : f.truth.row_lines) {
    int crop = 0, samples = 0;
    for (int y = f.labels.rows / 2; y < f.labels.rows; y += 4) {
      const int x = static_cast<int>(std::lround(*XAtRow(row, y)));
      if (x < 0 || x >= f.labels.cols) continue;
      ++samples;
      crop += f.labels.at<std::uint8_t>(y, x) == agroscapes::kCrop;
    }
    if (samples > 10) {
      EXPECT_GT(crop, 0.9 * samples);
    }
  }
}

// The cab preset looks far ahead from higher up: the sky is in view and the
// lane still runs out of the bottom of the image in most scenes.
TEST(SampleScene, CabViewsSeeTheHorizonAndTheirLane) {
  int sky = 0, lanes = 0;
  constexpr int kScenes = 20;
  for (int seed = 1; seed <= kScenes; ++seed) {
    const FieldScene scene = SampleScene(Preset::kCab, {160, 90}, seed);
    EXPECT_GE(scene.camera.pitch_deg, 5);
    const double half_vertical_deg = std::atan(std::tan(scene.camera.hfov_deg / 2 * M_PI / 180) * 90 / 160) * 180 / M_PI;
    EXPECT_LE(scene.camera.pitch_deg, 0.9 * half_vertical_deg + 1e-9);  // below the horizon
    EXPECT_GE(scene.camera.height_m, 0.9);
    const RenderedField f = RenderFieldScene(scene);
    sky += cv::countNonZero(f.labels.rowRange(0, 5) == agroscapes::kSky) > 0;
    lanes += f.truth.lane_visible;
  }
  EXPECT_GE(sky, kScenes * 9 / 10);
  EXPECT_GE(lanes, kScenes * 7 / 10);
  EXPECT_EQ(ParsePreset("cab"), Preset::kCab);
  EXPECT_EQ(ToString(Preset::kCab), "cab");
}

TEST(RenderFieldScene, SameSeedSameImageAndLabels) {
  for (Preset preset : {Preset::kGround, Preset::kAerial}) {
    const FieldScene scene = SampleScene(preset, {320, 180}, 42);
    const RenderedField a = RenderFieldScene(scene), b = RenderFieldScene(SampleScene(preset, {320, 180}, 42));
    EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(a.labels, b.labels, cv::NORM_INF), 0);
    EXPECT_GT(cv::norm(a.image, RenderFieldScene(SampleScene(preset, {320, 180}, 43)).image, cv::NORM_L1), 0);
  }
}

// The truth's camera offset and heading come from the scene; recovering them
// from the rendered boundaries through the camera's calibration must agree.
TEST(RenderFieldScene, OffsetAndHeadingRecoveredFromTheBoundaries) {
  struct Pose { double offset, yaw, pitch, height; };
  for (const Pose p : {Pose{0.0, 0, 35, 1.0}, Pose{0.08, 0, 30, 0.6}, Pose{0.08, 4, 30, 0.6}, Pose{-0.06, -4, 45, 1.4}, Pose{0.1, 10, 80, 6}}) {
    FieldScene scene = PlainGroundScene();
    scene.camera.lateral_offset_m = p.offset;
    scene.camera.yaw_deg = p.yaw;
    scene.camera.pitch_deg = p.pitch;
    scene.camera.height_m = p.height;
    const RenderedField f = RenderFieldScene(scene);
    SCOPED_TRACE(testing::Message() << "offset " << p.offset << " yaw " << p.yaw << " pitch " << p.pitch);
    ASSERT_TRUE(f.truth.lane_visible);
    EXPECT_NEAR(f.truth.camera_offset_m, p.offset, 1e-9);  // the lane centre is X = 0 here
    EXPECT_NEAR(f.truth.camera_heading_deg, p.yaw, 1e-9);
    const auto ground = GroundSteeringFrom(f.truth.lane, scene.size, scene.camera);
    ASSERT_TRUE(ground.has_value());
    // Lane relative to the camera: the opposite signs. Border endpoints are
    // exact, so only floating error remains.
    EXPECT_NEAR(ground->offset_m, -p.offset, 1e-3);
    EXPECT_NEAR(ground->heading_deg, -p.yaw, 0.05);
    // Without yaw, the image offset has the sign of the ground offset.
    const Steering& s = *f.truth.image_lane.steering;
    if (p.yaw == 0 && std::abs(p.offset) > 0.01) {
      EXPECT_EQ(s.offset_px < 0, p.offset > 0);
    }
  }
}

TEST(RenderFieldScene, ObjectsGetTheirClasses) {
  FieldScene scene = PlainGroundScene();
  scene.camera.pitch_deg = 12;
  scene.objects = {{ObjectKind::kHuman, -1.0, 5.0, 0, 0, 1},
                   {ObjectKind::kVehicle, 3.0, 14.0, 30, 0, 2},
                   {ObjectKind::kBuilding, -8.0, 60.0, 10, 0, 3},
                   {ObjectKind::kFence, -12.0, 25.0, 90, 24, 4}};
  const RenderedField f = RenderFieldScene(scene);
  for (int cls : {agroscapes::kHuman, agroscapes::kVehicle, agroscapes::kBuilding, agroscapes::kFence, agroscapes::kSky})
    EXPECT_GT(cv::countNonZero(f.labels == cls), 20) << Classes(ClassSet::kAgroscapes)[cls].name;
}

TEST(SampleScene, HazardsPutAPersonOrAVehicleNearThePath) {
  for (std::uint32_t seed = 1; seed <= 30; ++seed) {
    const FieldScene scene = SampleScene(Preset::kGround, {320, 180}, seed, true);
    const bool near = std::any_of(scene.objects.begin(), scene.objects.end(), [&](const SceneObject& o) {
      const bool hazard = o.kind == ObjectKind::kHuman || o.kind == ObjectKind::kVehicle;
      const double ahead = o.y - scene.camera.forward_m;
      return hazard && std::abs(o.x - scene.camera.lateral_offset_m) <= 3.5 && ahead >= 1.5 && ahead <= 25;
    });
    EXPECT_TRUE(near) << seed;
  }
}

TEST(RenderFieldScene, NoCropBeyondTheEndOfTheRows) {
  FieldScene scene;
  scene.size = {320, 180};
  scene.field.rows_end_m = 4;
  const RenderedField field = RenderFieldScene(scene);
  const PinholeCamera camera(scene.camera, scene.size);
  int crop_beyond = 0, crop_before = 0;
  for (int v = 0; v < field.labels.rows; ++v)
    for (int u = 0; u < field.labels.cols; ++u) {
      const auto ground = camera.GroundAt(u, v);
      if (!ground || field.labels.at<std::uint8_t>(v, u) != agroscapes::kCrop) continue;
      (ground->y > 4.05 ? crop_beyond : crop_before) += 1;
    }
  EXPECT_GT(crop_before, 500);
  EXPECT_EQ(crop_beyond, 0);
}

TEST(SampleSequence, MovesSmoothlyAlongTheLane) {
  const std::vector<FieldScene> frames = SampleSequence(Preset::kGround, {320, 180}, 5, 40, 10);
  ASSERT_EQ(frames.size(), 40u);
  for (size_t i = 1; i < frames.size(); ++i) {
    EXPECT_GT(frames[i].camera.forward_m, frames[i - 1].camera.forward_m);
    EXPECT_LT(std::abs(frames[i].camera.lateral_offset_m - frames[i - 1].camera.lateral_offset_m), 0.05);
    EXPECT_LT(std::abs(frames[i].camera.yaw_deg - frames[i - 1].camera.yaw_deg), 3.0);
    EXPECT_EQ(frames[i].seed, frames[0].seed);  // one field
  }
}

TEST(WriteSynthDataset, WritesReadableGroundTruthAndResumes) {
  const std::string dir = test::ScratchDir() + "/set";
  SynthOptions options;
  options.output_dir = dir;
  options.count = 12;
  options.size = {160, 96};
  options.preset = Preset::kMixed;
  options.show_progress = false;
  EXPECT_EQ(WriteSynthDataset(options), 12);
  const auto seg = OpenSegDataset({"agroscapes", dir, "val"});
  EXPECT_EQ(seg->size(), 1u);  // every 10th
  EXPECT_EQ(OpenSegDataset({"agroscapes", dir, ""})->size(), 12u);
  const auto boundaries = OpenLineDataset({"synth", dir, ""});
  const auto rows = OpenLineDataset({"synth-rows", dir, "train"});
  EXPECT_EQ(boundaries->size(), 12u);
  EXPECT_EQ(rows->size(), 11u);
  int with_lane = 0;
  for (size_t i = 0; i < boundaries->size(); ++i) {
    const LineSample sample = boundaries->Get(i);
    with_lane += sample.lines.size() == 2;
    EXPECT_EQ(sample.lines.size() == 2, !sample.centerline.empty()) << sample.id;  // the truth's centerline
  }
  EXPECT_GT(with_lane, 0);
  // Line samples carry the class mask too (for ground-truth overlays): the
  // segmentation reader's labels, in the adaptation classes.
  const auto all_seg = OpenSegDataset({"agroscapes", dir, ""});
  for (size_t i : {0u, 7u}) {
    const cv::Mat expected = RemapLabels(all_seg->Get(i).labels, AgroscapesToAdaptation());
    const cv::Mat labels = boundaries->Get(i).labels;
    ASSERT_EQ(labels.size(), expected.size());
    EXPECT_EQ(cv::countNonZero(labels != expected), 0) << i;
    EXPECT_GT(cv::countNonZero(labels == adaptation::kVegetation), 0) << i;
  }
  const auto truth = nlohmann::json::parse(std::ifstream(dir + "/truth/000003.json"));
  for (const char* key : {"seed", "preset", "scene", "camera_offset_m", "camera_heading_deg", "lane_visible", "steering"})
    EXPECT_TRUE(truth.contains(key)) << key;

  // Resume: a deleted item is made again, identical; the others are kept.
  const auto before = fs::last_write_time(dir + "/images/000001.jpg");
  const std::string text = [&] { std::ifstream in(dir + "/rows/000005.txt"); return std::string(std::istreambuf_iterator<char>(in), {}); }();
  fs::remove(dir + "/truth/000005.json");
  fs::remove(dir + "/rows/000005.txt");
  EXPECT_EQ(WriteSynthDataset(options), 12);
  EXPECT_EQ(fs::last_write_time(dir + "/images/000001.jpg"), before);
  std::ifstream again(dir + "/rows/000005.txt");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(again), {}), text);
  options.seed = 2;
  EXPECT_THROW(WriteSynthDataset(options), ConfigError);  // other options, same directory
}

TEST(WriteSynthDataset, SequenceWritesAVideo) {
  const std::string dir = test::ScratchDir() + "/seq";
  SynthOptions options;
  options.output_dir = dir;
  options.count = 8;
  options.size = {160, 96};
  options.preset = Preset::kGround;
  options.sequence = true;
  options.show_progress = false;
  WriteSynthDataset(options);
  EXPECT_TRUE(fs::exists(dir + "/sequence.mp4"));
  const auto t0 = nlohmann::json::parse(std::ifstream(dir + "/truth/000000.json"));
  const auto t7 = nlohmann::json::parse(std::ifstream(dir + "/truth/000007.json"));
  EXPECT_EQ(t7["frame"], 7);
  EXPECT_GT(t7["scene"]["camera"]["forward_m"].get<double>(), t0["scene"]["camera"]["forward_m"].get<double>());
}

// A wide lens: each image its own barrel distortion within the bound, the
// scene otherwise the pinhole one (its centre, where a lens moves nothing,
// the same class), and the images bent.
TEST(WriteSynthDataset, LensDistortionPerImageWithinItsBound) {
  const std::string root = test::ScratchDir();
  SynthOptions pinhole;
  pinhole.output_dir = root + "/pinhole";
  pinhole.count = 4;
  pinhole.size = {160, 96};
  pinhole.show_progress = false;
  WriteSynthDataset(pinhole);
  SynthOptions wide = pinhole;
  wide.output_dir = root + "/wide";
  wide.lens_distortion = 0.2;
  WriteSynthDataset(wide);
  std::set<double> k1s;
  for (int i = 0; i < 4; ++i) {
    const std::string stem = "/00000" + std::to_string(i);
    const auto truth = nlohmann::json::parse(std::ifstream(wide.output_dir + "/truth" + stem + ".json"));
    const double k1 = truth["scene"]["camera"]["k1"].get<double>();
    EXPECT_GE(k1, -0.2);
    EXPECT_LT(k1, 0.0);
    // The image's corners stay in the lens's field, and every line drawn of it is finite.
    CameraPose pose;
    pose.focal_px = truth["scene"]["camera"]["focal_px"].get<double>();
    EXPECT_GE(k1, 0.9 * StrongestBarrelInView(pose, wide.size) - 1e-12) << i;
    for (const char* lines : {"/rows", "/boundaries"}) {
      std::ifstream in(wide.output_dir + lines + stem + ".txt");
      std::string word;
      while (in >> word) EXPECT_TRUE(std::isfinite(std::stod(word))) << lines << stem;
    }
    k1s.insert(k1);
    const cv::Mat a = cv::imread(pinhole.output_dir + "/labels" + stem + ".png", cv::IMREAD_UNCHANGED);
    const cv::Mat b = cv::imread(wide.output_dir + "/labels" + stem + ".png", cv::IMREAD_UNCHANGED);
    // The principal point is between pixels (79.5, 47.5): its four neighbours move by far less than a pixel.
    EXPECT_EQ(a.at<std::uint8_t>(47, 79), b.at<std::uint8_t>(47, 79)) << i;
    EXPECT_GT(cv::countNonZero(a != b), 0) << i;
  }
  EXPECT_EQ(k1s.size(), 4u);
  wide.lens_distortion = 0.5;
  EXPECT_THROW(WriteSynthDataset(wide), ConfigError);
}

}  // namespace
}  // namespace agronav
