#include "models/seg/model_file.hpp"

#include <cmath>
#include <map>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "nn/layers.hpp"
#include "nn/model_archive.hpp"

namespace agronav {
namespace {
constexpr const char* kKind = "segmentation";
constexpr const char* kInt8Ranges = "int8_ranges";

// One line per calibrated layer: "<module path> <input range> <output range>".
std::string FormatRanges(const std::map<std::string, nn::ActivationRanges>& ranges) {
  std::ostringstream out;
  out.precision(9);
  for (const auto& [path, r] : ranges)
    if (r.output > 0) out << path << ' ' << r.input << ' ' << r.output << '\n';
  return out.str();
}

std::map<std::string, nn::ActivationRanges> ParseRanges(const std::string& text, const std::string& path) {
  std::map<std::string, nn::ActivationRanges> ranges;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream fields(line);
    std::string layer;
    nn::ActivationRanges r;
    std::string rest;
    if (!(fields >> layer >> r.input >> r.output) || (fields >> rest) || !(r.input >= 0) || !(r.output > 0) ||
        !std::isfinite(r.input) || !std::isfinite(r.output))
      throw InputError(path + ": malformed int8 calibration line '" + line + "'");
    ranges[layer] = r;
  }
  return ranges;
}
}  // namespace

void SaveSegModel(const SegModel& model, const std::string& path) {
  ModelArchiveWriter archive(kKind);
  archive.Put("architecture", model.info.architecture);
  archive.Put("class_set", ToString(model.info.classes));
  archive.Put("num_classes", static_cast<int64_t>(model.info.num_classes));
  archive.PutWeights(*model.network);
  if (const std::string ranges = FormatRanges(nn::Int8Ranges(*model.network)); !ranges.empty())
    archive.Put(kInt8Ranges, ranges);
  archive.Save(path);
}

SegModel LoadSegModel(const std::string& path) {
  ModelArchiveReader archive(path, kKind);
  SegModel model;
  model.info.path = path;
  model.info.architecture = archive.String("architecture");
  try {
    model.info.classes = ParseClassSet(archive.String("class_set"));
  } catch (const ConfigError& e) {
    throw InputError(path + ": " + e.what());
  }
  model.info.num_classes = static_cast<int>(archive.Int("num_classes"));
  if (model.info.num_classes != static_cast<int>(Classes(model.info.classes).size()))
    throw InputError(path + ": " + std::to_string(model.info.num_classes) + " classes recorded for class set " +
                     ToString(model.info.classes));
  try {
    model.network = nn::MakeSegNetwork(model.info.architecture, model.info.num_classes);
  } catch (const ConfigError& e) {
    throw InputError(path + ": " + e.what());
  }
  archive.LoadWeights(*model.network);
  if (archive.Has(kInt8Ranges)) {
    const auto ranges = ParseRanges(archive.String(kInt8Ranges), path);
    try {
      nn::SetInt8Ranges(*model.network, ranges);
    } catch (const std::invalid_argument& e) {
      throw InputError(path + ": int8 calibration: " + e.what());
    }
    model.info.int8_layers = static_cast<int>(ranges.size());
  }
  for (const auto& p : model.network->parameters()) model.info.parameters += p.numel();
  return model;
}

SegModel NewSegModel(const std::string& architecture, ClassSet classes, int num_classes) {
  SegModel model;
  model.network = nn::MakeSegNetwork(architecture, num_classes);
  model.info.architecture = architecture;
  model.info.classes = classes;
  model.info.num_classes = num_classes;
  return model;
}

torch::Tensor NormalizeForSegmentation(const torch::Tensor& rgb) {
  const torch::Tensor mean = torch::tensor({123.675f, 116.28f, 103.53f}).view({1, 3, 1, 1});
  const torch::Tensor stdev = torch::tensor({58.395f, 57.12f, 57.375f}).view({1, 3, 1, 1});
  return (rgb.to(torch::kFloat) - mean) / stdev;
}

cv::Mat SegmentWith(nn::SegNetwork& network, const cv::Mat& frame_bgr, int input_width, bool channels_last,
                    cv::Mat* confidence) {
  if (frame_bgr.empty() || frame_bgr.type() != CV_8UC3) throw InputError("segmenter input must be an 8-bit BGR image");
  auto multiple_of_8 = [](double v) { return std::max(8, static_cast<int>(std::lround(v / 8)) * 8); };
  const double scale = input_width > 0 ? static_cast<double>(input_width) / frame_bgr.cols : 1.0;
  const cv::Size size(multiple_of_8(frame_bgr.cols * scale), multiple_of_8(frame_bgr.rows * scale));
  cv::Mat rgb;
  cv::resize(frame_bgr, rgb, size, 0, 0, cv::INTER_LINEAR);
  cv::cvtColor(rgb, rgb, cv::COLOR_BGR2RGB);

  torch::InferenceMode inference;
  torch::Tensor x = torch::from_blob(rgb.data, {1, size.height, size.width, 3}, torch::kUInt8).permute({0, 3, 1, 2});
  x = NormalizeForSegmentation(x).to(nn::WeightType(network));
  if (channels_last) x = x.contiguous(at::MemoryFormat::ChannelsLast);
  torch::Tensor labels;
  if (confidence) {
    // The resized logits themselves, for their softmax; float32 (bfloat16
    // ones would tie in the argmax).
    const torch::Tensor logits = nn::Resize(network.forward(x), {frame_bgr.rows, frame_bgr.cols});
    labels = logits.argmax(1).to(torch::kUInt8);
    const torch::Tensor top = std::get<0>(torch::softmax(logits, 1).max(1)).squeeze(0).contiguous();
    *confidence = cv::Mat(frame_bgr.rows, frame_bgr.cols, CV_32FC1, top.data_ptr<float>()).clone();
  } else {
    labels = nn::LabelsAt(network, x, {frame_bgr.rows, frame_bgr.cols});
  }
  labels = labels.squeeze(0).contiguous();
  return cv::Mat(frame_bgr.rows, frame_bgr.cols, CV_8UC1, labels.data_ptr<std::uint8_t>()).clone();
}

}  // namespace agronav
