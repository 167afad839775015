// SplitMix64: a tiny, well-mixed generator that gives the same numbers on
// every platform (std:: distributions do not), so a seed reproduces samples
// everywhere and independent streams (one per triangle, per point) keep
// results independent of the thread count.
#pragma once

#include <cstdint>

namespace shl {

struct SplitMix64 {
  uint64_t state;
  uint64_t Next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double Uniform() { return double(Next() >> 11) * 0x1.0p-53; }            // [0, 1), 53 bits
  float UniformFloat() { return float(Next() >> 40) * (1.0f / 16777216.0f); }  // [0, 1), 24 bits
};

}  // namespace shl
