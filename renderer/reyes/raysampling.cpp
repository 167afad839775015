// ConeSampler::Directions, the gather batches' ray directions. Built with -O3
// and -fno-math-errno (renderer/reyes/CMakeLists.txt) so GCC vectorises the
// fixed-length block loops; every operation is the one operator() does, in
// the same order, and SIMD sqrt, division, products and sums round exactly
// as the scalar ones, so the directions are bit-identical.
#include "renderer/reyes/raysampling.h"

namespace shl::reyes {

namespace {
constexpr int kBlock = 16;
}  // namespace

template <bool kCosine>
void ConeSampler::Block(const float* u, const float* ca, const float* sa, int n, float* ox, float* oy,
                        float* oz) const {
  const float fn = float(n);
  for (int j = 0; j < kBlock; ++j) {
    float u1 = (u[j] + 0.5f) / fn + shift1_;
    // u1 - floor(u1) for u1 in [0, 2], the only values it takes (k < n and
    // the shift below 1), as selects rather than a floor.
    u1 -= (u1 >= 1.0f ? 1.0f : 0.0f) + (u1 >= 2.0f ? 1.0f : 0.0f);
    float cosT, sinT;
    if constexpr (kCosine) {
      sinT = std::sqrt(u1) * sinMax_;
      cosT = std::sqrt(std::max(0.0f, 1 - sinT * sinT));
    } else {
      cosT = 1 - u1 * oneMinusCosMax_;
      sinT = std::sqrt(std::max(0.0f, 1 - cosT * cosT));
    }
    const float c = ca[j] * turnC_ - sa[j] * turnS_, s = sa[j] * turnC_ + ca[j] * turnS_;
    // (sinT c) t + (sinT s) b + cosT n, component by component, as glm does.
    const float sc = sinT * c, ss = sinT * s;
    ox[j] = sc * t_.x + ss * b_.x + cosT * n_.x;
    oy[j] = sc * t_.y + ss * b_.y + cosT * n_.y;
    oz[j] = sc * t_.z + ss * b_.z + cosT * n_.z;
  }
}

void ConeSampler::Directions(int k0, int count, int n, float* dx, float* dy, float* dz) const {
  alignas(64) float u[kBlock], ca[kBlock], sa[kBlock], ox[kBlock], oy[kBlock], oz[kBlock];
  for (int b = 0; b < count; b += kBlock) {
    const int m = std::min(kBlock, count - b);
    for (int j = 0; j < kBlock; ++j) {
      const int k = k0 + b + std::min(j, m - 1);  // a short tail repeats its last sample
      const UnitAngle a = HammersleyAngle(k);
      ca[j] = a.c, sa[j] = a.s, u[j] = float(k);
    }
    if (cosine_) Block<true>(u, ca, sa, n, ox, oy, oz);
    else Block<false>(u, ca, sa, n, ox, oy, oz);
    for (int j = 0; j < m; ++j) dx[b + j] = ox[j], dy[b + j] = oy[j], dz[b + j] = oz[j];
  }
}

}  // namespace shl::reyes
