// Training Deep Hough line networks: `agronav train lines --config cfg.yaml`.
//
// The reference recipe (algorithms.md, section 3): images resized to the
// input size, each ground-truth line +1 at its (theta, rho) bin, the 5x5
// binomial blur, max normalization; binary cross-entropy with logits; Adam
// lr 2e-4 at a constant rate; horizontal flip as the only augmentation (here
// on the fly: each batch item is flipped with probability 1/2). Validation:
// the mean F over the 99 EA thresholds; the best model is kept.
//
// The input is the raw image or the overlay (image and colour mask blended)
// of a segmenter or of the ground-truth class masks, so the paper's
// raw-versus-overlay comparison can be rerun.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "agronav/geometry.hpp"
#include "agronav/tools/training.hpp"

namespace agronav {

struct LineTrainConfig {
  std::string backbone = "mobilenetv2";  // mobilenetv2, resnet18, resnet50
  int numangle = 100, numrho = 100;
  ImageSize input{400, 400};
  std::string line_kind;  // recorded in the model; empty: the training set's kind
  // raw: the image as it is; overlay: blended with the mask of `overlay_method`:
  // classical (excess green), learned (the model `overlay_seg_model`) or
  // labels (the data set's own class masks: the ground-truth overlay; the
  // synthetic sets have them). At inference the pipeline's segmenter makes it.
  std::string input_kind = "raw";
  std::string overlay_method = "classical";
  std::string overlay_seg_model;

  std::vector<std::string> train;       // line data sets, KIND:PATH[:SPLIT]
  std::vector<std::string> validation;  // scored by mean F over the EA thresholds
  int iterations = 3000;
  int batch_size = 8;
  double lr = 2e-4;
  bool flip = true;
  // Starts the fusion bias at the logit of the training targets' mean instead
  // of libtorch's default (a deviation from the reference, which starts from
  // ImageNet weights): from scratch, hundreds of iterations otherwise go into
  // pushing ~10^4 background bins down to the ~0.5% foreground rate.
  bool prior_bias = true;
  double threshold = 0.1;  // decoding threshold for validation
  int validate_every = 500;
  int checkpoint_every = 100;
  std::uint64_t seed = 1997;
  std::string output_dir = "runs/lines";

  // Throws ConfigError naming the field and the rule.
  void Validate() const;
};

// Reads a training config; unknown keys and wrong types are errors.
LineTrainConfig LoadLineTrainConfig(const std::string& path);

// Trains, writing into config.output_dir: checkpoint.pt, best.agronav,
// last.agronav, train_log.csv and training_curve.png.
TrainSummary TrainLines(const LineTrainConfig& config, const TrainRun& run = {});

}  // namespace agronav
