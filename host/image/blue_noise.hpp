// Internal: a blue-noise threshold mask (Ulichney's void-and-cluster, 1993), the priorities
// f_repaint's candidates draw in: the candidates under any threshold spread evenly, with no
// clumps and no holes, so stipples and pen strokes in light tones read as an even, sparse texture
// rather than as white noise.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

namespace volart::detail {

constexpr int kBlueNoiseSize = 64;

// kBlueNoiseSize^2 ranks r / kBlueNoiseSize^2, row-major, a permutation of 0, 1/n, ..., (n-1)/n,
// tileable (distances wrap around). Computed once per process (about 0.15 s) and the same every
// time (std::minstd_rand, doubles summed in a fixed order; only the C library's exp could differ
// between machines).
const std::vector<float>& BlueNoiseRanks();

// Where a seed starts the mask's tiling: (x, y) in [0, kBlueNoiseSize), from a hash of the seed.
glm::ivec2 BlueNoiseOffset(std::uint32_t seed);

}  // namespace volart::detail
