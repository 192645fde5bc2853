// Surfaces from real photographs for the synthetic fields: square patches of
// bare soil and of leaves, cut where a labelled data set's mask is wholly one
// or the other, so that rendered ground and plants carry real grain, clods,
// crusts and leaf veins instead of flat noise.
//
//   TextureBank bank = CutTextureBank({cwfid_train.get(), peanut_train.get()}, {}, seed);
//   RenderedField field = RenderFieldScene(scene, &bank);
//
// A patch is kept as its mean colour and its detail: the patch divided by its
// own blurred copy (the light's slow gradients removed, so the patch tiles
// without a visible seam), stored as a pyramid so that distant ground reads
// a level whose texels are no finer than a pixel (no aliasing shimmer).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/tools/datasets.hpp"

namespace agronav {

class SurfaceTexture {
 public:
  // A square BGR patch (CV_8UC3, at least 16 px a side).
  explicit SurfaceTexture(const cv::Mat& patch_bgr);

  int size() const { return detail_.front().cols; }
  const cv::Vec3d& mean_bgr() const { return mean_; }
  // The detail (about 1 on average, per channel) at texel (u, v) of the
  // patch mirrored without end in both directions, read at the level whose
  // texels are as large as `footprint` texels of the full patch (bilinear).
  cv::Vec3d Detail(double u, double v, double footprint) const;
  // The detail over the plane without visible repeats: the plane is cut
  // into cells a third of the patch wide, each reads its own window of the
  // patch in one of 8 orientations (from `seed`), never crossing into a
  // mirrored copy, and neighbouring cells blend smoothly; the blend keeps the
  // detail's contrast (variance-preserving weights).
  cv::Vec3d Scattered(double u, double v, double footprint, std::uint32_t seed) const;

 private:
  cv::Vec3d mean_;
  std::vector<cv::Mat> detail_;  // CV_32FC3; level k is 2^-k of the patch
};

struct TextureBank {
  std::vector<SurfaceTexture> soil, leaf;
  bool empty() const { return soil.empty() && leaf.empty(); }
};

struct TextureBankOptions {
  int patch_px = 96;         // patch side, after an image is scaled to long_side_px
  int long_side_px = 640;    // images are cut at this size (real sets come at 400 to 4608 px)
  double min_soil_share = 0.98;  // a soil patch: at least this share of its labelled pixels soil
  double min_leaf_share = 0.95;  // a leaf patch: this share vegetation (soil showing through darkens a leaf)
  int per_image = 4;         // at most this many patches of each kind from one image
  int max_patches = 240;     // of each kind, over all sources
  void Validate() const;     // throws ConfigError
};

// Cuts patches from every image of the sources (their vegetation share, as
// VegetationLabels reads it), at most `per_image` per image, spread over the
// image by a seeded draw; deterministic in (sources, options, seed).
TextureBank CutTextureBank(const std::vector<const SegDataset*>& sources, const TextureBankOptions& options,
                           std::uint32_t seed);

// The same from data-set specs ("KIND:PATH:SPLIT"). Textures come from
// training images only: a spec without a split, or with a test or val
// split, is refused (ConfigError), so that no scored image leaks into
// training through the synthetic set. Throws InputError where the sources
// hold no soil patch at all.
TextureBank CutTextureBank(const std::vector<std::string>& specs, const TextureBankOptions& options,
                           std::uint32_t seed);

// A contact sheet of the bank (soil patches, then leaves), for a person to look at.
cv::Mat TextureBankSheet(const TextureBank& bank, int columns = 16);

}  // namespace agronav
