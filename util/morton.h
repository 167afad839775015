// Morton (Z-order) codes of 3D integer coordinates, 21 bits per axis, x in
// the lowest bit. Shared by point sorting (raytrace) and the brick map octree.
#pragma once

#include <cstdint>

namespace shl::morton {

inline uint64_t Spread(uint32_t v) {  // 21 bits -> every third bit
  uint64_t x = v & 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}
inline uint32_t Compact(uint64_t x) {
  x &= 0x1249249249249249ULL;
  x = (x ^ (x >> 2)) & 0x10c30c30c30c30c3ULL;
  x = (x ^ (x >> 4)) & 0x100f00f00f00f00fULL;
  x = (x ^ (x >> 8)) & 0x1f0000ff0000ffULL;
  x = (x ^ (x >> 16)) & 0x1f00000000ffffULL;
  x = (x ^ (x >> 32)) & 0x1fffff;
  return uint32_t(x);
}
inline uint64_t Encode(uint32_t x, uint32_t y, uint32_t z) { return Spread(x) | Spread(y) << 1 | Spread(z) << 2; }
inline void Decode(uint64_t code, uint32_t& x, uint32_t& y, uint32_t& z) {
  x = Compact(code);
  y = Compact(code >> 1);
  z = Compact(code >> 2);
}

}  // namespace shl::morton
