// Rotation of SH coefficient vectors (real basis of basis.h, any band count).
//
// ShRotation holds one (2l+1)x(2l+1) matrix per band, built from a 3x3
// rotation matrix by the Ivanic-Ruedenberg recurrence (J. Phys. Chem. 1996,
// with the 1998 erratum), adapted to the Condon-Shortley signs of our basis.
// It works on the matrix directly, never through Euler angles, so it is exact
// to rounding for every rotation including those near the poles. Meaning: if
// c are the coefficients of f, Apply gives those of g(w) = f(R^T w), i.e. f
// rotated by R (R maps vectors: w' = R w, glm column-vector convention).
// Bands 1 and 2 come in closed form straight from R's entries (band 1 is a
// signed permutation of R; a band-2 function is a traceless quadratic form
// w^T C w, and rotating it is C -> R C R^T); higher bands by the recurrence.
// ShRotateZ is the fast path for rotations about +z by an angle (same
// meaning, R = Rz(angle)): 2x2 mixes per m, O(bands^2).
// ShRotateDirect rotates without building band matrices, for one-off
// rotations: bands 1 to 3 in closed form (band 3 turns a symmetric traceless
// 3-tensor the way band 2 turns C), so 4, 9 and 16 coefficients are exact to
// rounding for every rotation; bands 4 and up through
// R = Rz(a) K Rz(b) K^T Rz(c) with K the fixed rotation taking +z to +y (its
// band matrices are built once by the recurrence), and the sines and cosines
// of a, b, c read straight off R's entries (no trigonometry). Near the poles
// (sin b < 1e-8) a and c merge into one z rotation, so those bands stay
// accurate to ~1e-8 there, unlike Euler-angle code that goes through acos(R_zz).
#pragma once

#include <span>
#include <vector>

#include "shadeops/sh/basis.h"
#include "util/error.h"
#include "util/math.h"

namespace shl {

class ShRotation {
 public:
  ShRotation() = default;
  // Unchecked build: 1 <= bands <= kShMaxBands, r orthonormal with det +1.
  ShRotation(int bands, const DMat3& r) { Build(bands, r); }
  void Build(int bands, const DMat3& r);
  // Checked: rejects bad band counts and matrices that are not rotations
  // (non-finite, not orthonormal to 1e-6, or reflections).
  static Expected<ShRotation> Make(int bands, const DMat3& r);
  // Checked, for orthogonal matrices of either handedness. A reflection Q
  // (det -1, e.g. RenderMan's left-handed camera seen from a right-handed
  // world) is the rotation -Q followed by the parity Y_lm(-w) =
  // (-1)^l Y_lm(w), folded into the odd bands' matrices. Same meaning:
  // the coefficients of g(w) = f(Q^T w).
  static Expected<ShRotation> MakeOrthogonal(int bands, const DMat3& q);
  // Reference build: every band from 2 up by the recurrence (Build uses the
  // closed form for band 2). Same matrices to rounding; for tests.
  static ShRotation ByRecurrence(int bands, const DMat3& r);

  int bands() const { return bands_; }
  // in and out hold ShCoefficientCount(bands()) values (channels interleaved
  // if channels > 1); in may equal out.
  void Apply(const float* in, float* out, int channels = 1) const;
  void Apply(const double* in, double* out, int channels = 1) const;
  // Rotates count coefficient vectors with this one rotation (e.g. every
  // point of a cloud into another frame). Vector k starts at in + k * stride
  // (stride 0 = packed, ShCoefficientCount(bands())); values between vectors
  // are not touched. Eight vectors go through each band matrix together, so
  // it vectorises; in may equal out.
  void ApplyMany(size_t count, const float* in, float* out, size_t stride = 0) const;
  void ApplyMany(size_t count, const double* in, double* out, size_t stride = 0) const;
  // Band l's matrix, row-major (2l+1)^2, rows/cols indexed by m + l.
  const double* Band(int l) const { return &m_[BandOffset(l)]; }

 private:
  static size_t BandOffset(int l) { return size_t(l) * (4 * size_t(l) * l - 1) / 3; }
  void BuildFrom(int bands, const DMat3& r, bool closedBand2);
  int bands_ = 0;
  std::vector<double> m_;  // all band matrices, band l at BandOffset(l)
};

// Rotation about +z by `angle` radians (counter-clockwise seen from +z).
void ShRotateZ(int bands, double angle, const float* in, float* out);
void ShRotateZ(int bands, double angle, const double* in, double* out);

// Unchecked like ShRotation::Build; in may equal out.
void ShRotateDirect(int bands, const DMat3& r, const float* in, float* out);
void ShRotateDirect(int bands, const DMat3& r, const double* in, double* out);

// Checked convenience: validates bands, r and sizes, then ShRotateDirect.
Status ShRotate(int bands, const DMat3& r, std::span<const float> in, std::span<float> out);

}  // namespace shl
