// Training the fused navigation network (fused_model.hpp) from scratch,
// multi-task: `agronav train fused --config configs/train_fused.yaml`.
//
// Every source supervises what it has: segmentation sets (cwfid, peanut,
// perspective-veg, dpa-maize, agroscapes, cvat, cityscapes) their class masks; crdld its
// crop rows; synth (an `agronav synth` folder) its classes, rows and lane
// boundaries at once. The loss is the cross-entropy of the labelled pixels
// plus `line_loss_weight` times the binary cross-entropy of the Hough maps
// of the kinds a sample has (reference targets: +1 per line, 5x5 binomial
// blur, max-normalized). Frames are resized to the network's square input
// after the augmentation: random crops (scale and aspect), horizontal flip,
// low-resolution sources (down and up again), blur, JPEG, the photometric
// distortion (brightness, contrast, saturation, hue). Each batch is a pure
// function of (seed, iteration); resume is exact.
//
// The model validated and saved is an exponential moving average of the
// weights (weight_average). Validation: the mean F (EA thresholds) of each
// line set of its kind, the vegetation IoU of each segmentation set, and the
// mean IoU of human and vehicle (what the stops read) of each hazard set; the
// metric is their mean (each score goes into validation.csv). Hold out whole
// data sets.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "agronav/geometry.hpp"
#include "agronav/tools/training.hpp"

namespace agronav {

struct FusedTrainSource {
  std::string dataset;  // KIND:PATH[:SPLIT] (datasets.hpp); synth:DIR gives classes, rows and boundaries
  double weight = 1.0;  // share of the batches' samples, relative to the others
  // Class labels for a set without masks (crdld): "" none, or "excess-green"
  // (the classical segmenter's soil / vegetation / sky as pseudo-labels).
  std::string pseudo_labels;
};

struct FusedTrainConfig {
  std::string architecture = "fused-mobilenetv3-small";
  int numangle = 100, numrho = 100;
  ImageSize input{320, 320};
  std::string default_line_kind = "row";  // recorded in the model
  // A fused model to start from instead of the reference initialization: a
  // further stage with its own schedule and data (classes and Hough bins
  // must match, and the architecture's weights: small and small-os16 share
  // theirs, and -hough-context starts from either, its blocks as the
  // identity). Empty: from scratch.
  std::string init_from;
  std::vector<FusedTrainSource> sources;
  std::vector<std::string> validation_lines;  // row or boundary sets: mean F
  std::vector<std::string> validation_seg;    // segmentation sets: vegetation IoU
  std::vector<std::string> validation_hazards;  // segmentation sets: mean IoU of human and vehicle
  int iterations = 8000;
  int batch_size = 8;
  double lr = 1e-3;           // AdamW
  double weight_decay = 1e-4;
  int warmup = 200;           // linear warm-up iterations, then poly decay
  double poly_power = 0.9;
  double min_lr = 1e-5;
  double line_loss_weight = 10;
  // Weights of adaptation classes in the cross-entropy (by name, e.g.
  // {human: 4}); the others weigh 1. People and vehicles cover a small share
  // of the pixels, and a stop must not miss them.
  std::map<std::string, double> class_weights;
  // Decay of the weight average that is validated and saved (0: the raw
  // weights); 0.998 averages over about the last 500 iterations.
  double weight_average = 0.998;
  // Augmentation.
  double crop_probability = 0.6;  // a random crop instead of the whole frame
  double crop_min_scale = 0.55;   // of each side
  bool flip = true;
  bool photometric = true;
  double low_resolution_probability = 0.25;  // down to 35-75% and back up
  double blur_probability = 0.2;
  double jpeg_probability = 0.3;
  int max_side = 640;  // sources are kept in memory with their longer side at most this
  double threshold = 0.1;  // Hough decoding threshold for validation
  int validate_every = 500;
  int checkpoint_every = 100;
  std::uint64_t seed = 2026;
  std::string output_dir = "runs/fused";

  // Throws ConfigError naming the field and the rule.
  void Validate() const;
  // Drops the training sources of these data-set kinds (crdld, synth, cwfid,
  // ...) for a leave-one-set-out run; the validation sets stay, so their
  // scores are those of sets never trained on. Throws ConfigError for a kind
  // no source has, or where no source would remain.
  void LeaveOut(const std::vector<std::string>& kinds);
};

// Reads a training config; unknown keys and wrong types are errors.
FusedTrainConfig LoadFusedTrainConfig(const std::string& path);

// Trains, writing into config.output_dir: checkpoint.pt, best.agronav,
// last.agronav, train_log.csv, training_curve.png and validation.csv.
TrainSummary TrainFused(const FusedTrainConfig& config, const TrainRun& run = {});

}  // namespace agronav
