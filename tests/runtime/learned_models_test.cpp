// agronav without agronav_models linked: the classical pipeline runs with no
// torch in the process; a learned model's Load opens agronav_models beside
// libagronav (learned_models.hpp), and the fused pipeline then runs.
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "agronav/pipeline.hpp"
#include "runtime/learned_models.hpp"
#include "test_support.hpp"

namespace agronav {
namespace {

bool ProcessHasMapped(const std::string& library) {
  std::ifstream maps("/proc/self/maps");
  const std::string text((std::istreambuf_iterator<char>(maps)), std::istreambuf_iterator<char>());
  return text.find(library) != std::string::npos;
}

// One test, in order: what the process holds before and after matters.
TEST(LearnedModels, LoadOnDemandAndTheClassicalPipelineLoadsNoTorch) {
  const cv::Mat frame = cv::imread(test::SharedData("crdld-train/image/0.jpg"));
  ASSERT_FALSE(frame.empty());
  ASSERT_FALSE(LearnedModelsLoaded());
  ASSERT_FALSE(ProcessHasMapped("libtorch_cpu"));

  PipelineOptions classical;
  classical.method = Method::kClassical;
  const FrameResult by_classical = Pipeline(classical).Process(frame);
  EXPECT_EQ(by_classical.method, Method::kClassical);
  EXPECT_EQ(by_classical.labels.size(), frame.size());
  EXPECT_FALSE(LearnedModelsLoaded());
  EXPECT_FALSE(ProcessHasMapped("libtorch_cpu"));
  EXPECT_FALSE(ProcessHasMapped("libagronav_models"));

  const FrameResult by_fused = Pipeline(PipelineOptions{}).Process(frame);  // the shipped default
  EXPECT_TRUE(LearnedModelsLoaded());
  EXPECT_TRUE(ProcessHasMapped("libagronav_models"));
  EXPECT_TRUE(ProcessHasMapped("libtorch_cpu"));
  EXPECT_EQ(by_fused.method, Method::kFused);
  EXPECT_EQ(by_fused.labels.size(), frame.size());
  EXPECT_EQ(by_fused.lane.status, LaneStatus::kOk) << by_fused.lane.reason;

  // A missing file is the models' own clear error, through the interface.
  test::ExpectInputError([](const std::string& path) { FusedModel::Load(path); },
                         test::ScratchDir() + "/no-such-model.agronav", "no such model file");
}

}  // namespace
}  // namespace agronav
