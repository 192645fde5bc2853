// Internal: an exponential moving average of a network's weights (Polyak
// averaging). From-scratch training on a few hundred real frames is noisy
// from one checkpoint to the next; the average is what gets validated and
// saved, the network keeps training. Buffers (batch-norm statistics) are
// copied, not averaged.
#pragma once

#include <torch/torch.h>

namespace agronav {

class WeightAverage {
 public:
  // `average` has the same structure as `source`; it starts as its copy.
  WeightAverage(torch::nn::Module& source, torch::nn::Module& average, double decay);

  // After optimizer step `step` (0-based). The decay ramps up as
  // min(decay, (1 + step) / (10 + step)), so that early steps, far from
  // where training ends, do not dominate.
  void Update(int step);

  static double DecayAt(double decay, int step);

 private:
  torch::nn::Module& source_;
  torch::nn::Module& average_;
  double decay_;
};

}  // namespace agronav
