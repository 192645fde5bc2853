// `agronav export`: the TorchScript module gives agronav's own outputs, in
// libtorch's loader and in Python's (Debian's python3-torch).
#include "agronav/tools/model_export.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/script.h>

#include "agronav/error.hpp"
#include "agronav/precision.hpp"
#include "nn/layers.hpp"
#include "models/fused/fused_model_file.hpp"
#include "models/lines/line_model_file.hpp"
#include "nn_test_support.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {

std::string Shape(const torch::Tensor& t) { return fmt::format("{}", fmt::join(t.sizes(), "x")); }

double RelativeError(const torch::Tensor& got, const torch::Tensor& want) {
  return (got - want).abs().max().item<double>() / want.abs().max().item<double>();
}

// A small fused model with random weights and norms moved off (0, 1), saved
// as the trainer saves (fp16 in the file).
std::string SmallModel(const std::string& dir) {
  torch::manual_seed(31);
  FusedModelInfo info;
  info.numangle = 20;
  info.numrho = 24;
  info.input = {96, 64};
  FusedModelFile model = MakeFusedModel(info);
  model.network->line_head()->SetOutputPrior({0.3, 0.2});
  model.network->train();
  {
    torch::NoGradGuard no_grad;
    for (int i = 0; i < 3; ++i) model.network->forward(torch::randn({2, 3, 64, 96}) * 2 + 0.5);
  }
  model.network->eval();
  SaveFusedModel(model, dir + "/m.agronav");
  return dir + "/m.agronav";
}

TEST(ExportTorchScript, TheModuleGivesAgronavsOutputsInLibtorchAndPython) {
  const std::string dir = test::ScratchDir(), path = SmallModel(dir);
  ExportTorchScript(path, dir + "/m.pt");
  ASSERT_TRUE(std::filesystem::exists(dir + "/m.pt"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/m.pt.partial"));

  // A real field frame at the model's input, as agronav reads it.
  cv::Mat frame = cv::imread(test::SharedData("crdld-train/image/0.jpg"), cv::IMREAD_COLOR);
  ASSERT_FALSE(frame.empty());
  cv::resize(frame, frame, cv::Size(96, 64), 0, 0, cv::INTER_AREA);
  FusedModelFile model = LoadFusedModel(path);
  nn::PrepareForInference(*model.network, true, true, Precision::kFloat32);
  nn::FusedOutputs want;
  {
    torch::InferenceMode inference;
    want = model.network->forward(LineBatch({frame}, true));
  }
  cv::Mat rgb;
  cv::cvtColor(frame, rgb, cv::COLOR_BGR2RGB);
  const torch::Tensor x =
      torch::from_blob(rgb.data, {1, 64, 96, 3}, torch::kUInt8).permute({0, 3, 1, 2}).to(torch::kFloat).div(255).contiguous();

  torch::jit::Module module = torch::jit::load(dir + "/m.pt");
  const auto outputs = module.forward({x}).toTuple()->elements();
  ASSERT_EQ(outputs.size(), 2u);
  const torch::Tensor seg = outputs[0].toTensor(), hough = outputs[1].toTensor();
  ASSERT_EQ(seg.sizes(), want.seg_logits.sizes());
  ASSERT_EQ(hough.sizes(), want.hough_logits.sizes());
  EXPECT_LT(RelativeError(seg, want.seg_logits.to(torch::kFloat)), 1e-4);
  EXPECT_LT(RelativeError(hough, want.hough_logits), 1e-4);
  // An image of another size is resized in the module: the same shapes.
  const auto other = module.forward({torch::rand({1, 3, 90, 160})}).toTuple()->elements();
  EXPECT_EQ(other[1].toTensor().sizes(), want.hough_logits.sizes());

  test::WriteRawFloats(x, dir + "/input.raw");
  test::WriteRawFloats(want.seg_logits, dir + "/seg.raw");
  test::WriteRawFloats(want.hough_logits, dir + "/hough.raw");
  const std::string command = fmt::format(
      "/usr/bin/python3 {}/tests/reference/torchscript_check.py {} 64 96 {} {} {} {} {}", AGRONAV_SOURCE_DIR,
      dir + "/m.pt", dir + "/input.raw", dir + "/seg.raw", Shape(want.seg_logits), dir + "/hough.raw",
      Shape(want.hough_logits));
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << command;
  if (WEXITSTATUS(status) == 77) GTEST_SKIP() << "python3-torch is not installed";
  EXPECT_EQ(WEXITSTATUS(status), 0) << command;
}

TEST(ExportTorchScript, AMissingModelOrAnUnwritableOutputIsAnError) {
  const std::string dir = test::ScratchDir();
  EXPECT_THROW(ExportTorchScript(dir + "/none.agronav", dir + "/m.pt"), InputError);
  EXPECT_THROW(ExportTorchScript(SmallModel(dir), dir + "/no/such/folder/m.pt"), Error);
  EXPECT_FALSE(std::filesystem::exists(dir + "/no/such/folder/m.pt.partial"));
}

}  // namespace
}  // namespace agronav
