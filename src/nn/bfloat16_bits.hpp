// Internal: bfloat16 as its raw 16 bits, for the hand-written inference
// loops (plain integer and float operations, so the compiler vectorizes them).
#pragma once

#include <cstdint>
#include <cstring>

namespace agronav::nn {

// Exact: a bfloat16 is the top half of a float32.
inline float BFloat16ToFloat(std::uint16_t bits) {
  const std::uint32_t wide = static_cast<std::uint32_t>(bits) << 16;
  float v;
  std::memcpy(&v, &wide, sizeof v);
  return v;
}

// A float32, the bits of a bfloat16 or an integer as float32, for loops over any.
inline float AsFloat(float v) { return v; }
inline float AsFloat(std::uint16_t bits) { return BFloat16ToFloat(bits); }
inline float AsFloat(std::int8_t v) { return v; }  // an int8 map's integers
inline float AsFloat(std::uint8_t v) { return v; }

// Round to nearest even, NaN kept: libtorch's float -> bfloat16 conversion.
inline std::uint16_t FloatToBFloat16(float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return v != v ? std::uint16_t{0x7FC0} : static_cast<std::uint16_t>((bits + 0x7FFF + ((bits >> 16) & 1)) >> 16);
}

}  // namespace agronav::nn
