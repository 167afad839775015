// Real spherical-harmonic basis in the convention of the thesis (Kranzler 2011,
// listing 4.1 and appendix B): associated Legendre recurrence with the
// Condon-Shortley phase, Y_l^m = sqrt2 K cos(m phi) P_l^m(cos theta) for m>0,
// K P_l^0 for m=0, sqrt2 K sin(|m| phi) P_l^|m| for m<0; coefficient index
// i = l(l+1)+m. So Y_1^-1 = -sqrt(3/4pi) y, Y_1^0 = sqrt(3/4pi) z,
// Y_1^1 = -sqrt(3/4pi) x.
//
// API: ShIndex / ShCoefficientCount; ShEvalGeneric (any band count up to
// kShMaxBands, float or double, stable normalised recurrence); ShEvalFast
// (1..kShMaxFastBands bands, generated Cartesian polynomials, scalar) and
// ShEvalFastBatch (SoA directions, coefficient-major output, vectorised with
// runtime AVX2/AVX-512 dispatch). These are the UNCHECKED hot paths: the
// direction must be unit length and the band count in range (DCHECK only).
// ShEvalChecked validates its input and returns a Status naming the problem.
// ShBasis(l, m, theta, phi) and ShEvalSpherical are (theta, phi) helpers for
// code written against the thesis' interface.
#pragma once

#include <cstddef>
#include <span>

#include "util/error.h"
#include "util/math.h"

namespace shl {

// Largest band count the generic evaluator (and rotation, projection) accept.
inline constexpr int kShMaxBands = 32;
// Largest band count of the generated fast evaluator (64 coefficients).
inline constexpr int kShMaxFastBands = 8;

constexpr int ShIndex(int l, int m) { return l * (l + 1) + m; }
constexpr int ShCoefficientCount(int bands) { return bands * bands; }
// Band l of coefficient index i (inverse of ShIndex).
int ShBandOf(int index);

// Generic evaluator: writes ShCoefficientCount(bands) values of Y_i(dir) to
// out. Unchecked: dir unit length, 1 <= bands <= kShMaxBands.
void ShEvalGeneric(int bands, const Vec3& dir, float* out);
void ShEvalGeneric(int bands, const DVec3& dir, double* out);

// Fast evaluator from generated polynomials. Unchecked:
// 1 <= bands <= kShMaxFastBands, dir unit length.
void ShEvalFast(int bands, const Vec3& dir, float* out);
void ShEvalFast(int bands, const DVec3& dir, double* out);

// Batched fast evaluator: n directions given as SoA arrays x, y, z; out is
// coefficient-major with stride n: out[i * n + k] = Y_i(dir_k). Best with n a
// multiple of 8 or 16 (the kernel runs 16 directions at a time and handles
// any tail). Unchecked like ShEvalFast; out must not alias the inputs.
void ShEvalFastBatch(int bands, size_t n, const float* x, const float* y, const float* z,
                     float* out);
// Which instruction set the batched kernel dispatched to on this CPU
// ("avx512f", "avx2" or "default"), for reports and benchmarks.
const char* ShEvalFastBatchIsa();

// Validation used by the checked entry points; messages are one line.
Status ShCheckBands(int bands, int maxBands = kShMaxBands);
// Rejects NaN/Inf components and |dir| further than tol from 1.
Status ShCheckDirection(const DVec3& dir, double tol = 1e-4);

// Checked evaluation: validates bands and direction, out must hold
// ShCoefficientCount(bands) values. Uses the fast evaluator when it can.
Status ShEvalChecked(int bands, const DVec3& dir, std::span<double> out);
Status ShEvalChecked(int bands, const Vec3& dir, std::span<float> out);

// One basis function at spherical coordinates (thesis interface; theta from
// +z, phi from +x towards +y). Unchecked: 0 <= l < kShMaxBands, |m| <= l.
double ShBasis(int l, int m, double theta, double phi);
// All functions of `bands` bands at (theta, phi).
void ShEvalSpherical(int bands, double theta, double phi, double* out);

}  // namespace shl
