#include "model_file.hpp"

#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "agronav/image_io.hpp"
#include "nn/layers.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {

constexpr int64_t kFormatVersion = 1;

std::string ReadString(torch::serialize::InputArchive& archive, const std::string& key, const std::string& path) {
  c10::IValue value;
  if (!archive.try_read(key, value) || !value.isString())
    throw InputError(path + ": not an agronav segmentation model (no '" + key + "')");
  return value.toStringRef();
}

int64_t ReadInt(torch::serialize::InputArchive& archive, const std::string& key, const std::string& path) {
  c10::IValue value;
  if (!archive.try_read(key, value) || !value.isInt())
    throw InputError(path + ": not an agronav segmentation model (no '" + key + "')");
  return value.toInt();
}

}  // namespace

void SaveSegModel(const SegModel& model, const std::string& path) {
  torch::serialize::OutputArchive archive;
  archive.write("agronav_model", c10::IValue(std::string("segmentation")));
  archive.write("format_version", c10::IValue(kFormatVersion));
  archive.write("architecture", c10::IValue(model.info.architecture));
  archive.write("class_set", c10::IValue(ToString(model.info.classes)));
  archive.write("num_classes", c10::IValue(static_cast<int64_t>(model.info.num_classes)));
  torch::NoGradGuard no_grad;
  for (const auto& p : model.network->named_parameters())
    archive.write("weights/" + p.key(), p.value().detach().to(torch::kHalf).contiguous(), /*is_buffer=*/true);
  for (const auto& b : model.network->named_buffers())
    archive.write("weights/" + b.key(), b.value().detach().contiguous(), /*is_buffer=*/true);
  const std::string partial = path + ".partial";
  try {
    archive.save_to(partial);
  } catch (const c10::Error& e) {
    throw OutputError(path + ": cannot write model (" + e.what_without_backtrace() + ")");
  }
  CommitPartial(partial, path);
}

SegModel LoadSegModel(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path + ": no such model file");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error&) {
    throw InputError(path + ": not a readable model file (corrupt, truncated or another format)");
  }
  if (ReadString(archive, "agronav_model", path) != "segmentation")
    throw InputError(path + ": an agronav model, but not a segmentation model");
  if (const int64_t version = ReadInt(archive, "format_version", path); version != kFormatVersion)
    throw InputError(path + ": model format version " + std::to_string(version) + ", this build reads " +
                     std::to_string(kFormatVersion));
  SegModel model;
  model.info.path = path;
  model.info.architecture = ReadString(archive, "architecture", path);
  try {
    model.info.classes = ParseClassSet(ReadString(archive, "class_set", path));
  } catch (const ConfigError& e) {
    throw InputError(path + ": " + e.what());
  }
  model.info.num_classes = static_cast<int>(ReadInt(archive, "num_classes", path));
  if (model.info.num_classes != static_cast<int>(Classes(model.info.classes).size()))
    throw InputError(path + ": " + std::to_string(model.info.num_classes) + " classes recorded for class set " +
                     ToString(model.info.classes));
  try {
    model.network = nn::MakeSegNetwork(model.info.architecture, model.info.num_classes);
  } catch (const ConfigError& e) {
    throw InputError(path + ": " + e.what());
  }
  torch::NoGradGuard no_grad;
  auto load = [&](const std::string& name, torch::Tensor& target) {
    torch::Tensor stored;
    try {
      archive.read("weights/" + name, stored, /*is_buffer=*/true);
    } catch (const c10::Error&) {
      throw InputError(path + ": weight '" + name + "' missing (file of another architecture version?)");
    }
    if (stored.sizes() != target.sizes())
      throw InputError(path + ": weight '" + name + "' has shape " + c10::str(stored.sizes()) + ", the network needs " +
                       c10::str(target.sizes()));
    target.copy_(stored.to(target.dtype()));
  };
  for (auto& p : model.network->named_parameters()) load(p.key(), p.value());
  for (auto& b : model.network->named_buffers()) load(b.key(), b.value());
  for (const auto& p : model.network->parameters()) model.info.parameters += p.numel();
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
  x = NormalizeForSegmentation(x);
  if (channels_last) x = x.contiguous(at::MemoryFormat::ChannelsLast);
  const torch::Tensor logits = nn::Resize(network.forward(x), {frame_bgr.rows, frame_bgr.cols});
  const torch::Tensor labels = logits.argmax(1).squeeze(0).to(torch::kUInt8).contiguous();
  if (confidence) {
    const torch::Tensor top = std::get<0>(torch::softmax(logits, 1).max(1)).squeeze(0).contiguous();
    *confidence = cv::Mat(frame_bgr.rows, frame_bgr.cols, CV_32FC1, top.data_ptr<float>()).clone();
  }
  return cv::Mat(frame_bgr.rows, frame_bgr.cols, CV_8UC1, labels.data_ptr<std::uint8_t>()).clone();
}

}  // namespace agronav
