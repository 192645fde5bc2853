// Synthetic crop fields with exact ground truth, for ground and aerial cameras.
//
// A scene is a ground plane with crop rows along +Y (world frame and camera in
// camera.hpp), plants, weeds, soil, sky, and optional people, vehicles,
// buildings and fences. Every pixel of the ground, the sky and the rows'
// walls (vine canopies, hedges) is ray-cast, so the class mask is exact;
// objects are projected 3-D shapes drawn far to near. Fields come in kinds
// (FieldKind): row crops at every growth stage, bare ridges and furrows,
// raised beds under plastic mulch, vineyards and orchards, tracks between
// hedges.
//
//   FieldScene scene = SampleScene(Preset::kGround, {640, 360}, seed);
//   RenderedField field = RenderFieldScene(scene);   // image, labels, truth
//
// Rows: crop-row centres lie at X = (k + 1/2) * spacing + curvature * Y^2;
// the camera's lane is the one whose centre (X = k * spacing + ...) is
// nearest to it. Lane boundaries are the crop / soil edges of that lane:
// its two rows' centres moved inwards by the mean foliage half width.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/camera.hpp"
#include "agronav/geometry.hpp"
#include "agronav/lane.hpp"

namespace agronav {

enum class CropLook {
  kDense,  // canola / flax: a continuous band of fine foliage
  kBushy,  // bean / strawberry: round plants, lobed leaves
  kSparse  // corn: small star-shaped plants far apart
};
enum class SoilKind { kDry, kWet, kSandy, kClay };

// What makes the rows, and so what a navigator must see to follow them.
enum class FieldKind {
  kRowCrop,    // green rows on flat soil, mid-season (the first kind: its scenes are those of earlier versions)
  kRidges,     // bare soil ridges and furrows before emergence, at most tiny seedlings on the crests
  kSeedlings,  // small plants far apart on flat soil, crop residue and stubble between them
  kCanopy,     // closed canopy: neighbouring rows' leaves nearly touch
  kMulch,      // raised beds under plastic mulch (strawberries, vegetables), plants through it
  kVineyard,   // trellised canopy walls on trunks and posts, grass or bare soil between (orchards alike)
  kTrack,      // a dirt track between hedges (the paper's lane between vegetation)
  kMixed       // an option only: each scene draws one of the kinds above
};
FieldKind ParseFieldKind(const std::string& name);  // throws ConfigError
std::string ToString(FieldKind kind);

struct FieldLayout {
  FieldKind kind = FieldKind::kRowCrop;  // never kMixed in a scene
  CropLook look = CropLook::kBushy;
  double row_spacing_m = 0.45;    // between neighbouring row centres (the paper: 0.3-0.5)
  double canopy_width_m = 0.18;   // foliage width of a full-grown row
  double plant_spacing_m = 0.12;  // along the row
  double growth = 1.0;            // plant size factor: 0.3 seedlings .. 1.2 mature
  double gap_probability = 0.03;  // plants missing from the row
  double weed_density = 0.02;     // chance of a weed per 0.2 m cell between rows
  double curvature_per_m = 0.0;   // rows bend as X += c * Y^2 (gently: |c| <= 0.01)
  SoilKind soil = SoilKind::kDry;
  bool tyre_tracks = false;       // a tramline two lanes either side of the camera
  double stone_density = 0.04;    // chance of a stone per 0.12 m cell
  // The rows end here (Y, metres): bare headland beyond. Infinity: no end.
  double rows_end_m = std::numeric_limits<double>::infinity();
  // Kinds' own shapes (metres; 0 where the kind has none):
  double ridge_height_m = 0;     // ridges: crest above furrow
  double residue_density = 0;    // seedlings, ridges: chance of a straw piece per 5 cm cell
  double bed_half_width_m = 0;   // mulch: half the bed's top
  int mulch_colour = 0;          // mulch: 0 black, 1 white, 2 silver
  double wall_half_width_m = 0;  // vineyard, track: half the canopy wall's or hedge's thickness
  double wall_bottom_m = 0;      // vineyard: the canopy starts here (trunks below); hedges: 0
  double wall_top_m = 0;         // its top
  double post_spacing_m = 0;     // vineyard: trellis posts along the row
  double grass_cover = 0;        // vineyard, track: share of the lane's middle under grass
  double track_half_width_m = 0; // track: half the dirt track's width
};

enum class ObjectKind { kHuman, kVehicle, kBuilding, kFence };

struct SceneObject {
  ObjectKind kind = ObjectKind::kHuman;
  double x = 0, y = 0;        // ground position, metres
  double yaw_deg = 0;         // facing (vehicles, buildings) or run direction (fences)
  double length_m = 0;        // fences: length; others: 0 = the kind's usual size
  std::uint32_t colour_seed = 0;
};

struct SceneLook {
  double brightness = 1.0;       // global gain
  double warmth = 0.0;           // -1 cool .. +1 warm light
  double cloud_cover = 0.3;      // 0 clear .. 1 overcast
  double cloud_shadows = 0.0;    // darkening of the ground under clouds, 0..0.5
  bool camera_shadow = false;    // the vehicle's own shadow ahead of the camera
  bool tree_line = true;         // distant trees on the horizon
  double blur_px = 0.0;          // Gaussian blur sigma
  double motion_blur_px = 0.0;   // length of a horizontal motion-blur kernel
  double noise_sigma = 0.0;      // sensor noise, 8-bit units
  int jpeg_quality = 0;          // 0: none; else JPEG round trip at this quality
  std::uint32_t noise_seed = 0;  // sensor noise pattern (per frame of a sequence)
};

struct FieldScene {
  CameraPose camera;
  FieldLayout field;
  std::vector<SceneObject> objects;
  SceneLook look;
  ImageSize size{640, 360};
  std::uint32_t seed = 1;  // textures and plants
};

struct FieldTruth {
  std::vector<Line> row_lines;    // every crop-row centre line in view, border to border
  bool lane_visible = false;      // both lane boundaries cross the image
  LaneBoundaries lane;            // crop / soil boundaries of the camera's lane
  LaneEstimate image_lane;        // centerline and steering from the boundaries, as `run` reports
  double camera_offset_m = 0;     // camera minus lane centre, perpendicular to the lane (> 0: right)
  double camera_heading_deg = 0;  // camera yaw relative to the lane direction (> 0: turned right)
};

struct RenderedField {
  cv::Mat image;   // BGR
  cv::Mat labels;  // Agroscapes class indices
  FieldTruth truth;
};

struct TextureBank;  // texture_bank.hpp

// textures: real soil and leaf surfaces (one of each per scene, chosen by its
// seed); none: procedural grain. The labels and the truth do not depend on them.
RenderedField RenderFieldScene(const FieldScene& scene, const TextureBank* textures = nullptr);

// Straight-line fit of the image of the ground curve X = x0 + c * Y^2 over
// the near field (where a line detector sees it), border to border.
std::optional<Line> ImageOfGroundCurve(const PinholeCamera& camera, const CameraPose& pose, double x0, double c,
                                       ImageSize size);

// ground: robots and hand-held cameras (0.4-1.6 m, pitch 12-45 deg); aerial:
// drones (2-8 m, 60-90 deg); mixed: half each; cab: tractor cabs and tall
// robots (0.9-3 m, pitched down less than half the field of view: the
// horizon in view).
enum class Preset { kGround, kAerial, kMixed, kCab };
Preset ParsePreset(const std::string& name);  // throws ConfigError
std::string ToString(Preset preset);

// A random scene of the preset, deterministic in (preset, size, seed,
// hazards). hazards: every scene has a person or a vehicle in or near the
// camera's path (for teaching and testing the stops: people and vehicles are
// otherwise rare and far, a small share of the pixels).
FieldScene SampleScene(Preset preset, ImageSize size, std::uint32_t seed, bool hazards = false,
                       FieldKind field = FieldKind::kRowCrop);

// Frames of a camera driving along a lane: smooth drift and steering,
// bumps; deterministic in (preset, size, seed, frames).
std::vector<FieldScene> SampleSequence(Preset preset, ImageSize size, std::uint32_t seed, int frames, double fps,
                                       FieldKind field = FieldKind::kRowCrop);

struct SynthOptions {
  std::string output_dir;
  int count = 100;  // images, or frames of the sequence
  Preset preset = Preset::kMixed;
  FieldKind field = FieldKind::kRowCrop;
  std::uint32_t seed = 1;
  ImageSize size{640, 360};
  bool sequence = false;  // one camera drive (plus sequence.mp4) instead of independent images
  double fps = 10;
  bool hazards = false;   // a person or a vehicle in or near the path of every image (SampleScene)
  // Segmentation data sets' training splits ("KIND:PATH:SPLIT") whose soil
  // and leaves texture the fields (texture_bank.hpp); none: procedural.
  std::vector<std::string> textures;
  // Wide lenses: each image's radial distortion k1 (camera.hpp) is drawn in
  // [-lens_distortion, 0] (barrel; one value for a whole sequence), the bound
  // made milder where a wide view's corners would leave the lens's field
  // (StrongestBarrelInView). 0: a pinhole camera. At most 0.2.
  double lens_distortion = 0;
  bool show_progress = true;
};

// Writes a data set (layout in docs/synthetic.md) that `agroscapes:DIR`,
// `synth:DIR` (lane boundaries) and `synth-rows:DIR` (row lines) read.
// Returns the number of images written.
int WriteSynthDataset(const SynthOptions& options);

// The demo's input: a still frame and a short video of a camera drifting and
// turning along a lane, written into `dir` (created).
struct DemoInputs {
  std::string image;
  std::string video;
};
DemoInputs WriteDemoInputs(const std::string& dir, int frames, ImageSize size);

}  // namespace agronav
