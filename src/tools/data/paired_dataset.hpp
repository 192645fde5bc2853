// Internal: data sets made of (image, annotation) file pairs. Each format is a
// listing function plus a decoder; loading and validation are shared here.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "agronav/tools/datasets.hpp"

namespace agronav::data {

struct FilePair {
  std::string id;
  std::string image;
  std::string annotation;
};

// Decodes an annotation file into class indices for an image of `size`.
using LabelDecoder = std::function<cv::Mat(const std::string& path, ImageSize size)>;
// Decodes an annotation file into lines in the pixels of an image of `size`.
using LineDecoder = std::function<std::vector<Line>(const std::string& path, ImageSize size)>;
// Reads the true centerline of a sample, where the format has one.
using CenterlineDecoder = std::function<std::vector<Point>(const FilePair& pair)>;
// Reads the class mask of a sample (adaptation set), where the format has one.
using SampleLabelDecoder = std::function<cv::Mat(const FilePair& pair, ImageSize size)>;
// Reads more lines of a sample (its unsure ones), where the format has them.
using SampleLinesDecoder = std::function<std::vector<Line>(const FilePair& pair, ImageSize size)>;

class PairedSegDataset : public SegDataset {
 public:
  PairedSegDataset(std::string name, ClassSet classes, std::vector<FilePair> pairs, LabelDecoder decode);
  std::string name() const override { return name_; }
  ClassSet classes() const override { return classes_; }
  size_t size() const override { return pairs_.size(); }
  SegSample Get(size_t index) const override;

 private:
  std::string name_;
  ClassSet classes_;
  std::vector<FilePair> pairs_;
  LabelDecoder decode_;
};

class PairedLineDataset : public LineDataset {
 public:
  PairedLineDataset(std::string name, std::string line_kind, std::vector<FilePair> pairs, LineDecoder decode,
                    CenterlineDecoder centerline = {}, SampleLabelDecoder labels = {},
                    SampleLinesDecoder unsure_lines = {});
  std::string name() const override { return name_; }
  std::string line_kind() const override { return kind_; }
  size_t size() const override { return pairs_.size(); }
  LineSample Get(size_t index) const override;

 private:
  std::string name_;
  std::string kind_;
  std::vector<FilePair> pairs_;
  LineDecoder decode_;
  CenterlineDecoder centerline_;
  SampleLabelDecoder labels_;
  SampleLinesDecoder unsure_lines_;
};

// The image next to `stem` in `dir` with any usual extension (.jpg, .JPG,
// .jpeg, .png, .PNG), or "" when there is none.
std::string FindImage(const std::string& dir, const std::string& stem);

// Stems listed one per line (blank lines and surrounding spaces ignored).
std::vector<std::string> ReadStemList(const std::string& path);

// Regular files of `dir` whose names end with `suffix`, sorted naturally.
std::vector<std::string> ListFiles(const std::string& dir, const std::string& suffix);

// Throws InputError unless `dir` is a directory.
void RequireDirectory(const std::string& dir, const std::string& what);

// Pairs <stem><suffix> in `annotation_dir` with the image of the same stem
// in `image_dir`, for the stems listed in `split_file` or, when it is empty,
// for every annotation file. A missing image or annotation throws.
std::vector<FilePair> PairSplit(const std::string& split_file, const std::string& annotation_dir,
                                const std::string& suffix, const std::string& image_dir);

// Every annotation file of `annotation_dir` with its image (PairSplit without a split).
std::vector<FilePair> PairByStem(const std::string& annotation_dir, const std::string& suffix,
                                 const std::string& image_dir);

// "kind:path" or "kind:path:split", the name a data set reports.
std::string SpecName(const DatasetSpec& spec);

// Keeps the pairs whose numeric id passes `in_split`.
std::vector<FilePair> FilterById(std::vector<FilePair> pairs, const std::function<bool(long)>& in_split);

// The number a data set's file name starts with (CRDLD's "12", CWFID's
// "012_annotation"); InputError naming `path` when it has none.
long NumericId(const std::string& name, const std::string& path);

}  // namespace agronav::data
