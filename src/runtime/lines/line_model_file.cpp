#include "runtime/lines/line_model_file.hpp"

#include <cstring>

#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "nn/model_archive.hpp"

namespace agronav {
namespace {
constexpr const char* kKind = "lines";

void CheckKinds(const LineModelInfo& info) {
  if (info.line_kind != "boundary" && info.line_kind != "row" && info.line_kind != "semantic")
    throw ConfigError("line kind '" + info.line_kind + "': must be boundary, row or semantic");
  if (info.input_kind != "raw" && info.input_kind != "overlay")
    throw ConfigError("input kind '" + info.input_kind + "': must be raw or overlay");
  if (info.input.width < 32 || info.input.height < 32)
    throw ConfigError("line network input must be at least 32x32");
}
}  // namespace

LineModel MakeLineModel(const LineModelInfo& info) {
  CheckKinds(info);
  LineModel model{info, nn::LineNetwork(nn::LineNetworkOptions{info.backbone, info.numangle, info.numrho})};
  model.info.parameters = 0;
  for (const auto& p : model.network->parameters()) model.info.parameters += p.numel();
  return model;
}

void SaveLineModel(const LineModel& model, const std::string& path) {
  ModelArchiveWriter archive(kKind);
  archive.Put("backbone", model.info.backbone);
  archive.Put("numangle", static_cast<int64_t>(model.info.numangle));
  archive.Put("numrho", static_cast<int64_t>(model.info.numrho));
  archive.Put("input_width", static_cast<int64_t>(model.info.input.width));
  archive.Put("input_height", static_cast<int64_t>(model.info.input.height));
  archive.Put("line_kind", model.info.line_kind);
  archive.Put("input_kind", model.info.input_kind);
  archive.PutWeights(*model.network);
  archive.Save(path);
}

LineModel LoadLineModel(const std::string& path) {
  ModelArchiveReader archive(path, kKind);
  LineModelInfo info;
  info.path = path;
  info.backbone = archive.String("backbone");
  info.numangle = static_cast<int>(archive.Int("numangle"));
  info.numrho = static_cast<int>(archive.Int("numrho"));
  info.input = {static_cast<int>(archive.Int("input_width")), static_cast<int>(archive.Int("input_height"))};
  info.line_kind = archive.String("line_kind");
  info.input_kind = archive.String("input_kind");
  LineModel model;
  try {
    model = MakeLineModel(info);
  } catch (const ConfigError& e) {
    throw InputError(path + ": " + e.what());
  }
  model.info.path = path;
  archive.LoadWeights(*model.network);
  return model;
}

cv::Mat ResizeForLines(const cv::Mat& bgr, ImageSize input) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("line detector input must be a non-empty 8-bit BGR image");
  if (bgr.cols == input.width && bgr.rows == input.height) return bgr;
  const bool shrink = bgr.cols >= input.width && bgr.rows >= input.height;
  cv::Mat out;
  cv::resize(bgr, out, cv::Size(input.width, input.height), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

torch::Tensor LineBatch(const std::vector<cv::Mat>& images, bool channels_last) {
  const int64_t n = static_cast<int64_t>(images.size()), h = images.at(0).rows, w = images.at(0).cols;
  torch::Tensor batch = torch::empty({n, h, w, 3}, torch::kUInt8);
  for (int64_t i = 0; i < n; ++i) {
    cv::Mat rgb;
    cv::cvtColor(images[i], rgb, cv::COLOR_BGR2RGB);
    if (!rgb.isContinuous()) rgb = rgb.clone();
    std::memcpy(batch[i].data_ptr(), rgb.data, static_cast<size_t>(h * w * 3));
  }
  torch::Tensor x = nn::NormalizeForLines(batch.permute({0, 3, 1, 2}));
  return channels_last ? x.contiguous(at::MemoryFormat::ChannelsLast) : x.contiguous();
}

cv::Mat ProbabilityMap(const torch::Tensor& logits, int index) {
  const torch::Tensor p = torch::sigmoid(logits[index][0].detach().to(torch::kFloat)).contiguous();
  return cv::Mat(static_cast<int>(p.size(0)), static_cast<int>(p.size(1)), CV_32F, p.data_ptr<float>()).clone();
}

}  // namespace agronav
