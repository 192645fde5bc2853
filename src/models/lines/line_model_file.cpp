#include "models/lines/line_model_file.hpp"

#include <cstdint>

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

// Written straight into the channels-last layout through a table per
// channel: the same float operations as NormalizeForLines on every one of
// the 256 values (bit for bit; tests/models/lines/line_batch_test.cpp), at
// a sixth of the time of converting, permuting and normalizing the frame.
torch::Tensor LineBatch(const std::vector<cv::Mat>& images, bool channels_last) {
  const int64_t n = static_cast<int64_t>(images.size()), h = images.at(0).rows, w = images.at(0).cols;
  static const torch::Tensor table = [] {
    const torch::Tensor values = torch::arange(256, torch::kInt).to(torch::kUInt8).view({1, 1, 1, 256}).expand({1, 3, 1, 256});
    return nn::NormalizeForLines(values).reshape({3, 256}).contiguous();
  }();
  const float* lut = table.data_ptr<float>();
  torch::Tensor batch = torch::empty({n, 3, h, w}, torch::dtype(torch::kFloat).memory_format(at::MemoryFormat::ChannelsLast));
  float* out = batch.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    const cv::Mat& bgr = images[static_cast<size_t>(i)];
    if (bgr.rows != h || bgr.cols != w || bgr.type() != CV_8UC3)
      throw InputError("line batch: every image must be 8-bit BGR of the first one's size");
    for (int64_t y = 0; y < h; ++y) {
      const std::uint8_t* row = bgr.ptr<std::uint8_t>(static_cast<int>(y));
      float* o = out + (i * h + y) * w * 3;
      for (int64_t x = 0; x < w; ++x) {
        o[3 * x + 0] = lut[row[3 * x + 2]];
        o[3 * x + 1] = lut[256 + row[3 * x + 1]];
        o[3 * x + 2] = lut[512 + row[3 * x + 0]];
      }
    }
  }
  return channels_last ? batch : batch.contiguous();
}

cv::Mat ProbabilityMap(const torch::Tensor& logits, int index) {
  const torch::Tensor p = torch::sigmoid(logits[index][0].detach().to(torch::kFloat)).contiguous();
  return cv::Mat(static_cast<int>(p.size(0)), static_cast<int>(p.size(1)), CV_32F, p.data_ptr<float>()).clone();
}

}  // namespace agronav
