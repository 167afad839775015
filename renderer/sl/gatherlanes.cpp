// gatherlanes.h's loops. Built with -O3 (renderer/sl/CMakeLists.txt) so
// GCC vectorises them; selects rather than branches, since the masks are
// a gather's hit flags, as good as random to a branch predictor.
#include "renderer/sl/gatherlanes.h"

namespace shl::sl {

void HitLanes(const uint8_t* hit, size_t count, float* lanes) {
  for (size_t j = 0; j < count; ++j) lanes[j] = hit[j] ? 1.0f : 0.0f;
}

void AddCarried(float* r, const float* y, bool yVarying, const uint8_t* mask, size_t n, size_t K) {
  if (!yVarying) {
    const float v = y[0];
    for (size_t k = 0; k < K; ++k) {
      const uint8_t* m = mask + k * n;
      for (size_t i = 0; i < n; ++i) r[i] = m[i] ? r[i] + v : r[i];
    }
    return;
  }
  for (size_t k = 0; k < K; ++k) {
    const uint8_t* m = mask + k * n;
    const float* yk = y + k * n;
    for (size_t i = 0; i < n; ++i) r[i] = m[i] ? r[i] + yk[i] : r[i];
  }
}

}  // namespace shl::sl
