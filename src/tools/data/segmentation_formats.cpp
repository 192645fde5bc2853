// Segmentation formats: Agroscapes, CVAT colour masks, CWFID, Peanut,
// perspective-veg, DPA maize, Cityscapes.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "tools/data/formats.hpp"
#include "tools/data/paired_dataset.hpp"

namespace agronav {
namespace fs = std::filesystem;
using data::FilePair;

cv::Mat LabelsFromColours(const cv::Mat& colour_bgr, const std::vector<PaletteEntry>& palette, const std::string& what) {
  cv::Mat labels(colour_bgr.size(), CV_8UC1);
  for (int y = 0; y < colour_bgr.rows; ++y) {
    const auto* p = colour_bgr.ptr<cv::Vec3b>(y);
    auto* l = labels.ptr<std::uint8_t>(y);
    for (int x = 0; x < colour_bgr.cols; ++x) {
      const auto hit = std::find_if(palette.begin(), palette.end(), [&](const PaletteEntry& e) { return e.bgr == p[x]; });
      if (hit == palette.end())
        throw InputError(what + ": colour (R " + std::to_string(p[x][2]) + ", G " + std::to_string(p[x][1]) + ", B " +
                         std::to_string(p[x][0]) + ") at (" + std::to_string(x) + ", " + std::to_string(y) +
                         ") is not in the palette");
      l[x] = hit->label;
    }
  }
  return labels;
}

std::vector<PaletteEntry> ParseCvatLabelmap(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open labelmap");
  std::vector<PaletteEntry> palette;
  const auto& classes = Classes(ClassSet::kAgroscapes);
  int line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    const auto colon = line.find(':');
    const auto second = line.find(':', colon + 1);
    if (colon == std::string::npos || second == std::string::npos)
      throw InputError(path + ":" + std::to_string(line_number) + ": expected 'name:r,g,b:parts:actions'");
    std::string name = line.substr(0, colon);
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
    int r, g, b;
    char c1, c2;
    std::istringstream rgb(line.substr(colon + 1, second - colon - 1));
    if (!(rgb >> r >> c1 >> g >> c2 >> b) || c1 != ',' || c2 != ',' || r < 0 || r > 255 || g < 0 || g > 255 || b < 0 ||
        b > 255)
      throw InputError(path + ":" + std::to_string(line_number) + ": bad colour in '" + line + "'");
    std::uint8_t label = kIgnoreLabel;
    if (name != "background") {
      const auto it = std::find_if(classes.begin(), classes.end(), [&](const ClassInfo& c) { return c.name == name; });
      if (it == classes.end())
        throw InputError(path + ":" + std::to_string(line_number) + ": label '" + name +
                         "' is not an Agroscapes class (soil, crop, weed, sky, human, vehicle, building, fence, other)");
      label = static_cast<std::uint8_t>(it - classes.begin());
    }
    palette.push_back({cv::Vec3b(b, g, r), label});
  }
  if (palette.empty()) throw InputError(path + ": labelmap has no labels");
  return palette;
}

cv::Mat VegetationLabels(const cv::Mat& labels, ClassSet set) {
  LabelMap map;
  map.fill(0);
  map[kIgnoreLabel] = kIgnoreLabel;
  if (set == ClassSet::kAgroscapes) map[agroscapes::kCrop] = map[agroscapes::kWeed] = 1;
  else map[adaptation::kVegetation] = 1;
  return RemapLabels(labels, map);
}

namespace data {
namespace {

// Black soil, green crop, red weed (CWFID, Peanut).
const std::vector<PaletteEntry> kCropWeedPalette = {
    {cv::Vec3b(0, 0, 0), agroscapes::kSoil},
    {cv::Vec3b(0, 255, 0), agroscapes::kCrop},
    {cv::Vec3b(0, 0, 255), agroscapes::kWeed},
};

LabelDecoder ColourDecoder(std::vector<PaletteEntry> palette) {
  return [palette = std::move(palette)](const std::string& path, ImageSize) {
    return LabelsFromColours(ReadImage(path), palette, path);
  };
}

std::unique_ptr<SegDataset> Agroscapes(const DatasetSpec& spec) {
  const std::string images = spec.path + "/images", labels = spec.path + "/labels";
  RequireDirectory(images, "agroscapes images");
  RequireDirectory(labels, "agroscapes labels");
  const std::string split = spec.split.empty() ? "" : spec.path + "/splits/" + spec.split + ".txt";
  std::vector<FilePair> pairs = PairSplit(split, labels, ".png", images);
  // Labels are 8-bit class indices. A palette PNG (which OpenCV reads as
  // colours) is mapped back through the Agroscapes palette.
  std::vector<PaletteEntry> palette;
  const auto& classes = Classes(ClassSet::kAgroscapes);
  for (size_t i = 0; i < classes.size(); ++i)
    palette.push_back({cv::Vec3b(classes[i].rgb[2], classes[i].rgb[1], classes[i].rgb[0]), static_cast<std::uint8_t>(i)});
  return std::make_unique<PairedSegDataset>(SpecName(spec), ClassSet::kAgroscapes, std::move(pairs),
                                            [palette](const std::string& path, ImageSize) {
                                              cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
                                              if (raw.empty()) throw InputError(path + ": cannot decode label");
                                              if (raw.type() == CV_8UC3) return LabelsFromColours(raw, palette, path);
                                              return ReadLabelImage(path);
                                            });
}

std::unique_ptr<SegDataset> Cvat(const DatasetSpec& spec) {
  const std::string masks = spec.path + "/SegmentationClass", images = spec.path + "/JPEGImages";
  RequireDirectory(masks, "CVAT SegmentationClass");
  const std::vector<PaletteEntry> palette = ParseCvatLabelmap(spec.path + "/labelmap.txt");
  const std::string split = spec.split.empty() ? "" : spec.path + "/ImageSets/Segmentation/" + spec.split + ".txt";
  std::vector<FilePair> pairs = PairSplit(split, masks, ".png", images);
  return std::make_unique<PairedSegDataset>(SpecName(spec), ClassSet::kAgroscapes, std::move(pairs),
                                            ColourDecoder(palette));
}

std::unique_ptr<SegDataset> Cwfid(const DatasetSpec& spec) {
  RequireDirectory(spec.path + "/images", "CWFID images");
  std::vector<long> ids;
  if (spec.split.empty()) {
    for (const std::string& name : ListFiles(spec.path + "/annotations", "_annotation.png"))
      ids.push_back(NumericId(name, spec.path + "/annotations/" + name));
  } else {
    const std::string split_file = spec.path + "/train_test_split.yaml";
    try {
      const YAML::Node node = YAML::LoadFile(split_file)[spec.split];
      if (!node || !node.IsSequence()) throw InputError(split_file + ": no split '" + spec.split + "' (train or test)");
      ids = node.as<std::vector<long>>();
    } catch (const YAML::Exception& e) {
      throw InputError(split_file + ": " + e.what());
    }
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<FilePair> pairs;
  for (long id : ids) {
    char stem[16];
    std::snprintf(stem, sizeof stem, "%03ld", id);
    const std::string image = FindImage(spec.path + "/images", std::string(stem) + "_image");
    if (image.empty()) throw InputError(spec.path + "/images: no image for CWFID id " + stem);
    pairs.push_back({stem, image, spec.path + "/annotations/" + stem + "_annotation.png"});
  }
  return std::make_unique<PairedSegDataset>(SpecName(spec), ClassSet::kAgroscapes, std::move(pairs), ColourDecoder(kCropWeedPalette));
}

// images/STEM.* paired with <labels>/STEM.png, split by name order: every
// fifth pair (the first included) is test, the rest train.
std::vector<FilePair> PairsSplitByOrder(const DatasetSpec& spec, const std::string& what, const std::string& labels) {
  RequireDirectory(spec.path + "/images", what + " images");
  RequireDirectory(spec.path + "/" + labels, what + " " + labels);
  if (!spec.split.empty() && spec.split != "train" && spec.split != "test")
    throw InputError(spec.kind + ": no split '" + spec.split + "' (train or test)");
  std::vector<FilePair> pairs;
  const std::vector<std::string> names = ListFiles(spec.path + "/" + labels, ".png");
  for (size_t i = 0; i < names.size(); ++i) {
    const bool test = i % 5 == 0;
    if ((spec.split == "test" && !test) || (spec.split == "train" && test)) continue;
    const std::string stem = fs::path(names[i]).stem().string();
    const std::string image = FindImage(spec.path + "/images", stem);
    if (image.empty()) throw InputError(spec.path + "/images: no image for " + labels + "/" + names[i]);
    pairs.push_back({stem, image, spec.path + "/" + labels + "/" + names[i]});
  }
  return pairs;
}

std::unique_ptr<SegDataset> Peanut(const DatasetSpec& spec) {
  return std::make_unique<PairedSegDataset>(SpecName(spec), ClassSet::kAgroscapes,
                                            PairsSplitByOrder(spec, "Peanut", "labels"), ColourDecoder(kCropWeedPalette));
}

// Vegetation as 255 and soil as 0 in a one-channel mask (threshold at 128).
cv::Mat VegetationMaskLabels(const std::string& path, ImageSize) {
  cv::Mat mask = ReadLabelImage(path);
  cv::Mat labels(mask.size(), CV_8UC1, cv::Scalar(adaptation::kSoil));
  labels.setTo(adaptation::kVegetation, mask >= 128);
  return labels;
}

std::unique_ptr<SegDataset> PerspectiveVeg(const DatasetSpec& spec) {
  // Two images, held out of every training: a split would read as a subset that is not there.
  if (!spec.split.empty())
    throw InputError("perspective-veg:" + spec.path + ":" + spec.split +
                     ": the set has no splits (two images, held out of every training); drop ':" + spec.split + "'");
  RequireDirectory(spec.path, "perspective-veg");
  std::vector<FilePair> pairs;
  for (const std::string& name : ListFiles(spec.path, ".png")) {
    const std::string stem = fs::path(name).stem().string();
    const std::string image = FindImage(spec.path, stem);
    // FindImage prefers .jpg/.JPG over the mask's own .png.
    if (image.empty() || fs::path(image).extension() == ".png") continue;
    pairs.push_back({stem, image, spec.path + "/" + name});
  }
  return std::make_unique<PairedSegDataset>(SpecName(spec), ClassSet::kAdaptation, std::move(pairs), VegetationMaskLabels);
}

// DPA maize (Riehle et al. 2020): images/NAME.jpg, masks/NAME.png (255 plant,
// crop and weeds alike), split by name order as Peanut is.
std::unique_ptr<SegDataset> DpaMaize(const DatasetSpec& spec) {
  return std::make_unique<PairedSegDataset>(SpecName(spec), ClassSet::kAdaptation,
                                            PairsSplitByOrder(spec, "DPA maize", "masks"), VegetationMaskLabels);
}

std::unique_ptr<SegDataset> Cityscapes(const DatasetSpec& spec) {
  if (spec.split.empty()) throw InputError("cityscapes:" + spec.path + ": a split is needed (train, val or test)");
  const std::string gt = spec.path + "/gtFine/" + spec.split;
  const std::string left = spec.path + "/leftImg8bit/" + spec.split;
  RequireDirectory(gt, "Cityscapes gtFine/" + spec.split);
  std::vector<std::string> cities;
  for (const auto& entry : fs::directory_iterator(gt))
    if (entry.is_directory()) cities.push_back(entry.path().filename().string());
  std::sort(cities.begin(), cities.end());
  const std::string suffix = "_gtFine_labelIds.png";
  std::vector<FilePair> pairs;
  for (const std::string& city : cities) {
    for (const std::string& name : ListFiles(gt + "/" + city, suffix)) {
      const std::string base = name.substr(0, name.size() - suffix.size());
      const std::string image = left + "/" + city + "/" + base + "_leftImg8bit.png";
      if (!fs::exists(image)) throw InputError(image + ": missing image for " + gt + "/" + city + "/" + name);
      pairs.push_back({base, image, gt + "/" + city + "/" + name});
    }
  }
  const LabelMap table = CityscapesToAdaptation(CityscapesIds::kLabelIds);
  return std::make_unique<PairedSegDataset>(SpecName(spec), ClassSet::kAdaptation,
                                            std::move(pairs), [table](const std::string& path, ImageSize) {
                                              return RemapLabels(ReadLabelImage(path), table);
                                            });
}

}  // namespace

std::unique_ptr<SegDataset> OpenSegFormat(const DatasetSpec& spec) {
  if (spec.kind == "agroscapes") return Agroscapes(spec);
  if (spec.kind == "cvat") return Cvat(spec);
  if (spec.kind == "cwfid") return Cwfid(spec);
  if (spec.kind == "peanut") return Peanut(spec);
  if (spec.kind == "perspective-veg") return PerspectiveVeg(spec);
  if (spec.kind == "dpa-maize") return DpaMaize(spec);
  if (spec.kind == "cityscapes") return Cityscapes(spec);
  throw ConfigError("unknown segmentation data set kind '" + spec.kind +
                    "' (agroscapes, cvat, cwfid, peanut, perspective-veg, dpa-maize, cityscapes)");
}

}  // namespace data
}  // namespace agronav
