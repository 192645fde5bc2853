// Internal: deterministic random numbers for everything seeded by the user.
#pragma once

#include <cstdint>

namespace agronav {

// A small deterministic generator (SplitMix64) for sampling scenes, batches
// and augmentations; not std::*_distribution, whose algorithms differ
// between standard libraries.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ULL + 0x2545F4914F6CDD1DULL) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(Next() >> 11) / 9007199254740992.0); }
  bool Chance(double p) { return Uniform(0, 1) < p; }
  int Int(int lo, int hi_inclusive) { return lo + static_cast<int>(Next() % static_cast<std::uint64_t>(hi_inclusive - lo + 1)); }

 private:
  std::uint64_t state_;
};

// The seed of one batch item: a pure function of (seed, iteration, item), so
// that a resumed run draws the same batches.
inline std::uint64_t BatchItemSeed(std::uint64_t seed, std::uint64_t iteration, std::uint64_t item) {
  Random r(seed ^ (iteration * 0x9E3779B97F4A7C15ULL) ^ (item * 0xC2B2AE3D27D4EB4FULL));
  return r.Next();
}

}  // namespace agronav
