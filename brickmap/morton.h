// Morton (Z-order) codes of voxel coordinates, x in the lowest bit. A voxel's
// code at a level is its brick's code shifted left by 9 plus the local code
// of the voxel inside the brick, and code >> 3 is the voxel one level up,
// so sorted codes group bricks and stay sorted when coarsened.
#pragma once

#include <cstdint>

#include "util/morton.h"  // Spread, Compact, Encode, Decode

namespace shl::morton {

// Local index (0..511) of a voxel inside its brick from coordinates 0..7.
inline int Local(int x, int y, int z) {
  static constexpr uint8_t kSpread[8] = {0, 1, 8, 9, 64, 65, 72, 73};
  return kSpread[x] | kSpread[y] << 1 | kSpread[z] << 2;
}

}  // namespace shl::morton
