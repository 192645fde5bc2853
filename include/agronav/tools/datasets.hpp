// Data sets: one interface for segmentation samples, one for line samples.
// A data set lists its samples when opened and loads one on Get(); every
// reader validates what it reads and throws InputError naming the file and
// the problem.
//
// Specs, as the CLI takes them: "KIND:PATH[:SPLIT]", e.g.
//   agroscapes:data/agronav/train:val   images/, labels/ (class indices), splits/<split>.txt
//   cvat:exports/field1                 CVAT "segmentation mask" export (labelmap.txt)
//   cwfid:../shared/data/cwfid:test     official split of train_test_split.yaml
//   peanut:../shared/data/peanut:test   fixed split: every 5th image (sorted) is test
//   perspective-veg:../shared/data/perspective-veg
//   dpa-maize:../shared/data/dpa-maize:test   images/, masks/ (255 plant); every 5th by name is test
//   cityscapes:data/cityscapes:val      gtFine *_labelIds.png, reorganized (adaptation set)
//   nkl:data/lines/val                  <stem>.jpg + <stem>.txt "N x1 y1 x2 y2 ..."
//   sel:../shared/data/sel-train:val    lines/NNNN.txt "x1, y1, x2, y2, W, H"; val: id % 10 == 0
//   crdld:../shared/data/crdld-train:val  row masks -> row lines; val: id % 10 == 7
//   pseudo-rows:adapt/pseudo:train      `agronav pseudo-label --rows`: rows/ (NKL), labels/, the trusted frames
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/classes.hpp"
#include "agronav/geometry.hpp"

namespace agronav {

struct DatasetSpec {
  std::string kind;
  std::string path;
  std::string split;  // empty: the whole set
};
// Parses "KIND:PATH[:SPLIT]"; throws ConfigError.
DatasetSpec ParseDatasetSpec(const std::string& spec);

struct SegSample {
  std::string id;
  std::string image_path;
  std::string label_path;
  cv::Mat image;   // BGR
  cv::Mat labels;  // CV_8UC1 class indices of classes(), 255 = ignore
};

// Not thread-safe: read from one thread at a time.
class SegDataset {
 public:
  virtual ~SegDataset() = default;
  virtual std::string name() const = 0;
  virtual ClassSet classes() const = 0;
  virtual size_t size() const = 0;
  virtual SegSample Get(size_t index) const = 0;
};

struct LineSample {
  std::string id;
  std::string image_path;
  cv::Mat image;            // BGR
  std::vector<Line> lines;  // in the image's pixels
  std::vector<Point> centerline;  // the true lane centre, where the data set has one
  // Adaptation-set class indices at the image's size, where the data set has
  // class masks (the synthetic sets); empty otherwise.
  cv::Mat labels;
  // Lines neither true nor false, where the data set has them: the rows a
  // pseudo-label's lattice places but nothing confirmed (pseudo-rows).
  std::vector<Line> unsure_lines;
};

// Not thread-safe: read from one thread at a time.
class LineDataset {
 public:
  virtual ~LineDataset() = default;
  virtual std::string name() const = 0;
  // "row" (crop-row centre lines), "boundary" (crop / soil) or "semantic" (SEL, NKL).
  virtual std::string line_kind() const = 0;
  virtual size_t size() const = 0;
  virtual LineSample Get(size_t index) const = 0;
};

std::unique_ptr<SegDataset> OpenSegDataset(const DatasetSpec& spec);
std::unique_ptr<LineDataset> OpenLineDataset(const DatasetSpec& spec);

// ---- formats, exposed for tests and tools ----

// Colour mask -> class indices by exact colour; a colour not in `palette`
// throws InputError naming `what` and the pixel. Palette colours are BGR.
struct PaletteEntry {
  cv::Vec3b bgr;
  std::uint8_t label;
};
cv::Mat LabelsFromColours(const cv::Mat& colour_bgr, const std::vector<PaletteEntry>& palette, const std::string& what);

// Parses a CVAT labelmap.txt ("name:r,g,b:parts:actions" lines) into a palette
// over the Agroscapes classes; "background" is ignore (255).
std::vector<PaletteEntry> ParseCvatLabelmap(const std::string& path);

// The DHT/NKL line annotation: one line "N x1 y1 x2 y2 ..." (pixels);
// endpoints are clamped to the image as the reference does.
std::vector<Line> ReadNklLines(const std::string& path, ImageSize size);
// The same annotation's text for `lines` (two decimals, a newline at the end).
std::string NklLinesText(const std::vector<Line>& lines);

// The SEL annotation: per row "x1, y1, x2, y2, W, H"; scaled to `size`.
std::vector<Line> ReadSelLines(const std::string& path, ImageSize size);

// CRDLD row masks (white centre polylines on black, JPEG): each row is fitted
// with a straight line where rows are apart (below the point where they
// converge) and extended border to border. Sorted by x at the bottom row.
std::vector<Line> RowLinesFromMask(const cv::Mat& label_gray);

// The crop / soil share of a class mask as a vegetation mask: 1 where the
// class is vegetation (crop, weed or vegetation), 0 elsewhere, 255 ignore.
cv::Mat VegetationLabels(const cv::Mat& labels, ClassSet set);

}  // namespace agronav
