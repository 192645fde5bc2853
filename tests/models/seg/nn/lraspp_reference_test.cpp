// agronav's MobileNetV3 LR-ASPP networks, in their inference form (folded
// norms, merged head, NHWC, agronav's own kernels), against an independent
// plain implementation in Debian's python3-torch on the same weights
// (tests/reference/lraspp_reference.py).
#include <sys/wait.h>

#include <cstdlib>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "nn/layers.hpp"
#include "models/seg/model_file.hpp"
#include "nn_test_support.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {

// A real field image, normalized as the segmenter does.
torch::Tensor FieldInput(int height, int width) {
  cv::Mat image = cv::imread(test::SharedData("cwfid/images/002_image.jpg"), cv::IMREAD_COLOR);
  EXPECT_FALSE(image.empty());
  cv::resize(image, image, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  cv::cvtColor(image, image, cv::COLOR_BGR2RGB);
  const torch::Tensor rgb = torch::from_blob(image.data, {1, height, width, 3}, torch::kUInt8).permute({0, 3, 1, 2});
  return NormalizeForSegmentation(rgb).contiguous();
}

void ExpectReferenceAgrees(const std::string& model_path, const std::string& arch, const torch::Tensor& x,
                           const std::string& dir) {
  SegModel model = LoadSegModel(model_path);
  nn::PrepareForInference(*model.network, true, true, Precision::kFloat32);
  torch::Tensor logits;
  {
    torch::InferenceMode inference;
    logits = model.network->forward(x.contiguous(at::MemoryFormat::ChannelsLast));
  }
  test::WriteRawFloats(x, dir + "/input.raw");
  test::WriteRawFloats(logits, dir + "/logits.raw");
  const std::string command = fmt::format("/usr/bin/python3 {}/tests/reference/lraspp_reference.py {} {} {} {} {} {} {}",
                                          AGRONAV_SOURCE_DIR, model_path, arch, x.size(2), x.size(3), logits.size(1),
                                          dir + "/input.raw", dir + "/logits.raw");
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << command;
  if (WEXITSTATUS(status) == 77) GTEST_SKIP() << "python3-torch is not installed";
  EXPECT_EQ(WEXITSTATUS(status), 0) << command;
}

// The committed model: trained weights, a real image at a size that does not
// halve evenly down to 1/8.
TEST(LRASPPReference, ShippedSmallModelAgreesWithPython) {
  ExpectReferenceAgrees(std::string(AGRONAV_SOURCE_DIR) + "/models/seg-mobilenetv3-small.agronav", "small",
                        FieldInput(150, 206), test::ScratchDir());
}

// Large, with random weights and BatchNorm statistics moved off (0, 1), saved
// and loaded as the trainer does (fp16 in the file, the same on both sides);
// at 640x360, where the head's 49x49 pooling at stride (16, 20) is not global.
TEST(LRASPPReference, LargeAgreesWithPython) {
  torch::manual_seed(21);
  SegModel model = NewSegModel("mobilenetv3-large-lraspp", ClassSet::kAdaptation, 8);
  model.network->train();
  {
    torch::NoGradGuard no_grad;
    for (int i = 0; i < 3; ++i) model.network->forward(torch::randn({2, 3, 96, 96}) * 2 + 0.5);
  }
  model.network->eval();
  const std::string dir = test::ScratchDir(), path = dir + "/large.agronav";
  SaveSegModel(model, path);
  ExpectReferenceAgrees(path, "large", FieldInput(360, 640), dir);
}

}  // namespace
}  // namespace agronav
