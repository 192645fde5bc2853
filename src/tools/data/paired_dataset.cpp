#include "tools/data/paired_dataset.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "agronav/error.hpp"
#include "agronav/frame_source.hpp"
#include "agronav/image_io.hpp"

namespace agronav::data {
namespace fs = std::filesystem;

PairedSegDataset::PairedSegDataset(std::string name, ClassSet classes, std::vector<FilePair> pairs,
                                   LabelDecoder decode)
    : name_(std::move(name)), classes_(classes), pairs_(std::move(pairs)), decode_(std::move(decode)) {
  if (pairs_.empty()) throw InputError(name_ + ": no samples found");
}

SegSample PairedSegDataset::Get(size_t index) const {
  const FilePair& pair = pairs_.at(index);
  SegSample sample{pair.id, pair.image, pair.annotation, ReadImage(pair.image), {}};
  const ImageSize size{sample.image.cols, sample.image.rows};
  sample.labels = decode_(pair.annotation, size);
  if (sample.labels.size() != sample.image.size())
    throw InputError(pair.annotation + ": label size " + std::to_string(sample.labels.cols) + "x" +
                     std::to_string(sample.labels.rows) + " differs from image size " + std::to_string(size.width) +
                     "x" + std::to_string(size.height));
  const int classes = static_cast<int>(Classes(classes_).size());
  for (int y = 0; y < sample.labels.rows; ++y) {
    const auto* l = sample.labels.ptr<std::uint8_t>(y);
    for (int x = 0; x < sample.labels.cols; ++x)
      if (l[x] >= classes && l[x] != kIgnoreLabel)
        throw InputError(pair.annotation + ": label value " + std::to_string(l[x]) + " at (" + std::to_string(x) +
                         ", " + std::to_string(y) + ") is not a class of " + ToString(classes_) + " (0-" +
                         std::to_string(classes - 1) + ", 255 = ignore)");
  }
  return sample;
}

PairedLineDataset::PairedLineDataset(std::string name, std::string line_kind, std::vector<FilePair> pairs,
                                     LineDecoder decode, CenterlineDecoder centerline, SampleLabelDecoder labels,
                                     SampleLinesDecoder unsure_lines)
    : name_(std::move(name)),
      kind_(std::move(line_kind)),
      pairs_(std::move(pairs)),
      decode_(std::move(decode)),
      centerline_(std::move(centerline)),
      labels_(std::move(labels)),
      unsure_lines_(std::move(unsure_lines)) {
  if (pairs_.empty()) throw InputError(name_ + ": no samples found");
}

LineSample PairedLineDataset::Get(size_t index) const {
  const FilePair& pair = pairs_.at(index);
  LineSample sample{pair.id, pair.image, ReadImage(pair.image), {}, {}, {}, {}};
  sample.lines = decode_(pair.annotation, {sample.image.cols, sample.image.rows});
  if (centerline_) sample.centerline = centerline_(pair);
  if (labels_) sample.labels = labels_(pair, {sample.image.cols, sample.image.rows});
  if (unsure_lines_) sample.unsure_lines = unsure_lines_(pair, {sample.image.cols, sample.image.rows});
  return sample;
}

std::string FindImage(const std::string& dir, const std::string& stem) {
  for (const char* ext : {".jpg", ".JPG", ".jpeg", ".png", ".PNG"}) {
    const fs::path p = fs::path(dir) / (stem + ext);
    if (fs::exists(p)) return p.string();
  }
  return "";
}

std::vector<std::string> ReadStemList(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open split file");
  std::vector<std::string> stems;
  for (std::string line; std::getline(in, line);) {
    const auto begin = line.find_first_not_of(" \t\r");
    if (begin == std::string::npos) continue;
    const auto end = line.find_last_not_of(" \t\r");
    stems.push_back(line.substr(begin, end - begin + 1));
  }
  return stems;
}

std::vector<std::string> ListFiles(const std::string& dir, const std::string& suffix) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      names.push_back(name);
  }
  if (ec) throw InputError(dir + ": cannot list directory (" + ec.message() + ")");
  std::sort(names.begin(), names.end(), NaturalLess);
  return names;
}

void RequireDirectory(const std::string& dir, const std::string& what) {
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a directory (" + what + ")");
}

std::vector<FilePair> PairSplit(const std::string& split_file, const std::string& annotation_dir,
                                const std::string& suffix, const std::string& image_dir) {
  std::vector<std::string> stems;
  if (!split_file.empty()) {
    stems = ReadStemList(split_file);
  } else {
    for (const std::string& name : ListFiles(annotation_dir, suffix)) stems.push_back(name.substr(0, name.size() - suffix.size()));
  }
  std::vector<FilePair> pairs;
  for (const std::string& stem : stems) {
    const std::string annotation = annotation_dir + "/" + stem + suffix;
    const std::string image = FindImage(image_dir, stem);
    if (image.empty()) throw InputError(annotation + ": no image with stem '" + stem + "' in " + image_dir);
    if (!fs::exists(annotation)) throw InputError(annotation + ": missing label for image " + image);
    pairs.push_back({stem, image, annotation});
  }
  return pairs;
}

std::vector<FilePair> PairByStem(const std::string& annotation_dir, const std::string& suffix,
                                 const std::string& image_dir) {
  return PairSplit("", annotation_dir, suffix, image_dir);
}

std::string SpecName(const DatasetSpec& spec) {
  return spec.kind + ":" + spec.path + (spec.split.empty() ? "" : ":" + spec.split);
}

std::vector<FilePair> FilterById(std::vector<FilePair> pairs, const std::function<bool(long)>& in_split) {
  pairs.erase(std::remove_if(pairs.begin(), pairs.end(),
                             [&](const FilePair& p) { return !in_split(NumericId(p.id, p.annotation)); }),
              pairs.end());
  return pairs;
}

long NumericId(const std::string& name, const std::string& path) {
  const char* begin = name.c_str();
  char* end = nullptr;
  errno = 0;
  const long id = std::strtol(begin, &end, 10);
  if (end == begin || errno == ERANGE || !std::isdigit(static_cast<unsigned char>(name[0])))
    throw InputError(path + ": the file name should start with the sample's number (as the data set names its files)");
  return id;
}

}  // namespace agronav::data
