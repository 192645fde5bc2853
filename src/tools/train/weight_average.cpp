#include "tools/train/weight_average.hpp"

#include <algorithm>
#include <cassert>

#include "nn/layers.hpp"

namespace agronav {

WeightAverage::WeightAverage(torch::nn::Module& source, torch::nn::Module& average, double decay)
    : source_(source), average_(average), decay_(decay) {
  assert(decay >= 0 && decay < 1);
  nn::CopyWeights(source_, average_);
}

double WeightAverage::DecayAt(double decay, int step) { return std::min(decay, (1.0 + step) / (10.0 + step)); }

void WeightAverage::Update(int step) {
  torch::NoGradGuard no_grad;
  const double d = DecayAt(decay_, step);
  const auto from = source_.named_parameters(), to = average_.named_parameters();
  for (const auto& item : from) to[item.key()].mul_(d).add_(item.value(), 1.0 - d);
  const auto from_buffers = source_.named_buffers(), to_buffers = average_.named_buffers();
  for (const auto& item : from_buffers) to_buffers[item.key()].copy_(item.value());
}

}  // namespace agronav
