#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agronav/error.hpp"
#include "agronav/pipeline.hpp"
#include "test_support.hpp"

#include <opencv2/imgproc.hpp>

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
  EXPECT_EQ(lines.method, Method::kClassical);  // a line model without a method: the classical overlay
  EXPECT_DOUBLE_EQ(lines.line_threshold, 0.25);
  EXPECT_EQ(lines.max_lines, 4);
}

TEST(LoadPipelineOptions, TheShippedConfigLoadsAndIsTheDefaults) {
  const PipelineOptions options = LoadPipelineOptions(std::string(AGRONAV_SOURCE_DIR) + "/configs/run.yaml");
  const PipelineOptions defaults;
  EXPECT_EQ(options.method, Method::kFused);
  EXPECT_EQ(options.method, defaults.method);
  EXPECT_EQ(options.model, defaults.model);
  EXPECT_EQ(options.line_kind, defaults.line_kind);
  EXPECT_EQ(options.overlay_input, defaults.overlay_input);
  EXPECT_EQ(options.vanishing_point.enabled, defaults.vanishing_point.enabled);
  EXPECT_DOUBLE_EQ(options.vanishing_point.tolerance_deg, defaults.vanishing_point.tolerance_deg);
  EXPECT_DOUBLE_EQ(options.vanishing_point.max_row_fraction, defaults.vanishing_point.max_row_fraction);
  EXPECT_EQ(options.vanishing_point.min_lines, defaults.vanishing_point.min_lines);
  EXPECT_EQ(options.horizon.enabled, defaults.horizon.enabled);
  EXPECT_DOUBLE_EQ(options.horizon.min_sky_columns, defaults.horizon.min_sky_columns);
  EXPECT_DOUBLE_EQ(options.horizon.min_depth_fraction, defaults.horizon.min_depth_fraction);
  EXPECT_DOUBLE_EQ(options.horizon.min_angle_deg, defaults.horizon.min_angle_deg);
  EXPECT_DOUBLE_EQ(options.structure_rows.max_vegetation_share, defaults.structure_rows.max_vegetation_share);
  EXPECT_DOUBLE_EQ(options.structure_rows.max_vegetation_share_first, defaults.structure_rows.max_vegetation_share_first);
  EXPECT_DOUBLE_EQ(options.line_threshold, defaults.line_threshold);
  EXPECT_DOUBLE_EQ(options.fused_threshold, defaults.fused_threshold);
  EXPECT_DOUBLE_EQ(options.fused_fallback_threshold, defaults.fused_fallback_threshold);
  EXPECT_DOUBLE_EQ(options.lane.min_relative_score, defaults.lane.min_relative_score);
  EXPECT_DOUBLE_EQ(options.lane.min_width_fraction, defaults.lane.min_width_fraction);
  ASSERT_TRUE(options.mask_refinement && defaults.mask_refinement);
  EXPECT_EQ(options.mask_refinement->radius, defaults.mask_refinement->radius);
  EXPECT_DOUBLE_EQ(options.mask_refinement->eps, defaults.mask_refinement->eps);
  EXPECT_DOUBLE_EQ(options.mask_refinement->vegetation_weight, defaults.mask_refinement->vegetation_weight);
}

TEST(LoadPipelineOptions, HorizonKeys) {
  const PipelineOptions o = LoadPipelineOptions(
      WriteConfig("horizon: {enabled: false, min_sky_columns: 0.5, min_depth_fraction: 0.1, min_angle_deg: 4}\n"));
  EXPECT_FALSE(o.horizon.enabled);
  EXPECT_DOUBLE_EQ(o.horizon.min_sky_columns, 0.5);
  EXPECT_DOUBLE_EQ(o.horizon.min_depth_fraction, 0.1);
  EXPECT_DOUBLE_EQ(o.horizon.min_angle_deg, 4);
  EXPECT_THROW(LoadPipelineOptions(WriteConfig("horizon: {min_depth_fraction: 1.5}\n")), ConfigError);
  EXPECT_THROW(LoadPipelineOptions(WriteConfig("horizon: {depth: 0.1}\n")), ConfigError);
}

TEST(LoadPipelineOptions, StructureRowKeys) {
  const PipelineOptions o = LoadPipelineOptions(
      WriteConfig("structure_rows: {max_vegetation_share: 0.08, max_vegetation_share_first: 0.03, min_rows: 5}\n"));
  EXPECT_DOUBLE_EQ(o.structure_rows.max_vegetation_share, 0.08);
  EXPECT_DOUBLE_EQ(o.structure_rows.max_vegetation_share_first, 0.03);
  EXPECT_EQ(o.structure_rows.min_rows, 5);
  EXPECT_THROW(LoadPipelineOptions(WriteConfig("structure_rows: {max_vegetation_share_first: 0.5}\n")), ConfigError);
}

TEST(LoadPipelineOptions, MaskRefinementKeys) {
  EXPECT_FALSE(LoadPipelineOptions(WriteConfig("mask_refinement: {enabled: false}\n")).mask_refinement);
  const PipelineOptions o =
      LoadPipelineOptions(WriteConfig("mask_refinement: {radius: 2, eps: 0.001, vegetation_weight: 1.25}\n"));
  ASSERT_TRUE(o.mask_refinement);
  EXPECT_EQ(o.mask_refinement->radius, 2);
  EXPECT_DOUBLE_EQ(o.mask_refinement->eps, 0.001);
  EXPECT_DOUBLE_EQ(o.mask_refinement->vegetation_weight, 1.25);
  ExpectConfigError("mask_refinement: {vegetation_weight: 0}\n", "mask_refinement.vegetation_weight = 0");
  ExpectConfigError("mask_refinement: {radius: 0}\n", "mask_refinement: radius must be in [1, 64]");
  ExpectConfigError("mask_refinement: {eps: 0}\n", "eps > 0");
  ExpectConfigError("mask_refinement: {sigma: 3}\n", "mask_refinement.sigma");
}

TEST(LoadPipelineOptions, FusedKeys) {
  const PipelineOptions o = LoadPipelineOptions(WriteConfig(
      "method: fused\nmodel: my.agronav\nline_kind: boundary\nvanishing_point: {enabled: false, tolerance_deg: 5}\n"));
  EXPECT_EQ(o.method, Method::kFused);
  EXPECT_EQ(o.model, "my.agronav");
  EXPECT_EQ(o.line_kind, "boundary");
  EXPECT_DOUBLE_EQ(LoadPipelineOptions(WriteConfig("fused_threshold: 0.35\n")).fused_threshold, 0.35);
  EXPECT_DOUBLE_EQ(LoadPipelineOptions(WriteConfig("fused_fallback_threshold: 0\n")).fused_fallback_threshold, 0);
  EXPECT_FALSE(o.vanishing_point.enabled);
  EXPECT_DOUBLE_EQ(o.vanishing_point.tolerance_deg, 5);
  EXPECT_TRUE(LoadPipelineOptions(WriteConfig("overlay_input: true\nmethod: classical\n")).overlay_input);
  ExpectConfigError("line_kind: semantic\n", "line_kind");
  ExpectConfigError("method: classical\nline_kind: row\n", "line_kind chooses among the fused model's lines");
  ExpectConfigError("vanishing_point: {tolerance_deg: 90}\n", "vanishing_point.tolerance_deg");
  ExpectConfigError("vanishing_point: {angle: 3}\n", "vanishing_point.angle");
}

TEST(Pipeline, AMissingFusedModelNamesTheFile) {
  PipelineOptions options;
  options.method = Method::kFused;
  options.model = "/no/such/fused.agronav";
  test::ExpectInputError([&](const std::string&) { Pipeline pipeline(options); }, options.model, "");
}

// Overlay input runs only the lines: classical rows on the overlay itself.
TEST(Pipeline, OverlayInputRunsOnlyTheLines) {
  PipelineOptions options;
  options.method = Method::kClassical;
  options.overlay_input = true;
  const Pipeline pipeline(options);
  cv::Mat overlay(180, 320, CV_8UC3, cv::Scalar(40, 60, 90));
  for (int x : {60, 160, 260}) cv::line(overlay, {x, 179}, {160 + (x - 160) / 4, 40}, cv::Scalar(40, 200, 40), 14);
  const FrameResult r = pipeline.Process(overlay);
  EXPECT_TRUE(r.labels.empty());
  EXPECT_EQ(r.line_kind, "row");
  EXPECT_EQ(cv::norm(r.overlay, overlay, cv::NORM_INF), 0);  // the frame is the overlay
  EXPECT_GE(r.lines.size(), 2u);
  EXPECT_EQ(r.lane.status, LaneStatus::kOk) << r.lane.reason;
  EXPECT_EQ(cv::norm(pipeline.OverlayOf(overlay), overlay, cv::NORM_INF), 0);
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
  // Found by fuzz/run_config_fuzz.cpp: a key that is a list threw yaml-cpp's bad conversion.
  ExpectConfigError("[1, 2]: 3\n", "a key at the top level is not a name");
  ExpectConfigError("lane: {{a: 1}: 2}\n", "a key in 'lane' is not a name");
  ExpectConfigError("method: magic\n", "method");
  ExpectConfigError("rows: {max_rows: 3\n", "invalid YAML");
  ExpectConfigError("line_threshold: 1.5\n", "line_threshold");
  ExpectConfigError("fused_threshold: 0\n", "fused_threshold");
  ExpectConfigError("fused_fallback_threshold: 1\n", "fused_fallback_threshold");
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
  lines.method = Method::kClassical;
  lines.line_model = "/no/such/lines.agronav";
  EXPECT_THROW(Pipeline pipeline(lines), InputError);
}

}  // namespace
}  // namespace agronav
