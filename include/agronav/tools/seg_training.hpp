// Training segmentation networks: `agronav train seg --config cfg.yaml`.
//
// The reference recipe (algorithms.md, section 6): SGD lr 0.01, momentum 0.9,
// weight decay 5e-4, poly decay (power 0.9, min lr 1e-4) per iteration,
// cross-entropy with ignore 255; augmentation: random rescale 0.5-2.0, random
// crop with a cap on one class's share, horizontal flip, photometric
// distortion. Stages run in order and each starts from the previous one's
// weights: the paper's domain adaptation is stage 1 on pseudo-labels, stage 2
// on the few manual labels.
//
// Every batch is a pure function of (seed, iteration), so a resumed run
// continues exactly as an uninterrupted one would.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "agronav/classes.hpp"
#include "agronav/tools/training.hpp"

namespace agronav {

struct SegTrainSource {
  std::string dataset;  // KIND:PATH[:SPLIT] (docs/datasets.md)
  double weight = 1.0;  // sampling weight among the stage's sources
};

struct SegTrainStage {
  std::string name = "train";
  std::vector<SegTrainSource> sources;
  int iterations = 1000;
  double lr = 0.01;  // start of this stage's poly schedule
};

struct SegTrainConfig {
  std::string architecture = "mobilenetv3-small-lraspp";
  ClassSet classes = ClassSet::kAdaptation;
  std::vector<SegTrainStage> stages;
  std::vector<std::string> validation;  // data sets scored by mIoU

  int batch_size = 8;
  int crop_height = 256, crop_width = 256;
  // Each image is first scaled so its shorter side is base_short_side (0:
  // as it is), then by a random ratio in [scale_min, scale_max].
  int base_short_side = 0;
  double scale_min = 0.5, scale_max = 2.0;
  double cat_max_ratio = 0.75;  // a crop dominated by one class is redrawn (10 tries)
  bool flip = true;
  bool photometric = true;

  double momentum = 0.9, weight_decay = 5e-4, poly_power = 0.9, min_lr = 1e-4;
  std::vector<double> class_weights;  // empty: all 1

  int validate_every = 500;      // iterations; also at the end of each stage
  int checkpoint_every = 100;    // iterations
  int validation_width = 512;    // inference width for validation
  std::uint64_t seed = 0;
  std::string output_dir = "runs/seg";

  // Throws ConfigError naming the field and the rule.
  void Validate() const;
};

// Reads a training config; unknown keys and wrong types are errors.
SegTrainConfig LoadSegTrainConfig(const std::string& path);

// Trains, writing into config.output_dir: checkpoint.pt (resume state),
// best.agronav and last.agronav (model files), train_log.csv and
// training_curve.png.
TrainSummary TrainSegmentation(const SegTrainConfig& config, const TrainRun& run = {});

}  // namespace agronav
