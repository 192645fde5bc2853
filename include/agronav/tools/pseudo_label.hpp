// Pseudo-labels from a teacher network (the paper's domain adaptation):
// pixels the teacher is unsure of become ignore (255), each image gets a
// quality score, and only good images are kept.
//
//   agronav pseudo-label --model teacher.agronav --images frames/ --out pseudo/
//
// writes pseudo/images, pseudo/labels and pseudo/splits/train.txt (the kept
// images, in the Agroscapes layout that `agronav train seg` reads), plus
// pseudo/report.csv (every image, its scores and the decision) and
// pseudo/contact_sheet.jpg (kept and rejected frames with their labels).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "agronav/segmenter.hpp"

namespace agronav {

struct PseudoLabelOptions {
  double confidence_threshold = 0.9;  // softmax maximum below this -> ignore
  // Per class the teacher gives a pixel (by name, e.g. "vegetation"), another
  // threshold: a teacher unsure of hard cases of one class (shadowed plants)
  // would otherwise leave only that class's easy pixels labelled.
  std::map<std::string, double> class_thresholds;
  double min_confident_share = 0.8;   // keep an image when this share of its pixels is confident
  double keep_top_fraction = 0.0;     // > 0: keep this fraction with the highest mean confidence instead
  std::string output_dir = "pseudo";
  bool show_progress = true;
  void Validate() const;
};

struct PseudoLabelScore {
  std::string id;
  std::string image;
  double mean_confidence = 0;
  double confident_share = 0;
  bool kept = false;
};

// Labels with the pixels of confidence < threshold set to 255;
// class_thresholds[label] replaces the threshold for pixels of that label.
cv::Mat ConfidentLabels(const cv::Mat& labels, const cv::Mat& confidence, double threshold,
                        const std::map<int, double>& class_thresholds = {});

// Which images to keep (fills `kept`), by share threshold or top fraction.
void SelectPseudoLabels(std::vector<PseudoLabelScore>& scores, const PseudoLabelOptions& options);

struct PseudoLabelReport {
  std::vector<PseudoLabelScore> scores;
  int kept = 0;
  std::string csv;
  std::string contact_sheet;
};

// Labels every image of `images_dir` with the teacher.
PseudoLabelReport PseudoLabel(const LearnedSegmenter& teacher, const std::string& images_dir,
                              const PseudoLabelOptions& options);

}  // namespace agronav
