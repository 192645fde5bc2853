// `agronav train blend`: each weight the share's mix of the two models', by
// hand; the end points are the models themselves; models that differ are refused.
#include "agronav/tools/fused_blend.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agronav/error.hpp"
#include "models/fused/fused_model_file.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {
using ::testing::HasSubstr;

// A small fused model with weights from the seed, its norms' statistics moved.
std::string SmallModel(const std::string& path, int seed, int numangle = 20) {
  torch::manual_seed(seed);
  FusedModelInfo info;
  info.numangle = numangle;
  info.numrho = 24;
  info.input = {96, 64};
  FusedModelFile model = MakeFusedModel(info);
  {
    torch::NoGradGuard no_grad;
    for (torch::Tensor& p : model.network->parameters()) p.add_(torch::randn_like(p) * 0.1);
    model.network->train();
    model.network->forward(torch::randn({2, 3, 64, 96}));
  }
  model.network->eval();
  SaveFusedModel(model, path);
  return path;
}

// Every tensor of a model by name (parameters, then buffers), as read back.
std::vector<std::pair<std::string, torch::Tensor>> Tensors(const std::string& path) {
  const FusedModelFile model = LoadFusedModel(path);
  std::vector<std::pair<std::string, torch::Tensor>> all;
  for (const auto& item : model.network->named_parameters()) all.emplace_back(item.key(), item.value().clone());
  for (const auto& item : model.network->named_buffers()) all.emplace_back(item.key(), item.value().clone());
  return all;
}

TEST(BlendFusedModels, EachWeightIsTheSharesMixByHand) {
  const std::string dir = test::ScratchDir();
  const auto base = Tensors(SmallModel(dir + "/base.agronav", 1)), tuned = Tensors(SmallModel(dir + "/tuned.agronav", 2));
  BlendFusedModels(dir + "/base.agronav", dir + "/tuned.agronav", 0.25, dir + "/blend.agronav");
  const auto blend = Tensors(dir + "/blend.agronav");
  ASSERT_EQ(blend.size(), base.size());
  int floating = 0;
  for (size_t i = 0; i < blend.size(); ++i) {
    ASSERT_EQ(blend[i].first, base[i].first);
    const torch::Tensor& b = base[i].second;
    if (!b.is_floating_point()) {  // a norm's batch count: the base's
      EXPECT_TRUE(torch::equal(blend[i].second, b)) << blend[i].first;
      continue;
    }
    ++floating;
    // 0.75 base + 0.25 tuned, written out; the file keeps fp16.
    const torch::Tensor want = (0.75 * b.to(torch::kDouble) + 0.25 * tuned[i].second.to(torch::kDouble)).to(torch::kHalf).to(torch::kDouble);
    const double scale = want.abs().max().item<double>() + 1e-6;
    EXPECT_LE((blend[i].second.to(torch::kDouble) - want).abs().max().item<double>(), 2e-3 * scale) << blend[i].first;
  }
  EXPECT_GT(floating, 100);
}

TEST(BlendFusedModels, TheEndsAreTheModelsThemselves) {
  const std::string dir = test::ScratchDir();
  SmallModel(dir + "/base.agronav", 1);
  SmallModel(dir + "/tuned.agronav", 2);
  for (const double share : {0.0, 1.0}) {
    BlendFusedModels(dir + "/base.agronav", dir + "/tuned.agronav", share, dir + "/blend.agronav");
    const auto blend = Tensors(dir + "/blend.agronav"), want = Tensors(dir + (share == 0 ? "/base.agronav" : "/tuned.agronav"));
    for (size_t i = 0; i < blend.size(); ++i) {
      if (want[i].second.is_floating_point()) {
        EXPECT_TRUE(torch::equal(blend[i].second, want[i].second)) << share << " " << blend[i].first;
      }
    }
  }
}

TEST(BlendFusedModels, ModelsThatDifferAndSharesOutsideTheRangeAreRefused) {
  const std::string dir = test::ScratchDir();
  SmallModel(dir + "/base.agronav", 1);
  SmallModel(dir + "/other.agronav", 2, /*numangle=*/30);
  try {
    BlendFusedModels(dir + "/base.agronav", dir + "/other.agronav", 0.5, dir + "/blend.agronav");
    FAIL() << "blended models with different Hough bins";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("Hough bins"));
    EXPECT_THAT(e.what(), HasSubstr("other.agronav"));
  }
  EXPECT_THROW(BlendFusedModels(dir + "/base.agronav", dir + "/base.agronav", 1.5, dir + "/blend.agronav"), ConfigError);
  EXPECT_THROW(BlendFusedModels(dir + "/base.agronav", dir + "/missing.agronav", 0.5, dir + "/blend.agronav"), InputError);
}

}  // namespace
}  // namespace agronav
