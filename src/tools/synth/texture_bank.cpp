// Patches of real soil and leaves for the synthetic fields (texture_bank.hpp).
#include "agronav/tools/texture_bank.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "tools/synth/noise.hpp"

namespace agronav {
namespace {

constexpr int kSmallestLevel = 4;  // texels a side of the coarsest pyramid level

// Mirrored repetition: ... 2 1 0 | 0 1 2 ... n-1 | n-1 n-2 ... (period 2n).
inline int Mirror(long long i, int n) {
  const long long period = 2LL * n;
  long long m = i % period;
  if (m < 0) m += period;
  return static_cast<int>(m < n ? m : period - 1 - m);
}

// The share of a patch's pixels that are of a kind, from a summed-area table.
double Share(const cv::Mat& integral, int x, int y, int side) {
  const double sum = integral.at<double>(y + side, x + side) - integral.at<double>(y, x + side) -
                     integral.at<double>(y + side, x) + integral.at<double>(y, x);
  return sum / (double(side) * side);
}

struct Candidates {
  std::vector<cv::Rect> soil, leaf;
};

// Every patch position on a half-patch grid that is wholly (by the shares)
// soil or leaves.
Candidates FindPatches(const cv::Mat& labels, ClassSet set, const TextureBankOptions& o) {
  const cv::Mat vegetation = VegetationLabels(labels, set);
  cv::Mat is_soil, is_leaf, soil_sum, leaf_sum;
  cv::compare(labels, cv::Scalar(agroscapes::kSoil), is_soil, cv::CMP_EQ);  // soil is class 0 in both sets
  cv::compare(vegetation, cv::Scalar(1), is_leaf, cv::CMP_EQ);
  cv::integral(is_soil / 255, soil_sum, CV_64F);
  cv::integral(is_leaf / 255, leaf_sum, CV_64F);
  Candidates c;
  const int side = o.patch_px, stride = std::max(1, side / 2);
  for (int y = 0; y + side <= labels.rows; y += stride)
    for (int x = 0; x + side <= labels.cols; x += stride) {
      if (Share(soil_sum, x, y, side) >= o.min_soil_share) c.soil.emplace_back(x, y, side, side);
      else if (Share(leaf_sum, x, y, side) >= o.min_leaf_share) c.leaf.emplace_back(x, y, side, side);
    }
  return c;
}

// At most `count` of the candidates, drawn without replacement.
std::vector<cv::Rect> Draw(std::vector<cv::Rect> candidates, int count, std::mt19937& rng) {
  std::shuffle(candidates.begin(), candidates.end(), rng);
  if (static_cast<int>(candidates.size()) > count) candidates.resize(count);
  return candidates;
}

bool IsTrainingSplit(const std::string& split) { return !split.empty() && split != "test" && split != "val"; }

}  // namespace

SurfaceTexture::SurfaceTexture(const cv::Mat& patch_bgr) {
  if (patch_bgr.type() != CV_8UC3 || patch_bgr.rows != patch_bgr.cols || patch_bgr.cols < 16)
    throw InputError("texture patch: expected a square BGR image of at least 16 px, got " +
                     std::to_string(patch_bgr.cols) + "x" + std::to_string(patch_bgr.rows));
  cv::Mat colour;
  patch_bgr.convertTo(colour, CV_32FC3, 1.0, 1.0);  // + 1: no division by a black pixel
  const cv::Scalar mean = cv::mean(colour);
  mean_ = {mean[0] - 1, mean[1] - 1, mean[2] - 1};
  // Detail: the patch over its slow light (a blur of a third of its side),
  // mirrored at the borders as it will be repeated.
  cv::Mat slow, detail;
  cv::GaussianBlur(colour, slow, cv::Size(0, 0), patch_bgr.cols / 3.0, 0, cv::BORDER_REFLECT);
  cv::divide(colour, slow, detail);
  cv::min(cv::max(detail, 0.25), 2.5, detail);  // specular glints and black holes stay bounded
  detail_.push_back(detail);
  while (detail_.back().cols / 2 >= kSmallestLevel) {
    cv::Mat half;
    cv::resize(detail_.back(), half, cv::Size(detail_.back().cols / 2, detail_.back().rows / 2), 0, 0, cv::INTER_AREA);
    detail_.push_back(half);
  }
  // The coarsest level is the plain mean: far enough away, the texture is its colour.
  detail_.push_back(cv::Mat(1, 1, CV_32FC3, cv::mean(detail_.back())));
}

cv::Vec3d SurfaceTexture::Detail(double u, double v, double footprint) const {
  const int levels = static_cast<int>(detail_.size());
  const int level = std::clamp(footprint > 1 ? static_cast<int>(std::log2(footprint)) : 0, 0, levels - 1);
  const cv::Mat& d = detail_[level];
  const double scale = static_cast<double>(d.cols) / detail_.front().cols;
  const double x = u * scale - 0.5, y = v * scale - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const double tx = x - fx, ty = y - fy;
  const auto ix = static_cast<long long>(fx), iy = static_cast<long long>(fy);
  const int x0 = Mirror(ix, d.cols), x1 = Mirror(ix + 1, d.cols);
  const auto* r0 = d.ptr<cv::Vec3f>(Mirror(iy, d.rows));
  const auto* r1 = d.ptr<cv::Vec3f>(Mirror(iy + 1, d.rows));
  cv::Vec3d out;
  for (int c = 0; c < 3; ++c) {
    const double top = r0[x0][c] + (r0[x1][c] - r0[x0][c]) * tx;
    const double bottom = r1[x0][c] + (r1[x1][c] - r1[x0][c]) * tx;
    out[c] = top + (bottom - top) * ty;
  }
  return out;
}

cv::Vec3d SurfaceTexture::Scattered(double u, double v, double footprint, std::uint32_t seed) const {
  // Cells a third of the patch: a cell's pixels lie within one cell of its
  // centre, so its window of the patch (two thirds of it) can be placed
  // wholly inside the patch: no mirrored copy ever shows.
  const double n = size(), cell = n / 3;
  const double gu = u / cell - 0.5, gv = v / cell - 0.5;  // between the four nearest cells' centres
  const double fu = std::floor(gu), fv = std::floor(gv);
  const double su = gu - fu, sv = gv - fv;
  const double wu[2] = {1 - su * su * (3 - 2 * su), su * su * (3 - 2 * su)};
  const double wv[2] = {1 - sv * sv * (3 - 2 * sv), sv * sv * (3 - 2 * sv)};
  cv::Vec3d sum(0, 0, 0);
  double squares = 0;
  for (int b = 0; b < 2; ++b)
    for (int a = 0; a < 2; ++a) {
      const double w = wu[a] * wv[b];
      if (w < 1e-6) continue;
      const auto i = static_cast<std::int64_t>(fu) + a, j = static_cast<std::int64_t>(fv) + b;
      const synth::Uniform4 h = synth::Hash4(i, j, seed);
      // The pixel from its cell's centre, in one of 8 orientations, read
      // around a random point at least a cell from the patch's borders.
      double x = u - (i + 0.5) * cell, y = v - (j + 0.5) * cell;
      const int orientation = static_cast<int>(h.v[2] * 8);
      if (orientation & 1) x = -x;
      if (orientation & 2) y = -y;
      if (orientation & 4) std::swap(x, y);
      sum += w * (Detail(cell * (1 + h.v[0]) + x, cell * (1 + h.v[1]) + y, footprint) - cv::Vec3d(1, 1, 1));
      squares += w * w;
    }
  const cv::Vec3d d = cv::Vec3d(1, 1, 1) + sum / std::sqrt(squares);
  return {std::clamp(d[0], 0.2, 3.0), std::clamp(d[1], 0.2, 3.0), std::clamp(d[2], 0.2, 3.0)};
}

void TextureBankOptions::Validate() const {
  if (patch_px < 16 || patch_px > 512)
    throw ConfigError("textures.patch_px = " + std::to_string(patch_px) + ": must be in [16, 512]");
  if (long_side_px < patch_px)
    throw ConfigError("textures.long_side_px = " + std::to_string(long_side_px) + ": must be at least patch_px");
  if (!(min_soil_share > 0 && min_soil_share <= 1) || !(min_leaf_share > 0 && min_leaf_share <= 1))
    throw ConfigError("textures: min_soil_share and min_leaf_share must be in (0, 1]");
  if (per_image < 1 || max_patches < 1) throw ConfigError("textures: per_image and max_patches must be >= 1");
}

TextureBank CutTextureBank(const std::vector<const SegDataset*>& sources, const TextureBankOptions& o,
                           std::uint32_t seed) {
  o.Validate();
  std::mt19937 rng(seed);
  // Patches of every image first, then an even draw over all of them: no
  // source with more images than another fills the bank alone.
  std::vector<cv::Mat> soil, leaf;
  for (const SegDataset* source : sources) {
    for (size_t i = 0; i < source->size(); ++i) {
      const SegSample sample = source->Get(i);
      const double scale = static_cast<double>(o.long_side_px) / std::max(sample.image.cols, sample.image.rows);
      cv::Mat image, labels;
      cv::resize(sample.image, image, cv::Size(), scale, scale, cv::INTER_AREA);
      cv::resize(sample.labels, labels, image.size(), 0, 0, cv::INTER_NEAREST);
      const Candidates c = FindPatches(labels, source->classes(), o);
      for (const cv::Rect& r : Draw(c.soil, o.per_image, rng)) soil.push_back(image(r).clone());
      for (const cv::Rect& r : Draw(c.leaf, o.per_image, rng)) leaf.push_back(image(r).clone());
    }
  }
  std::shuffle(soil.begin(), soil.end(), rng);
  std::shuffle(leaf.begin(), leaf.end(), rng);
  TextureBank bank;
  for (size_t i = 0; i < soil.size() && static_cast<int>(i) < o.max_patches; ++i) bank.soil.emplace_back(soil[i]);
  for (size_t i = 0; i < leaf.size() && static_cast<int>(i) < o.max_patches; ++i) bank.leaf.emplace_back(leaf[i]);
  return bank;
}

TextureBank CutTextureBank(const std::vector<std::string>& specs, const TextureBankOptions& options,
                           std::uint32_t seed) {
  std::vector<std::unique_ptr<SegDataset>> open;
  std::vector<const SegDataset*> sources;
  for (const std::string& text : specs) {
    const DatasetSpec spec = ParseDatasetSpec(text);
    if (!IsTrainingSplit(spec.split))
      throw ConfigError("textures '" + text + "': textures are cut from training images only; name a training split (e.g. " +
                        spec.kind + ":" + spec.path + ":train)");
    open.push_back(OpenSegDataset(spec));
    sources.push_back(open.back().get());
  }
  TextureBank bank = CutTextureBank(sources, options, seed);
  if (bank.soil.empty()) {
    std::string names;
    for (const std::string& s : specs) names += (names.empty() ? "" : ", ") + s;
    throw InputError("textures: no patch of bare soil (" + std::to_string(options.patch_px) + " px, " +
                     std::to_string(options.min_soil_share) + " soil) in " + names);
  }
  return bank;
}

cv::Mat TextureBankSheet(const TextureBank& bank, int columns) {
  constexpr int kTile = 64;
  std::vector<cv::Mat> tiles;
  auto add = [&](const std::vector<SurfaceTexture>& textures) {
    for (const SurfaceTexture& t : textures) {
      // The patch as the renderer sees it: its detail times its colour.
      cv::Mat tile(kTile, kTile, CV_8UC3);
      for (int y = 0; y < kTile; ++y)
        for (int x = 0; x < kTile; ++x) {
          const double s = static_cast<double>(t.size()) / kTile;
          const cv::Vec3d d = t.Detail((x + 0.5) * s, (y + 0.5) * s, s);
          for (int c = 0; c < 3; ++c) tile.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<std::uint8_t>(d[c] * t.mean_bgr()[c]);
        }
      tiles.push_back(tile);
    }
  };
  add(bank.soil);
  add(bank.leaf);
  if (tiles.empty()) return cv::Mat(kTile, kTile, CV_8UC3, cv::Scalar::all(0));
  columns = std::max(1, std::min(columns, static_cast<int>(tiles.size())));
  const int rows = (static_cast<int>(tiles.size()) + columns - 1) / columns;
  cv::Mat sheet(rows * kTile, columns * kTile, CV_8UC3, cv::Scalar::all(0));
  for (size_t i = 0; i < tiles.size(); ++i)
    tiles[i].copyTo(sheet(cv::Rect(static_cast<int>(i % columns) * kTile, static_cast<int>(i / columns) * kTile, kTile, kTile)));
  return sheet;
}

}  // namespace agronav
