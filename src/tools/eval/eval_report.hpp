// The report.html of each evaluation (evaluation.hpp): the metrics as a
// summary, their curves and distributions, the confusion matrix of a
// segmentation, the worst images as pictures, links to the raw files.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/html_report.hpp"
#include "agronav/tools/evaluation.hpp"

namespace agronav {

struct WorstCase {
  cv::Mat picture;
  std::string id;
  std::string score;  // its number, as shown in the picture's caption
};

// What every evaluation page shows: the data set and what was evaluated.
struct EvalPageHeader {
  std::string kind;  // "lines", "segmentation", "centerline"
  std::string dataset;
  std::string description;  // EvalOutput::description
  long long images = 0;
};

HtmlReport LineEvalPage(const EvalPageHeader& header, const std::string& protocol, const LineEvalReport& report,
                        const std::vector<double>& image_f, const std::vector<WorstCase>& worst);
HtmlReport SegEvalPage(const EvalPageHeader& header, const std::string& space, const SegEvalReport& report,
                       const ConfusionMatrix& confusion, const std::vector<double>& image_miou,
                       const std::vector<WorstCase>& worst);
// errors: the signed offset (share of the width) and heading errors of the
// images where both have a lane.
HtmlReport CenterlineEvalPage(const EvalPageHeader& header, const CenterlineEvalReport& report,
                              const std::vector<double>& offset_errors, const std::vector<double>& heading_errors,
                              const std::vector<WorstCase>& worst);

}  // namespace agronav
