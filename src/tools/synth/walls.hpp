// Internal: the rows' walls of vineyards, orchards and hedged tracks, ray-cast.
// Walls are slabs along +Y centred on the row centres X = (k + 1/2) * spacing,
// with a ragged face and top; vines stand on trunks below their canopy, with
// trellis posts along the row.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "agronav/tools/synth.hpp"

namespace agronav::synth {

struct Sunlight {
  double direction[3];  // unit vector towards the sun
  double strength;      // 0 overcast .. 1 clear
};

struct WallHit {
  double distance = 0;  // along the ray, metres
  cv::Vec3d colour;     // lit, before haze (BGR)
  std::uint8_t label = 0;
};

// The first wall, trunk or post the ray from `origin` along the unit
// `direction` meets before the ground, if any (the field's kind has walls
// where wall_top_m > 0).
bool CastToWalls(const FieldLayout& field, std::uint32_t seed, const Sunlight& sun, const double origin[3],
                 const double direction[3], WallHit& hit);

}  // namespace agronav::synth
