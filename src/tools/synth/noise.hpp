// Internal: deterministic hashing and value noise for textures and
// placement. Everything is a pure function of its inputs and a seed, so a
// scene renders identically on every run and thread count.
#pragma once

#include <cmath>
#include <cstdint>

namespace agronav::synth {

// Uniform in [0, 1) from integer coordinates and a seed (SplitMix64 finalizer).
inline double Hash(std::int64_t a, std::int64_t b, std::uint32_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ULL ^
                    (static_cast<std::uint64_t>(b) + 0x632BE59BD9B4E019ULL + (std::uint64_t(seed) << 32));
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBULL;
  h ^= h >> 33;
  return static_cast<double>(h >> 11) / 9007199254740992.0;
}

// Four uniforms in [0, 1) (16 bits each) from one hash: cheaper than four.
struct Uniform4 {
  double v[4];
};
inline Uniform4 Hash4(std::int64_t a, std::int64_t b, std::uint32_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(Hash(a, b, seed) * 18446744073709551616.0);
  Uniform4 u;
  for (double& v : u.v) {
    v = static_cast<double>(h & 0xFFFF) / 65536.0;
    h >>= 16;
  }
  return u;
}

// Piecewise-constant noise over cells of size `cell`.
inline double CellNoise(double x, double y, double cell, std::uint32_t seed) {
  return Hash(static_cast<std::int64_t>(std::floor(x / cell)), static_cast<std::int64_t>(std::floor(y / cell)), seed);
}

// Smooth value noise in [0, 1): bilinear between cell corners, smoothstep weights.
inline double ValueNoise(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  const double a = Hash(ix, iy, seed), b = Hash(ix + 1, iy, seed);
  const double c = Hash(ix, iy + 1, seed), d = Hash(ix + 1, iy + 1, seed);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

// Two octaves of value noise, in [0, 1).
inline double Fbm(double x, double y, std::uint32_t seed) {
  return (2.0 * ValueNoise(x, y, seed) + ValueNoise(2.03 * x + 17.1, 2.03 * y - 9.7, seed + 1)) / 3.0;
}

}  // namespace agronav::synth
