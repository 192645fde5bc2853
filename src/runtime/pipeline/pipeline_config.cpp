// YAML -> PipelineOptions. Every key is checked: a typo is an error, not a
// silently ignored setting.
#include <string>

#include <yaml-cpp/yaml.h>

#include "agronav/error.hpp"
#include "agronav/pipeline.hpp"
#include "core/yaml_section.hpp"
#include "runtime/pipeline/pipeline_config.hpp"

namespace agronav {

PipelineOptions ReadPipelineOptions(Section& top, const std::string& path) {
  PipelineOptions options;
  std::string method;  // empty: not in the file
  top.Read("method", method);
  top.Read("model", options.model);
  top.Read("line_kind", options.line_kind);
  top.Read("overlay_input", options.overlay_input);
  top.Read("analysis_width", options.analysis_width);
  top.Read("seg_model", options.seg_model);
  top.Read("seg_input_width", options.seg_input_width);
  std::string line_model;
  top.Read("line_model", line_model);
  top.Read("line_threshold", options.line_threshold);
  top.Read("fused_threshold", options.fused_threshold);
  top.Read("fused_fallback_threshold", options.fused_fallback_threshold);
  Section refinement = top.Child("mask_refinement");
  bool refine = options.mask_refinement.has_value();
  MaskRefinement filter = options.mask_refinement.value_or(MaskRefinement{});
  refinement.Read("enabled", refine);
  refinement.Read("radius", filter.radius);
  refinement.Read("eps", filter.eps);
  refinement.Read("vegetation_weight", filter.vegetation_weight);
  refinement.RejectUnknown();
  options.mask_refinement = refine ? std::optional<MaskRefinement>(filter) : std::nullopt;
  top.Read("max_lines", options.max_lines);
  std::string precision = ToString(options.precision);
  top.Read("precision", precision);

  Section exg = top.Child("excess_green");
  exg.Read("min_exg", options.excess_green.min_exg);
  exg.Read("detect_sky", options.excess_green.detect_sky);
  exg.RejectUnknown();

  Section rows = top.Child("rows");
  rows.Read("roi_top_fraction", options.rows.roi_top_fraction);
  rows.Read("working_width", options.rows.working_width);
  rows.Read("smoothing_fraction", options.rows.smoothing_fraction);
  rows.Read("min_contrast", options.rows.min_contrast);
  rows.Read("min_separation_fraction", options.rows.min_separation_fraction);
  rows.Read("max_tilt_deg", options.rows.max_tilt_deg);
  rows.Read("max_rows", options.rows.max_rows);
  rows.RejectUnknown();

  Section vp = top.Child("vanishing_point");
  vp.Read("enabled", options.vanishing_point.enabled);
  vp.Read("tolerance_deg", options.vanishing_point.tolerance_deg);
  vp.Read("max_row_fraction", options.vanishing_point.max_row_fraction);
  vp.Read("min_lines", options.vanishing_point.min_lines);
  vp.RejectUnknown();

  Section horizon = top.Child("horizon");
  horizon.Read("enabled", options.horizon.enabled);
  horizon.Read("min_sky_columns", options.horizon.min_sky_columns);
  horizon.Read("min_depth_fraction", options.horizon.min_depth_fraction);
  horizon.Read("min_angle_deg", options.horizon.min_angle_deg);
  horizon.RejectUnknown();

  Section structure = top.Child("structure_rows");
  structure.Read("enabled", options.structure_rows.enabled);
  structure.Read("max_vegetation_share", options.structure_rows.max_vegetation_share);
  structure.Read("max_vegetation_share_first", options.structure_rows.max_vegetation_share_first);
  structure.Read("window_fraction", options.structure_rows.window_fraction);
  structure.Read("min_contrast", options.structure_rows.min_contrast);
  structure.Read("skip_fraction", options.structure_rows.skip_fraction);
  structure.Read("min_alignment_gain", options.structure_rows.min_alignment_gain);
  structure.Read("row_contrast", options.structure_rows.row_contrast);
  structure.Read("max_rows", options.structure_rows.max_rows);
  structure.Read("min_rows", options.structure_rows.min_rows);
  structure.Read("min_separation_fraction", options.structure_rows.min_separation_fraction);
  structure.Read("along_smoothing", options.structure_rows.along_smoothing);
  structure.RejectUnknown();

  Section curves = top.Child("curves");
  curves.Read("enabled", options.curves.enabled);
  curves.Read("band_fraction", options.curves.band_fraction);
  curves.Read("min_rows", options.curves.min_rows);
  curves.Read("max_rms_fraction", options.curves.max_rms_fraction);
  curves.Read("max_spread_fraction", options.curves.max_spread_fraction);
  curves.Read("step_px", options.curves.step_px);
  curves.RejectUnknown();

  Section lane = top.Child("lane");
  lane.Read("max_tilt_deg", options.lane.max_tilt_deg);
  lane.Read("top_fraction", options.lane.top_fraction);
  lane.Read("min_width_fraction", options.lane.min_width_fraction);
  lane.Read("centerline_step_px", options.lane.centerline_step_px);
  lane.Read("min_relative_score", options.lane.min_relative_score);
  lane.RejectUnknown();

  try {
    if (!method.empty()) options.method = ParseMethod(method);
    UseLineModel(options, line_model, !method.empty());
    options.precision = ParsePrecision(precision);
    options.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
  return options;
}

PipelineOptions LoadPipelineOptions(const std::string& path) {
  const YAML::Node root = LoadYamlFile(path);
  Section top(root, path, "");
  const PipelineOptions options = ReadPipelineOptions(top, path);
  top.Child("tracking");  // the navigator's sections (LoadNavigatorOptions), allowed in the same file
  top.Child("camera");
  top.Child("stops");
  top.RejectUnknown();
  return options;
}

}  // namespace agronav
