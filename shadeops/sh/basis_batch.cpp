// The batched fast evaluator. This file is compiled with -O3 so GCC
// vectorises the per-direction loop (the generated polynomials are straight
// line code, one SIMD lane per direction), and the kernel is cloned for
// AVX-512 / AVX2 / baseline x86-64 with an ifunc resolver picking the best at
// load time, so one binary runs everywhere and uses wide vectors where the
// CPU has them.
#include <cstring>

#include "shadeops/sh/basis.h"
#include "shadeops/sh/basis_poly.h"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define SHL_SH_CLONES __attribute__((target_clones("avx512f", "avx2,fma", "default")))
#else
#define SHL_SH_CLONES
#endif

namespace shl {

namespace {

constexpr int kBlock = 16;

template <int B>
SHL_SH_INLINE void Block(const float* SHL_SH_RESTRICT x, const float* SHL_SH_RESTRICT y,
           const float* SHL_SH_RESTRICT z, float* SHL_SH_RESTRICT out) {
  for (int k = 0; k < kBlock; ++k) {
    if constexpr (B == 1) detail::ShPoly1<float, kBlock>(x[k], y[k], z[k], out + k);
    if constexpr (B == 2) detail::ShPoly2<float, kBlock>(x[k], y[k], z[k], out + k);
    if constexpr (B == 3) detail::ShPoly3<float, kBlock>(x[k], y[k], z[k], out + k);
    if constexpr (B == 4) detail::ShPoly4<float, kBlock>(x[k], y[k], z[k], out + k);
    if constexpr (B == 5) detail::ShPoly5<float, kBlock>(x[k], y[k], z[k], out + k);
    if constexpr (B == 6) detail::ShPoly6<float, kBlock>(x[k], y[k], z[k], out + k);
    if constexpr (B == 7) detail::ShPoly7<float, kBlock>(x[k], y[k], z[k], out + k);
    if constexpr (B == 8) detail::ShPoly8<float, kBlock>(x[k], y[k], z[k], out + k);
  }
}

template <int B>
SHL_SH_INLINE void Run(size_t n, const float* x, const float* y, const float* z, float* out) {
  constexpr int kCoeffs = B * B;
  alignas(64) float tile[kCoeffs * kBlock];
  alignas(64) float tx[kBlock], ty[kBlock], tz[kBlock];
  for (size_t begin = 0; begin < n; begin += kBlock) {
    const size_t count = n - begin < size_t(kBlock) ? n - begin : size_t(kBlock);
    const float *bx = x + begin, *by = y + begin, *bz = z + begin;
    if (count < size_t(kBlock)) {
      // Tail: pad with +z so the full-width kernel stays in bounds.
      for (int k = 0; k < kBlock; ++k) {
        tx[k] = size_t(k) < count ? bx[k] : 0.f;
        ty[k] = size_t(k) < count ? by[k] : 0.f;
        tz[k] = size_t(k) < count ? bz[k] : 1.f;
      }
      bx = tx;
      by = ty;
      bz = tz;
    }
    if (n == size_t(kBlock)) {
      Block<B>(bx, by, bz, out);  // the common 16-direction case writes in place
      return;
    }
    Block<B>(bx, by, bz, tile);
    for (int i = 0; i < kCoeffs; ++i)
      std::memcpy(out + size_t(i) * n + begin, tile + i * kBlock, count * sizeof(float));
  }
}

SHL_SH_CLONES void BatchKernel(int bands, size_t n, const float* x, const float* y,
                               const float* z, float* out) {
  switch (bands) {
    case 1: Run<1>(n, x, y, z, out); break;
    case 2: Run<2>(n, x, y, z, out); break;
    case 3: Run<3>(n, x, y, z, out); break;
    case 4: Run<4>(n, x, y, z, out); break;
    case 5: Run<5>(n, x, y, z, out); break;
    case 6: Run<6>(n, x, y, z, out); break;
    case 7: Run<7>(n, x, y, z, out); break;
    case 8: Run<8>(n, x, y, z, out); break;
    default: break;
  }
}

}  // namespace

void ShEvalFastBatch(int bands, size_t n, const float* x, const float* y, const float* z,
                     float* out) {
  DCHECK(bands >= 1 && bands <= kShMaxFastBands);
  BatchKernel(bands, n, x, y, z, out);
}

const char* ShEvalFastBatchIsa() {
#if defined(__GNUC__) && defined(__x86_64__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return "avx512f";
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return "avx2";
#endif
  return "default";
}

}  // namespace shl
