// The blurred hider's sample scans, four samples a lane each: the passes
// of a cheap conservative test gathered without a branch (a branch on a
// test that passes a fraction of the samples mispredicts), and a run's
// lanes past its end masked off so that a run of a few samples costs one
// pass of a loop whose count the branch predictor guesses.
#pragma once

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace shl::reyes {

constexpr int kSampleLanes = 4;

// Lane mask of the first m lanes of a run that has m = 0..4 left.
inline int FirstLanes(int m) { return m >= kSampleLanes ? 15 : (1 << m) - 1; }

#ifdef __SSE2__
// Appends to out[n..] the indices k + j of the lanes j set in mask (in
// order), writing four slots (out must have room); returns the new count.
inline int AppendLanes(int* out, int n, int k, int mask) {
  // For each mask, the set lanes in order (the rest 0) and their number.
  alignas(16) static constexpr int kCompact[16][4] = {
      {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0}, {1, 2, 0, 0}, {0, 1, 2, 0},
      {3, 0, 0, 0}, {0, 3, 0, 0}, {1, 3, 0, 0}, {0, 1, 3, 0}, {2, 3, 0, 0}, {0, 2, 3, 0}, {1, 2, 3, 0}, {0, 1, 2, 3}};
  static constexpr int kCount[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};
  _mm_storeu_si128(reinterpret_cast<__m128i*>(out + n),
                   _mm_add_epi32(_mm_set1_epi32(k), _mm_load_si128(reinterpret_cast<const __m128i*>(kCompact[mask]))));
  return n + kCount[mask];
}
#endif

}  // namespace shl::reyes
