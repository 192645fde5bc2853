#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../test_support.hpp"
#include "agronav/error.hpp"
#include "agronav/pipeline.hpp"

namespace agronav {
namespace {
using ::testing::HasSubstr;

std::string WriteConfig(const std::string& text) {
  const std::string path = test::ScratchDir() + "/run.yaml";
  std::ofstream(path) << text;
  return path;
}

void ExpectConfigError(const std::string& text, const std::string& problem) {
  const std::string path = WriteConfig(text);
  try {
    LoadPipelineOptions(path);
    FAIL() << "accepted: " << text;
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), HasSubstr(problem));
  }
}

TEST(LoadPipelineOptions, ReadsNestedKeys) {
  const PipelineOptions options = LoadPipelineOptions(WriteConfig(
      "method: classical\nanalysis_width: 480\nexcess_green: {min_exg: 25, detect_sky: false}\n"
      "rows: {max_rows: 6, roi_top_fraction: 0.45}\nlane: {top_fraction: 0.5, centerline_step_px: 4}\n"));
  EXPECT_EQ(options.analysis_width, 480);
  EXPECT_EQ(options.excess_green.min_exg, 25);
  EXPECT_FALSE(options.excess_green.detect_sky);
  EXPECT_EQ(options.rows.max_rows, 6);
  EXPECT_DOUBLE_EQ(options.rows.roi_top_fraction, 0.45);
  EXPECT_DOUBLE_EQ(options.lane.top_fraction, 0.5);
  EXPECT_EQ(options.precision, Precision::kFloat32);
  EXPECT_EQ(LoadPipelineOptions(WriteConfig("precision: bf16\n")).precision, Precision::kBFloat16);
  EXPECT_EQ(options.lane.centerline_step_px, 4);
  EXPECT_DOUBLE_EQ(options.lane.max_tilt_deg, LaneOptions{}.max_tilt_deg);  // untouched default
  const PipelineOptions lines =
      LoadPipelineOptions(WriteConfig("line_model: m.agronav\nline_threshold: 0.25\nmax_lines: 4\n"));
  EXPECT_EQ(lines.line_model, "m.agronav");
  EXPECT_DOUBLE_EQ(lines.line_threshold, 0.25);
  EXPECT_EQ(lines.max_lines, 4);
}

TEST(LoadPipelineOptions, TheShippedConfigLoads) {
  const PipelineOptions options = LoadPipelineOptions(std::string(AGRONAV_SOURCE_DIR) + "/configs/run.yaml");
  EXPECT_EQ(options.method, Method::kClassical);
}

TEST(LoadPipelineOptions, EmptyFileMeansDefaults) {
  EXPECT_EQ(LoadPipelineOptions(WriteConfig("")).analysis_width, PipelineOptions{}.analysis_width);
}

TEST(LoadPipelineOptions, BadConfigsNameTheKeyAndProblem) {
  ExpectConfigError("rows: {max_rowz: 3}\n", "unknown key 'rows.max_rowz'");
  ExpectConfigError("colour: red\n", "unknown key 'colour'");
  ExpectConfigError("lane: {top_fraction: high}\n", "'lane.top_fraction' has a value of the wrong type");
  ExpectConfigError("lane: {top_fraction: 2}\n", "lane.top_fraction");
  ExpectConfigError("rows: [1, 2]\n", "'rows' must be a mapping");
  ExpectConfigError("method: magic\n", "method");
  ExpectConfigError("rows: {max_rows: 3\n", "invalid YAML");
  ExpectConfigError("line_threshold: 1.5\n", "line_threshold");
  ExpectConfigError("max_lines: -1\n", "max_lines");
  ExpectConfigError("precision: fp16\n", "precision 'fp16': must be fp32, bf16 or int8");
  EXPECT_THROW(LoadPipelineOptions("/no/such/run.yaml"), ConfigError);
}

TEST(Pipeline, LearnedMethodNeedsAModelFile) {
  PipelineOptions options;
  options.method = Method::kLearned;
  try {
    Pipeline pipeline(options);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("seg_model"));
  }
  options.seg_model = "/no/such/model.agronav";
  EXPECT_THROW(Pipeline pipeline(options), InputError);
  PipelineOptions lines;
  lines.line_model = "/no/such/lines.agronav";
  EXPECT_THROW(Pipeline pipeline(lines), InputError);
}

}  // namespace
}  // namespace agronav
