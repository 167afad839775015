// gatherlanes.h's loops. Built with -O3, -fno-math-errno and
// -fno-trapping-math (renderer/sl/CMakeLists.txt) so GCC vectorises them,
// the masked ones as selects rather than branches (the masks are a
// gather's hit flags, as good as random to a branch predictor). SIMD sqrt,
// division and sums round as the scalar ones: the same bits.
#include "renderer/sl/gatherlanes.h"

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace shl::sl {

void HitLanes(const uint8_t* __restrict hit, size_t count, float* __restrict lanes) {
  for (size_t j = 0; j < count; ++j) lanes[j] = hit[j] ? 1.0f : 0.0f;
}

namespace {

// The scalar forms, for the tails of the SIMD loops (and targets without SSE).
inline float AddWhere(uint8_t m, float r, float y) { return m ? r + y : r; }
inline void NormalizeOne(const float* x, float* o) {
  const float a = x[0], b = x[1], c = x[2];
  const float l = std::sqrt((a * a + b * b) + c * c);  // glm::length: (x x + y y) + z z
  if (l > 0) o[0] = a / l, o[1] = b / l, o[2] = c / l;
  else o[0] = o[1] = o[2] = 0.0f;
}

#if defined(__SSE2__)
// Lanes where four mask bytes are set, as an all-ones float mask.
inline __m128 MaskOf4(const uint8_t* m) {
  const __m128i bytes = _mm_setr_epi32(m[0], m[1], m[2], m[3]);
  return _mm_castsi128_ps(_mm_cmpgt_epi32(bytes, _mm_setzero_si128()));
}
inline __m128 Select(__m128 mask, __m128 a, __m128 b) {  // mask ? a : b
  return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}
#endif

}  // namespace

void AddCarried(float* __restrict r, const float* __restrict y, bool yVarying, const uint8_t* __restrict mask,
                size_t n, size_t K) {
  size_t i0 = 0;
#if defined(__SSE2__)
  // Four points at a time, their sums in a register over the samples.
  for (; i0 + 4 <= n; i0 += 4) {
    __m128 acc = _mm_loadu_ps(r + i0);
    const __m128 one = _mm_set1_ps(y[0]);
    for (size_t k = 0; k < K; ++k) {
      const __m128 add = yVarying ? _mm_loadu_ps(y + k * n + i0) : one;
      acc = Select(MaskOf4(mask + k * n + i0), _mm_add_ps(acc, add), acc);
    }
    _mm_storeu_ps(r + i0, acc);
  }
#endif
  for (size_t i = i0; i < n; ++i) {
    float acc = r[i];
    for (size_t k = 0; k < K; ++k) acc = AddWhere(mask[k * n + i], acc, yVarying ? y[k * n + i] : y[0]);
    r[i] = acc;
  }
}

void AddTerms(float* __restrict d, const float* __restrict terms, const uint8_t* __restrict mask, size_t n, size_t K,
              size_t per) {
#if defined(__SSE2__)
  if (per == 16) {  // shBake.sl's 16 coefficients: a point's sums in four registers
    for (size_t i = 0; i < n; ++i) {
      float* di = d + i * 16;
      __m128 s0 = _mm_loadu_ps(di), s1 = _mm_loadu_ps(di + 4), s2 = _mm_loadu_ps(di + 8), s3 = _mm_loadu_ps(di + 12);
      for (size_t k = 0; k < K; ++k) {
        const size_t lane = k * n + i;
        const __m128 on = _mm_castsi128_ps(_mm_set1_epi32(mask[lane] ? -1 : 0));
        const float* t = terms + lane * 16;
        s0 = Select(on, _mm_add_ps(s0, _mm_loadu_ps(t)), s0);
        s1 = Select(on, _mm_add_ps(s1, _mm_loadu_ps(t + 4)), s1);
        s2 = Select(on, _mm_add_ps(s2, _mm_loadu_ps(t + 8)), s2);
        s3 = Select(on, _mm_add_ps(s3, _mm_loadu_ps(t + 12)), s3);
      }
      _mm_storeu_ps(di, s0), _mm_storeu_ps(di + 4, s1), _mm_storeu_ps(di + 8, s2), _mm_storeu_ps(di + 12, s3);
    }
    return;
  }
#endif
  for (size_t i = 0; i < n; ++i) {
    float* di = d + i * per;
    for (size_t k = 0; k < K; ++k) {
      const size_t lane = k * n + i;
      const float* t = terms + lane * per;
      for (size_t e = 0; e < per; ++e) di[e] = AddWhere(mask[lane], di[e], t[e]);
    }
  }
}

void NormalizeLanes(const float* __restrict x, float* __restrict out, const uint8_t* __restrict mask, size_t n) {
  size_t i0 = 0;
#if defined(__SSE2__)
  alignas(16) float o[12];
  for (; i0 + 4 <= n; i0 += 4) {
    const float* v = x + 3 * i0;
    const __m128 a = _mm_setr_ps(v[0], v[3], v[6], v[9]), b = _mm_setr_ps(v[1], v[4], v[7], v[10]),
                 c = _mm_setr_ps(v[2], v[5], v[8], v[11]);
    const __m128 l = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(a, a), _mm_mul_ps(b, b)), _mm_mul_ps(c, c)));
    const __m128 unit = _mm_cmpgt_ps(l, _mm_setzero_ps());  // false for NaN, as l > 0
    const __m128 safe = Select(unit, l, _mm_set1_ps(1.0f));
    const __m128 na = _mm_and_ps(unit, _mm_div_ps(a, safe)), nb = _mm_and_ps(unit, _mm_div_ps(b, safe)),
                 nc = _mm_and_ps(unit, _mm_div_ps(c, safe));
    alignas(16) float fa[4], fb[4], fc[4];
    _mm_store_ps(fa, na), _mm_store_ps(fb, nb), _mm_store_ps(fc, nc);
    for (int j = 0; j < 4; ++j) o[3 * j] = fa[j], o[3 * j + 1] = fb[j], o[3 * j + 2] = fc[j];
    float* dst = out + 3 * i0;
    if (!mask) {
      for (int q = 0; q < 3; ++q) _mm_storeu_ps(dst + 4 * q, _mm_load_ps(o + 4 * q));
      continue;
    }
    // The twelve floats of the four points, each point's mask on its three.
    const uint8_t* m = mask + i0;
    const __m128i zero = _mm_setzero_si128();
    const __m128 keep[3] = {
        _mm_castsi128_ps(_mm_cmpgt_epi32(_mm_setr_epi32(m[0], m[0], m[0], m[1]), zero)),
        _mm_castsi128_ps(_mm_cmpgt_epi32(_mm_setr_epi32(m[1], m[1], m[2], m[2]), zero)),
        _mm_castsi128_ps(_mm_cmpgt_epi32(_mm_setr_epi32(m[2], m[3], m[3], m[3]), zero))};
    for (int q = 0; q < 3; ++q)
      _mm_storeu_ps(dst + 4 * q, Select(keep[q], _mm_load_ps(o + 4 * q), _mm_loadu_ps(dst + 4 * q)));
  }
#endif
  for (size_t i = i0; i < n; ++i)
    if (!mask || mask[i]) NormalizeOne(x + 3 * i, out + 3 * i);
}

}  // namespace shl::sl
