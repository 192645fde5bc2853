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

#include "agronav/frame_source.hpp"
#include "agronav/fused_model.hpp"
#include "agronav/row_lattice.hpp"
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

// ---- rows and classes from a fused teacher ----
//
//   agronav pseudo-label --rows --model teacher.agronav --images frames/|drive.mp4 --out pseudo/
//
// The teacher is made stronger by what one look does not have: its rows at a
// permissive threshold on the frame and on the mirrored frame (test-time
// augmentation), the classical rows of its vegetation mask (green rows) and
// of the ground's structure (bare ridges, where the horizon is in view), are
// one field's rows only where they make a lattice (one vanishing point, one
// spacing: row_lattice.hpp), which also fills a row missed between two seen
// ones; its classes are kept where both looks agree. Each look is judged on
// its own (a look that sees nothing of the field does not veto one that
// does); looks trusted apart are merged where their lattices agree.
// A frame is trusted when enough rows are seen and the lattice explains most
// of the candidates' score: the rule is fixed here, not tuned per field.
// Writes pseudo/images, rows (NKL), unsure (NKL: the lattice's rows beyond
// the seen ones, which training takes as neither row nor not-row), labels
// (adaptation ids, 255 unsure),
// splits/train.txt (the trusted frames: `pseudo-rows:pseudo:train` for
// `agronav train fused`), records.jsonl (every frame: its rows, the
// decision and why, in the results.jsonl form `agronav eval lines
// --predictions` reads) and contact_sheet.jpg.

struct RowPseudoLabelOptions {
  double candidate_threshold = 0.05;  // Hough probability of a candidate row (the pipeline's is 0.2)
  bool mirror = true;                  // also look at the mirrored frame
  bool vegetation_rows = true;         // candidates from the vegetation mask (classical.hpp)
  bool structure_rows = true;          // candidates from the ground's structure (structure_rows.hpp)
  RowLatticeOptions lattice;
  int min_seen_rows = 3;               // rows the teacher saw on the lattice
  double min_explained_share = 0.7;    // of the candidates' score, on the lattice's rows
  int every = 1;                       // every Nth frame of the input
  std::string output_dir = "pseudo";
  bool show_progress = true;
  void Validate() const;
};

struct RowPseudoLabel {
  bool kept = false;
  std::string reason;                // why not, when !kept
  std::vector<ScoredLine> rows;      // the lattice's rows (filled ones with score 0), when kept
  RowLattice lattice;
  std::vector<std::string> looks;    // the looks whose rows these are: network, vegetation, structure
  cv::Mat labels;                    // adaptation ids, 255 where the looks disagree
};

// The decision on one frame's candidate rows (frame pixels) of an image of `size`.
RowPseudoLabel TrustRows(const std::vector<ScoredLine>& candidates, ImageSize size,
                         const RowPseudoLabelOptions& options);

// One look's candidate rows (frame pixels, any score scale).
struct RowLook {
  std::string name;
  std::vector<ScoredLine> lines;
};

// The decision on several looks at one frame: each look's own lattice
// (TrustRows, its lines' scores scaled to its best); the looks trusted on
// their own, merged where they make one lattice together, else the one that
// sees the most rows; refused with every look's reason.
RowPseudoLabel TrustLooks(const std::vector<RowLook>& looks, ImageSize size, const RowPseudoLabelOptions& options);

// The teacher's rows and classes of one frame (looks: the network's on the
// frame and its mirror image, and the classical vegetation and structure rows).
RowPseudoLabel PseudoLabelFrame(const FusedModel& teacher, const cv::Mat& frame_bgr,
                                const RowPseudoLabelOptions& options);

struct RowPseudoLabelReport {
  int frames = 0;  // looked at
  int kept = 0;
  int rows_seen = 0, rows_filled = 0;  // over the kept frames
  std::string records;
  std::string contact_sheet;
};

// Labels every `every`-th frame of `input` (a folder of images or a video);
// throws InputError when it cannot be opened or no frame of it be read.
RowPseudoLabelReport PseudoLabelRows(const FusedModel& teacher, const std::string& input,
                                     const RowPseudoLabelOptions& options);
// The same over a source already open (frames of a video are named by their
// position, files by their stem); none read gives a report of 0 frames.
RowPseudoLabelReport PseudoLabelRows(const FusedModel& teacher, FrameSource& source,
                                     const RowPseudoLabelOptions& options);

}  // namespace agronav
