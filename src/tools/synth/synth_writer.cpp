// `agronav synth`: a data set of rendered fields with their ground truth.
// Each item is complete once its truth/<stem>.json exists (written last), so
// an interrupted run resumes where it stopped.
#include <algorithm>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "agronav/camera.hpp"
#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "agronav/progress.hpp"
#include "agronav/tools/datasets.hpp"
#include "agronav/tools/synth.hpp"
#include "agronav/tools/texture_bank.hpp"
#include "agronav/video_writer.hpp"
#include "tools/synth/noise.hpp"

namespace agronav {
namespace fs = std::filesystem;
using nlohmann::json;
namespace {

const char* kLooks[] = {"dense", "bushy", "sparse"};
const char* kSoils[] = {"dry", "wet", "sandy", "clay"};
const char* kObjects[] = {"human", "vehicle", "building", "fence"};

json LineJson(const Line& l) { return {{"x1", l.p1.x}, {"y1", l.p1.y}, {"x2", l.p2.x}, {"y2", l.p2.y}}; }

json SceneJson(const FieldScene& s) {
  const CameraPose& c = s.camera;
  const FieldLayout& f = s.field;
  const SceneLook& l = s.look;
  json objects = json::array();
  for (const SceneObject& o : s.objects)
    objects.push_back({{"kind", kObjects[static_cast<int>(o.kind)]}, {"x", o.x}, {"y", o.y}, {"yaw_deg", o.yaw_deg},
                       {"length_m", o.length_m}});
  return {{"camera",
           {{"height_m", c.height_m}, {"pitch_deg", c.pitch_deg}, {"yaw_deg", c.yaw_deg}, {"roll_deg", c.roll_deg},
            {"lateral_offset_m", c.lateral_offset_m}, {"forward_m", c.forward_m}, {"hfov_deg", c.hfov_deg},
            {"focal_px", PinholeCamera(c, s.size).focal_px()}, {"k1", c.k1}, {"k2", c.k2}}},
          {"field",
           {{"kind", ToString(f.kind)}, {"look", kLooks[static_cast<int>(f.look)]}, {"row_spacing_m", f.row_spacing_m},
            {"canopy_width_m", f.canopy_width_m}, {"plant_spacing_m", f.plant_spacing_m}, {"growth", f.growth},
            {"gap_probability", f.gap_probability}, {"weed_density", f.weed_density},
            {"curvature_per_m", f.curvature_per_m}, {"soil", kSoils[static_cast<int>(f.soil)]},
            {"tyre_tracks", f.tyre_tracks}, {"stone_density", f.stone_density},
            {"ridge_height_m", f.ridge_height_m}, {"residue_density", f.residue_density},
            {"bed_half_width_m", f.bed_half_width_m}, {"mulch_colour", f.mulch_colour},
            {"wall_half_width_m", f.wall_half_width_m}, {"wall_bottom_m", f.wall_bottom_m},
            {"wall_top_m", f.wall_top_m}, {"post_spacing_m", f.post_spacing_m}, {"grass_cover", f.grass_cover},
            {"track_half_width_m", f.track_half_width_m}}},
          {"look",
           {{"brightness", l.brightness}, {"warmth", l.warmth}, {"cloud_cover", l.cloud_cover},
            {"cloud_shadows", l.cloud_shadows}, {"camera_shadow", l.camera_shadow}, {"tree_line", l.tree_line},
            {"blur_px", l.blur_px}, {"motion_blur_px", l.motion_blur_px}, {"noise_sigma", l.noise_sigma},
            {"jpeg_quality", l.jpeg_quality}}},
          {"objects", objects},
          {"texture_seed", s.seed}};
}

json TruthJson(const FieldScene& scene, const FieldTruth& t, std::uint32_t seed, Preset preset) {
  json j = {{"seed", seed},
            {"preset", ToString(preset)},
            {"width", scene.size.width},
            {"height", scene.size.height},
            {"scene", SceneJson(scene)},
            {"rows", t.row_lines.size()},
            {"lane_visible", t.lane_visible},
            {"camera_offset_m", t.camera_offset_m},
            {"camera_heading_deg", t.camera_heading_deg}};
  if (t.lane_visible) {
    const LaneEstimate& lane = t.image_lane;
    j["lane"] = {{"left", LineJson(t.lane.left)}, {"right", LineJson(t.lane.right)}};
    j["steering"] = {{"offset_px", lane.steering->offset_px},
                     {"offset", lane.steering->offset},
                     {"heading_deg", lane.steering->heading_deg}};
    json points = json::array();
    for (const Point& p : lane.centerline) points.push_back({p.x, p.y});
    j["centerline"] = {{"points", points}};
  } else {
    j["lane"] = j["steering"] = j["centerline"] = nullptr;
  }
  return j;
}

// The seed of item i: independent of the count, so sets of different sizes agree.
std::uint32_t ItemSeed(std::uint32_t seed, int i) { return seed * 1000003u + static_cast<std::uint32_t>(i) * 7919u + 1u; }

}  // namespace

int WriteSynthDataset(const SynthOptions& o) {
  if (o.count < 1) throw ConfigError("count = " + std::to_string(o.count) + ": must be >= 1");
  if (o.size.width < 32 || o.size.height < 32)
    throw ConfigError("size " + std::to_string(o.size.width) + "x" + std::to_string(o.size.height) + ": must be at least 32x32");
  if (o.hazards && o.sequence) throw ConfigError("hazards: for independent images only, not a sequence");
  if (!(o.lens_distortion >= 0 && o.lens_distortion <= 0.2))
    throw ConfigError("lens_distortion = " + std::to_string(o.lens_distortion) + ": must be in [0, 0.2]");
  // The bank first: sources that cannot be read leave no directory behind.
  // A resumed run cuts it again (the same sources and seed, the same patches).
  const TextureBank bank = o.textures.empty() ? TextureBank{} : CutTextureBank(o.textures, {}, o.seed);
  const TextureBank* textures = bank.empty() ? nullptr : &bank;
  const fs::path dir(o.output_dir);
  for (const char* sub : {"images", "labels", "boundaries", "rows", "truth", "splits"})
    EnsureWritableDirectory((dir / sub).string());

  json manifest = {{"preset", ToString(o.preset)}, {"seed", o.seed},       {"count", o.count},
                         {"width", o.size.width},        {"height", o.size.height}, {"sequence", o.sequence},
                         {"fps", o.fps}};
  // Written only when set, so that sets made before the option still match.
  if (o.hazards) manifest["hazards"] = true;
  if (o.field != FieldKind::kRowCrop) manifest["field"] = ToString(o.field);
  if (!o.textures.empty()) manifest["textures"] = o.textures;
  if (o.lens_distortion > 0) manifest["lens_distortion"] = o.lens_distortion;
  const fs::path manifest_path = dir / "synth.json";
  if (fs::exists(manifest_path)) {
    const json previous = json::parse(std::ifstream(manifest_path), nullptr, false);
    if (previous != manifest)
      throw ConfigError(manifest_path.string() + ": the directory holds a set made with other options; use a new --out");
  }
  WriteTextAtomic(manifest_path.string(), manifest.dump(2) + "\n");

  if (textures) WriteImageAtomic((dir / "textures.jpg").string(), TextureBankSheet(bank));

  std::vector<FieldScene> scenes;
  if (o.sequence) scenes = SampleSequence(o.preset, o.size, o.seed, o.count, o.fps, o.field);

  std::unique_ptr<AtomicVideoWriter> video;
  if (o.sequence) video = std::make_unique<AtomicVideoWriter>((dir / "sequence.mp4").string(), o.fps);
  std::string train, val;
  const auto bar = MakeProgressBar(o.show_progress, "synth", o.count);
  for (int i = 0; i < o.count; ++i) {
    const std::string stem = fmt::format("{:06}", i);
    (i % 10 == 9 ? val : train) += stem + "\n";
    const fs::path truth_path = dir / "truth" / (stem + ".json");
    const std::uint32_t seed = o.sequence ? o.seed : ItemSeed(o.seed, i);
    FieldScene scene = o.sequence ? scenes[i] : SampleScene(o.preset, o.size, seed, o.hazards, o.field);
    // From the seed, not a draw of the sampler's: the scenes are those without
    // a lens. A wide view gets a milder barrel, so that its corners are in the
    // lens's field.
    if (o.lens_distortion > 0) {
      const double strongest = std::min(o.lens_distortion, -0.9 * StrongestBarrelInView(scene.camera, o.size));
      scene.camera.k1 = -strongest * synth::Hash(0, 0, seed + 97);
    }
    // A finished item is kept, unless a video has to be written again.
    if (!video && fs::exists(truth_path)) {
      if (bar) bar->Update(i + 1);
      continue;
    }
    const RenderedField field = RenderFieldScene(scene, textures);
    WriteImageAtomic((dir / "images" / (stem + ".jpg")).string(), field.image);
    WriteImageAtomic((dir / "labels" / (stem + ".png")).string(), field.labels);
    WriteTextAtomic((dir / "boundaries" / (stem + ".txt")).string(),
                    NklLinesText(field.truth.lane_visible ? std::vector<Line>{field.truth.lane.left, field.truth.lane.right}
                                                     : std::vector<Line>{}));
    WriteTextAtomic((dir / "rows" / (stem + ".txt")).string(), NklLinesText(field.truth.row_lines));
    json truth = TruthJson(scene, field.truth, seed, o.preset);
    if (o.sequence) truth["frame"] = i;
    WriteTextAtomic(truth_path.string(), truth.dump(1) + "\n");
    if (video) video->Write(field.image);
    if (bar) bar->Update(i + 1);
  }
  if (bar) bar->Finish();
  WriteTextAtomic((dir / "splits" / "train.txt").string(), train);
  WriteTextAtomic((dir / "splits" / "val.txt").string(), val);
  if (video) video->Commit();
  return o.count;
}

}  // namespace agronav
