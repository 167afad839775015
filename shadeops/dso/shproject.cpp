// ProjectBatch (shcore.h): shProject over a grid's points, the inner loop of
// shBake.sl's gather (a call per sample). Built with -O3, -fno-math-errno and
// -fno-trapping-math (CMakeLists.txt) so the fixed-length loops below run as
// SIMD code: the normalisation of 16 directions, the basis of all 16 at once
// (ShEvalFastBatch), its transposition to point-major rows and each point's
// contiguous sum.
#include <algorithm>
#include <cmath>
#include <limits>

#include "shadeops/dso/shcore.h"
#include "shadeops/sh/basis.h"

namespace shl::dso {
namespace {

constexpr int kPiece = 16;

// ProjectBatch for `bands` known at compile time.
template <int B>
void ProjectPieces(int count, float* const* coeffs, const float* x, const float* y, const float* z,
                   const float* weight) {
  constexpr int kCoeffs = B * B;
  alignas(64) float ux[kPiece], uy[kPiece], uz[kPiece], w[kPiece];
  alignas(64) float basis[kCoeffs * kPiece], rows[kPiece * kCoeffs];
  for (int k0 = 0; k0 < count; k0 += kPiece) {
    const int m = std::min(kPiece, count - k0);
    // A short piece repeats its last direction; a zero or non-finite
    // direction is +z with weight 0, so it adds nothing.
    alignas(64) float lx[kPiece], ly[kPiece], lz[kPiece], lw[kPiece];
    for (int k = 0; k < kPiece; ++k) {
      const int from = k0 + std::min(k, m - 1);
      lx[k] = x[from], ly[k] = y[from], lz[k] = z[from], lw[k] = weight[from];
    }
    for (int k = 0; k < kPiece; ++k) {
      const float len = std::sqrt(lx[k] * lx[k] + ly[k] * ly[k] + lz[k] * lz[k]);
      const bool valid = len > 0.0f && len <= std::numeric_limits<float>::max();
      const float safe = valid ? len : 1.0f;
      ux[k] = valid ? lx[k] / safe : 0.0f;
      uy[k] = valid ? ly[k] / safe : 0.0f;
      uz[k] = valid ? lz[k] / safe : 1.0f;
      w[k] = valid ? lw[k] : 0.0f;
    }
    ShEvalFastBatch(B, size_t(kPiece), ux, uy, uz, basis);  // basis[i * kPiece + k] = Y_i(direction k)
    for (int i = 0; i < kCoeffs; ++i)
      for (int k = 0; k < kPiece; ++k) rows[k * kCoeffs + i] = basis[i * kPiece + k];
    for (int k = 0; k < m; ++k) {
      float* c = coeffs[k0 + k];
      if (w[k] == 0.0f) continue;  // an invalid direction (or a zero weight) leaves c as it is
      const float* r = rows + k * kCoeffs;
      for (int i = 0; i < kCoeffs; ++i) c[i] += w[k] * r[i];
    }
  }
}

template <int B>
void ProjectPiecesFor(int bands, int count, float* const* coeffs, const float* x, const float* y, const float* z,
                      const float* weight) {
  if constexpr (B >= 1) {
    if (bands == B) return ProjectPieces<B>(count, coeffs, x, y, z, weight);
    ProjectPiecesFor<B - 1>(bands, count, coeffs, x, y, z, weight);
  }
}

}  // namespace

void ProjectBatch(int length, int count, float* const* coeffs, const float* x, const float* y, const float* z,
                  const float* weight) {
  const int bands = BandsForLength(length);
  if (bands == 0 || count <= 0) return;
  if (bands > kShMaxFastBands) {
    for (int k = 0; k < count; ++k) {
      const float d[3] = {x[k], y[k], z[k]};
      Project(coeffs[k], length, d, 1.0f, weight[k]);
    }
    return;
  }
  ProjectPiecesFor<kShMaxFastBands>(bands, count, coeffs, x, y, z, weight);
}

}  // namespace shl::dso
