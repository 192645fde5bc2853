#include "agronav/tools/pseudo_label.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "agronav/error.hpp"
#include "agronav/frame_source.hpp"
#include "agronav/image_io.hpp"
#include "agronav/overlay.hpp"
#include "agronav/progress.hpp"
#include "agronav/tools/contact_sheet.hpp"

namespace agronav {
namespace fs = std::filesystem;
namespace {
constexpr int kContactSheetEach = 12;
}  // namespace

void PseudoLabelOptions::Validate() const {
  if (!(confidence_threshold >= 0 && confidence_threshold <= 1))
    throw ConfigError("confidence_threshold = " + std::to_string(confidence_threshold) + ": must be in [0, 1]");
  if (!(min_confident_share >= 0 && min_confident_share <= 1))
    throw ConfigError("min_confident_share = " + std::to_string(min_confident_share) + ": must be in [0, 1]");
  if (!(keep_top_fraction >= 0 && keep_top_fraction <= 1))
    throw ConfigError("keep_top_fraction = " + std::to_string(keep_top_fraction) + ": must be in [0, 1]");
  for (const auto& [name, threshold] : class_thresholds)
    if (!(threshold >= 0 && threshold <= 1))
      throw ConfigError("class threshold " + name + " = " + std::to_string(threshold) + ": must be in [0, 1]");
}

cv::Mat ConfidentLabels(const cv::Mat& labels, const cv::Mat& confidence, double threshold,
                        const std::map<int, double>& class_thresholds) {
  cv::Mat out = labels.clone();
  cv::Mat unsure = confidence < threshold;
  for (const auto& [label, class_threshold] : class_thresholds) {
    const cv::Mat of_class = labels == label;
    unsure.setTo(0, of_class);
    unsure.setTo(255, of_class & (confidence < class_threshold));
  }
  out.setTo(kIgnoreLabel, unsure);
  return out;
}

namespace {

// Class names to label ids of the teacher's class set.
std::map<int, double> ClassThresholdsById(const PseudoLabelOptions& options, ClassSet set) {
  const std::vector<ClassInfo>& classes = Classes(set);
  std::map<int, double> by_id;
  for (const auto& [name, threshold] : options.class_thresholds) {
    const std::string& class_name = name;  // C++17 lambdas cannot capture a structured binding
    const auto it = std::find_if(classes.begin(), classes.end(), [&](const ClassInfo& c) { return c.name == class_name; });
    if (it == classes.end()) {
      std::string known;
      for (const ClassInfo& c : classes) known += (known.empty() ? "" : ", ") + c.name;
      throw ConfigError("class threshold for '" + name + "': the teacher's classes (" + ToString(set) + ") are " + known);
    }
    by_id[static_cast<int>(it - classes.begin())] = threshold;
  }
  return by_id;
}

}  // namespace

void SelectPseudoLabels(std::vector<PseudoLabelScore>& scores, const PseudoLabelOptions& options) {
  if (options.keep_top_fraction > 0) {
    std::vector<size_t> order(scores.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return scores[a].mean_confidence > scores[b].mean_confidence; });
    const size_t keep = static_cast<size_t>(std::ceil(options.keep_top_fraction * scores.size()));
    for (size_t rank = 0; rank < order.size(); ++rank) scores[order[rank]].kept = rank < keep;
  } else {
    for (PseudoLabelScore& s : scores) s.kept = s.confident_share >= options.min_confident_share;
  }
}

PseudoLabelReport PseudoLabel(const LearnedSegmenter& teacher, const std::string& images_dir,
                              const PseudoLabelOptions& options) {
  options.Validate();
  if (!fs::is_directory(images_dir)) throw InputError(images_dir + ": not a directory of images");
  const fs::path out(options.output_dir);
  for (const char* sub : {"images", "labels", "splits"}) EnsureWritableDirectory((out / sub).string());
  const std::map<int, double> class_thresholds = ClassThresholdsById(options, teacher.info().classes);
  const auto source = OpenFrameSource(images_dir);

  PseudoLabelReport report;
  const auto bar = MakeProgressBar(options.show_progress, "pseudo-label", source->Total());
  FrameItem item;
  while (source->Next(item)) {
    if (bar) bar->Update(item.index + 1);
    if (!item.error.empty()) continue;  // a bad file is skipped; its error is reported by the reader
    PseudoLabelScore score;
    score.image = item.source;
    score.id = fs::path(item.source).stem().string();
    cv::Mat confidence;
    const cv::Mat labels = teacher.Segment(item.bgr, confidence);
    score.mean_confidence = cv::mean(confidence)[0];
    const cv::Mat kept_labels = ConfidentLabels(labels, confidence, options.confidence_threshold, class_thresholds);
    score.confident_share = cv::countNonZero(kept_labels != kIgnoreLabel) / double(kept_labels.total());
    // Written for every image; the split lists only the kept ones.
    WriteImageAtomic((out / "images" / (score.id + ".png")).string(), item.bgr);
    WriteImageAtomic((out / "labels" / (score.id + ".png")).string(), kept_labels);
    report.scores.push_back(score);
  }
  if (bar) bar->Finish();
  SelectPseudoLabels(report.scores, options);

  std::string csv = "id,image,mean_confidence,confident_share,kept\n", split;
  std::vector<cv::Mat> sheet;
  std::vector<std::string> captions;
  int shown_kept = 0, shown_rejected = 0;
  for (const PseudoLabelScore& s : report.scores) {
    csv += fmt::format("{},{},{:.6f},{:.6f},{}\n", s.id, s.image, s.mean_confidence, s.confident_share, int(s.kept));
    if (s.kept) {
      split += s.id + "\n";
      ++report.kept;
    }
    // The sheet shows the first kContactSheetEach kept and rejected frames, with their labels.
    int& shown = s.kept ? shown_kept : shown_rejected;
    if (shown++ >= kContactSheetEach) continue;
    const cv::Mat image = ReadImage((out / "images" / (s.id + ".png")).string());
    const cv::Mat labels = ReadLabelImage((out / "labels" / (s.id + ".png")).string());
    sheet.push_back(OverlayLabels(image, labels, teacher.info().classes));
    captions.push_back(fmt::format("{} {} conf {:.2f} share {:.2f}", s.kept ? "KEPT" : "rejected", s.id,
                                   s.mean_confidence, s.confident_share));
  }
  report.csv = (out / "report.csv").string();
  report.contact_sheet = (out / "contact_sheet.jpg").string();
  WriteTextAtomic(report.csv, csv);
  WriteTextAtomic((out / "splits" / "train.txt").string(), split);
  WriteImageAtomic(report.contact_sheet, ContactSheet(sheet, captions, 4, 240));
  return report;
}

}  // namespace agronav
