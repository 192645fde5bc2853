#include "agronav/tools/texture_bank.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "agronav/classes.hpp"
#include "agronav/error.hpp"
#include "agronav/tools/synth.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

const cv::Vec3b kSoilBgr(40, 80, 160);  // a reddish soil no procedural kind has
const cv::Vec3b kLeafBgr(60, 170, 40);

// An in-memory set: the left half bare soil, the right half leaves, each
// with its own fine grain; or, with `checker`, 16 px squares of both.
class TwoHalves : public SegDataset {
 public:
  explicit TwoHalves(int images, bool checker = false) : images_(images), checker_(checker) {}
  std::string name() const override { return "two-halves"; }
  ClassSet classes() const override { return ClassSet::kAdaptation; }
  size_t size() const override { return images_; }
  SegSample Get(size_t index) const override {
    SegSample s;
    s.id = std::to_string(index);
    s.image.create(320, 640, CV_8UC3);
    s.labels.create(320, 640, CV_8UC1);
    cv::RNG rng(static_cast<std::uint64_t>(index) + 1);
    for (int y = 0; y < 320; ++y)
      for (int x = 0; x < 640; ++x) {
        const bool leaf = checker_ ? ((x / 16 + y / 16) % 2 == 1) : x >= 320;
        const cv::Vec3b base = leaf ? kLeafBgr : kSoilBgr;
        const int grain = rng.uniform(-12, 13);
        for (int c = 0; c < 3; ++c) s.image.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<std::uint8_t>(base[c] + grain);
        s.labels.at<std::uint8_t>(y, x) = leaf ? adaptation::kVegetation : adaptation::kSoil;
      }
    return s;
  }

 private:
  int images_;
  bool checker_;
};

TextureBankOptions SmallPatches() {
  TextureBankOptions o;
  o.patch_px = 64;
  return o;
}

double Distance(const cv::Vec3d& a, const cv::Vec3b& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

TEST(CutTextureBank, SoilPatchesComeFromSoilAndLeafPatchesFromLeaves) {
  const TwoHalves data(3);
  const TextureBank bank = CutTextureBank({&data}, SmallPatches(), 5);
  // At most per_image (4) of each kind from each of the 3 images, and some.
  ASSERT_GE(bank.soil.size(), 3u);
  ASSERT_GE(bank.leaf.size(), 3u);
  EXPECT_LE(bank.soil.size(), 12u);
  EXPECT_LE(bank.leaf.size(), 12u);
  // A patch straddling the halves would have a mean between the colours.
  for (const SurfaceTexture& t : bank.soil) EXPECT_LT(Distance(t.mean_bgr(), kSoilBgr), 3.0);
  for (const SurfaceTexture& t : bank.leaf) EXPECT_LT(Distance(t.mean_bgr(), kLeafBgr), 3.0);
  for (const SurfaceTexture& t : bank.soil) EXPECT_EQ(t.size(), 64);
}

TEST(CutTextureBank, MixedGroundGivesNoPatchAndTheSeedFixesTheDraw) {
  const TwoHalves checker(2, true);
  EXPECT_TRUE(CutTextureBank({&checker}, SmallPatches(), 5).empty());

  const TwoHalves data(3);
  const TextureBank a = CutTextureBank({&data}, SmallPatches(), 5), b = CutTextureBank({&data}, SmallPatches(), 5);
  ASSERT_EQ(a.soil.size(), b.soil.size());
  for (size_t i = 0; i < a.soil.size(); ++i) {
    EXPECT_EQ(a.soil[i].mean_bgr(), b.soil[i].mean_bgr());
    EXPECT_EQ(a.soil[i].Detail(10.3, 20.7, 1), b.soil[i].Detail(10.3, 20.7, 1));
  }
  TextureBankOptions capped = SmallPatches();
  capped.max_patches = 2;
  EXPECT_EQ(CutTextureBank({&data}, capped, 5).soil.size(), 2u);
}

TEST(CutTextureBank, TexturesComeFromTrainingSplitsOnly) {
  for (const std::string spec : {"cwfid:/nowhere/cwfid:test", "peanut:/nowhere/peanut:val", "cwfid:/nowhere/cwfid"}) {
    try {
      CutTextureBank(std::vector<std::string>{spec}, {}, 1);
      ADD_FAILURE() << spec << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr(spec));
      EXPECT_THAT(e.what(), HasSubstr("training images only"));
    }
  }
  TextureBankOptions bad;
  bad.patch_px = 8;
  EXPECT_THROW(bad.Validate(), ConfigError);
}

TEST(SurfaceTexture, AFlatPatchHasNoDetailAndItsOwnColour) {
  const SurfaceTexture t(cv::Mat(32, 32, CV_8UC3, cv::Scalar(30, 90, 150)));
  EXPECT_NEAR(t.mean_bgr()[0], 30, 1e-4);
  EXPECT_NEAR(t.mean_bgr()[2], 150, 1e-4);
  for (double footprint : {0.5, 1.0, 3.0, 1e6})
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(t.Detail(-17.2, 55.9, footprint)[c], 1.0, 1e-5);
  EXPECT_THROW(SurfaceTexture(cv::Mat(32, 16, CV_8UC3)), InputError);
}

TEST(SurfaceTexture, RepeatsMirroredAndFarAwayReadsItsMean) {
  cv::Mat patch(48, 48, CV_8UC3);
  cv::RNG(7).fill(patch, cv::RNG::UNIFORM, 20, 230);
  const SurfaceTexture t(patch);
  const int n = t.size();
  for (double u : {0.3, 5.0, 17.6, 40.1})
    for (double v : {1.2, 30.5}) {
      // Mirrored about 0 and about n: seamless, period 2n.
      EXPECT_LT(cv::norm(t.Detail(u, v, 1) - t.Detail(-u, v, 1)), 1e-5);
      EXPECT_LT(cv::norm(t.Detail(u, v, 1) - t.Detail(2 * n - u, v, 1)), 1e-5);
      EXPECT_LT(cv::norm(t.Detail(u, v, 1) - t.Detail(u + 2 * n, v - 4 * n, 1)), 1e-5);
    }
  // Near: texels differ; from afar (a pixel covering the whole patch): one
  // value for every place, the patch's mean detail, about 1.
  EXPECT_GT(cv::norm(t.Detail(3.5, 3.5, 1) - t.Detail(20.5, 9.5, 1)), 0.05);
  const cv::Vec3d far = t.Detail(3.5, 3.5, 4 * n);
  EXPECT_LT(cv::norm(far - t.Detail(20.5, 9.5, 4 * n)), 1e-6);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(far[c], 1.0, 0.1);
  // A patch that varies only down its rows keeps its detail the same along them.
  cv::Mat stripes(32, 32, CV_8UC3);
  for (int y = 0; y < 32; ++y) stripes.row(y).setTo(cv::Scalar::all(y % 4 < 2 ? 60 : 180));
  const SurfaceTexture s(stripes);
  EXPECT_LT(cv::norm(s.Detail(2.5, 6.5, 1) - s.Detail(27.5, 6.5, 1)), 1e-5);
  EXPECT_GT(cv::norm(s.Detail(2.5, 6.5, 1) - s.Detail(2.5, 4.5, 1)), 0.3);
}

TEST(SurfaceTexture, ScatteredHasNoSeamNoRepeatAndTheDetailsContrast) {
  cv::Mat patch(32, 32, CV_8UC3);
  cv::RNG(11).fill(patch, cv::RNG::UNIFORM, 30, 220);
  const SurfaceTexture t(patch);
  const int n = t.size();
  // Continuous: steps of 1/50 texel over eight cells change it little (a
  // seam between two cells' layouts would jump by a texel's contrast).
  double largest_step = 0;
  cv::Vec3d previous = t.Scattered(0, 7.3, 1, 9);
  for (double u = 0.02; u < 8 * n; u += 0.02) {
    const cv::Vec3d d = t.Scattered(u, 7.3, 1, 9);
    largest_step = std::max(largest_step, cv::norm(d - previous));
    previous = d;
  }
  EXPECT_LT(largest_step, 0.08);
  // Not periodic where the mirrored patch is, and its spread about the
  // patch's own (the blend neither flattens nor exaggerates it).
  double differs = 0, spread_scattered = 0, spread_plain = 0;
  int samples = 0;
  for (double u = 0.5; u < 20 * n; u += 3.7)
    for (double v = 0.5; v < 4 * n; v += 5.3, ++samples) {
      differs += cv::norm(t.Scattered(u, v, 1, 9) - t.Scattered(u + 2 * n, v, 1, 9));
      spread_scattered += std::pow(t.Scattered(u, v, 1, 9)[1] - 1, 2);
      spread_plain += std::pow(t.Detail(u, v, 1)[1] - 1, 2);
    }
  EXPECT_GT(differs / samples, 0.1);
  EXPECT_NEAR(std::sqrt(spread_scattered / spread_plain), 1.0, 0.3);
  // A flat patch stays flat.
  const SurfaceTexture flat(cv::Mat(32, 32, CV_8UC3, cv::Scalar(30, 90, 150)));
  EXPECT_LT(cv::norm(flat.Scattered(123.4, -56.7, 2, 3) - cv::Vec3d(1, 1, 1)), 1e-5);
}

TEST(RenderFieldScene, TexturesChangeTheSurfacesNotTheLabelsOrTheTruth) {
  const TwoHalves data(2);
  const TextureBank bank = CutTextureBank({&data}, SmallPatches(), 3);
  const FieldScene scene = SampleScene(Preset::kGround, {320, 180}, 41);
  const RenderedField plain = RenderFieldScene(scene);
  const RenderedField textured = RenderFieldScene(scene, &bank);
  EXPECT_EQ(cv::countNonZero(plain.labels != textured.labels), 0);
  ASSERT_EQ(plain.truth.lane_visible, textured.truth.lane_visible);
  EXPECT_EQ(plain.truth.lane.left.p1.x, textured.truth.lane.left.p1.x);
  EXPECT_EQ(plain.truth.row_lines.size(), textured.truth.row_lines.size());
  EXPECT_GT(cv::norm(plain.image, textured.image, cv::NORM_L1), 0);
  // The soil takes on the real soil's colour (by 30% to 100%): its mean's
  // hue (the colour over its sum; light and exposure apart) moves towards it.
  const cv::Mat soil = plain.labels == agroscapes::kSoil;
  ASSERT_GT(cv::countNonZero(soil), 1000);
  auto hue = [](const cv::Scalar& c) { return cv::Vec3d(c[0], c[1], c[2]) / (c[0] + c[1] + c[2]); };
  const cv::Vec3d real = hue(cv::Scalar(kSoilBgr[0], kSoilBgr[1], kSoilBgr[2]));
  const cv::Vec3d before = hue(cv::mean(plain.image, soil)), after = hue(cv::mean(textured.image, soil));
  EXPECT_LT(cv::norm(after - real), 0.8 * cv::norm(before - real)) << before << " " << after;
  // Deterministic.
  EXPECT_EQ(cv::norm(textured.image, RenderFieldScene(scene, &bank).image, cv::NORM_L1), 0);
}

TEST(WriteSynthDataset, TexturesFromAnotherSetAreRecordedAndShown) {
  const std::string root = test::ScratchDir();
  SynthOptions source;
  source.output_dir = root + "/source";
  source.count = 2;
  source.size = {320, 180};
  source.preset = Preset::kGround;
  source.field = FieldKind::kRidges;  // bare ground: whole patches of soil
  source.show_progress = false;
  WriteSynthDataset(source);

  SynthOptions textured = source;
  textured.output_dir = root + "/textured";
  textured.textures = {"agroscapes:" + source.output_dir + ":train"};
  EXPECT_EQ(WriteSynthDataset(textured), 2);
  EXPECT_TRUE(fs::exists(textured.output_dir + "/textures.jpg"));
  const auto manifest = nlohmann::json::parse(std::ifstream(textured.output_dir + "/synth.json"));
  EXPECT_EQ(manifest.at("textures"), nlohmann::json(textured.textures));
  // The same scenes as the untextured set: same labels.
  const cv::Mat a = cv::imread(source.output_dir + "/labels/000000.png", cv::IMREAD_UNCHANGED);
  const cv::Mat b = cv::imread(textured.output_dir + "/labels/000000.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  // Resuming with other textures is refused.
  SynthOptions other = textured;
  other.textures.clear();
  EXPECT_THROW(WriteSynthDataset(other), ConfigError);
  // Sources that cannot be read leave nothing behind (a corrected run may use the directory).
  SynthOptions unreadable = source;
  unreadable.output_dir = root + "/unreadable";
  unreadable.textures = {"cwfid:" + root + "/no-such-set:train"};
  EXPECT_THROW(WriteSynthDataset(unreadable), InputError);
  EXPECT_FALSE(fs::exists(unreadable.output_dir));
}

}  // namespace
}  // namespace agronav
