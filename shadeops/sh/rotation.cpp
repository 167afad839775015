#include "shadeops/sh/rotation.h"

#include <cmath>
#include <string>

namespace shl {

namespace {

// View of one band matrix, indexed by (m, m') in [-l, l].
struct BandRef {
  double* p;
  int l;
  double& operator()(int m, int n) const { return p[(m + l) * (2 * l + 1) + (n + l)]; }
};

}  // namespace

void ShRotation::Build(int bands, const DMat3& r) {
  DCHECK(bands >= 1 && bands <= kShMaxBands);
  bands_ = bands;
  m_.assign(BandOffset(bands), 0.0);
  m_[0] = 1.0;
  if (bands == 1) return;

  // Band 1 in the basis without the Condon-Shortley phase, whose band-1
  // functions are proportional to (y, z, x): it is R itself, permuted.
  // glm stores columns: r[col][row]; the coefficient map is c' = R c.
  BandRef r1{&m_[BandOffset(1)], 1};
  const int axis[3] = {1, 2, 0};  // m = -1, 0, 1 -> y, z, x
  for (int m = -1; m <= 1; ++m)
    for (int n = -1; n <= 1; ++n) r1(m, n) = r[axis[n + 1]][axis[m + 1]];

  // Ivanic-Ruedenberg recurrence (1996, erratum 1998) for bands 2..bands-1.
  for (int l = 2; l < bands; ++l) {
    const BandRef prev{&m_[BandOffset(l - 1)], l - 1};
    const BandRef cur{&m_[BandOffset(l)], l};
    // P(i, a, b) of the paper: combines band 1 row i with band l-1.
    auto P = [&](int i, int a, int b) {
      if (b == l) return r1(i, 1) * prev(a, l - 1) - r1(i, -1) * prev(a, -l + 1);
      if (b == -l) return r1(i, 1) * prev(a, -l + 1) + r1(i, -1) * prev(a, l - 1);
      return r1(i, 0) * prev(a, b);
    };
    for (int m = -l; m <= l; ++m) {
      const int am = m < 0 ? -m : m;
      for (int n = -l; n <= l; ++n) {
        const double den = (n == l || n == -l) ? 2.0 * l * (2.0 * l - 1) : double(l + n) * (l - n);
        const double u = std::sqrt(double(l + m) * (l - m) / den);
        // v = 0.5 sqrt((1+d_m0)(l+|m|-1)(l+|m|)/den) (1-2 d_m0)
        const double v = m == 0 ? -0.5 * std::sqrt(2.0 * (l - 1) * l / den)
                                : 0.5 * std::sqrt(double(l + am - 1) * (l + am) / den);
        const double w = m == 0 ? 0.0 : -0.5 * std::sqrt(double(l - am - 1) * (l - am) / den);
        double sum = 0;
        if (u != 0) sum += u * P(0, m, n);
        if (v != 0) {
          double V;
          if (m == 0)
            V = P(1, 1, n) + P(-1, -1, n);
          else if (m > 0)
            V = P(1, m - 1, n) * (m == 1 ? std::sqrt(2.0) : 1.0) -
                (m == 1 ? 0.0 : P(-1, -m + 1, n));
          else
            V = (m == -1 ? 0.0 : P(1, m + 1, n)) +
                P(-1, -m - 1, n) * (m == -1 ? std::sqrt(2.0) : 1.0);
          sum += v * V;
        }
        if (w != 0) {
          const double W = m > 0 ? P(1, m + 1, n) + P(-1, -m - 1, n)
                                 : P(1, m - 1, n) - P(-1, -m + 1, n);
          sum += w * W;
        }
        cur(m, n) = sum;
      }
    }
  }

  // Our basis carries the Condon-Shortley phase: Y_l^m(ours) = (-1)^m Y_l^m
  // (without), so each matrix changes by the similarity diag((-1)^m).
  for (int l = 1; l < bands; ++l) {
    const BandRef cur{&m_[BandOffset(l)], l};
    for (int m = -l; m <= l; ++m)
      for (int n = -l; n <= l; ++n)
        if ((m + n) & 1) cur(m, n) = -cur(m, n);
  }
}

Expected<ShRotation> ShRotation::Make(int bands, const DMat3& r) {
  if (Status s = ShCheckBands(bands); !s) return s;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (!std::isfinite(r[i][j])) return MakeError("SH rotation: matrix has non-finite entries");
  const DMat3 rtr = glm::transpose(r) * r;
  double err = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) err = std::max(err, std::abs(rtr[i][j] - (i == j ? 1.0 : 0.0)));
  if (err > 1e-6)
    return MakeError("SH rotation: matrix is not orthonormal (|R^T R - I| = " +
                     std::to_string(err) + ")");
  if (glm::determinant(r) < 0) return MakeError("SH rotation: matrix is a reflection (det < 0)");
  return ShRotation(bands, r);
}

template <typename T>
static void ApplyBands(const std::vector<double>& mats, int bands, const T* in, T* out,
                       int channels) {
  T tmp[(2 * kShMaxBands - 1) * 4];
  out[0 * channels] = in[0 * channels];
  for (int c = 1; c < channels; ++c) out[c] = in[c];
  size_t offset = 1;
  for (int l = 1; l < bands; ++l) {
    const int size = 2 * l + 1, base = l * l;
    const double* m = &mats[offset];
    for (int c0 = 0; c0 < channels; c0 += 4) {
      const int cn = std::min(4, channels - c0);
      for (int j = 0; j < size; ++j)
        for (int c = 0; c < cn; ++c) tmp[j * 4 + c] = in[(base + j) * channels + c0 + c];
      for (int i = 0; i < size; ++i) {
        const double* row = m + i * size;
        for (int c = 0; c < cn; ++c) {
          double sum = 0;
          for (int j = 0; j < size; ++j) sum += row[j] * tmp[j * 4 + c];
          out[(base + i) * channels + c0 + c] = T(sum);
        }
      }
    }
    offset += size_t(size) * size;
  }
}

void ShRotation::Apply(const float* in, float* out, int channels) const {
  ApplyBands(m_, bands_, in, out, channels);
}
void ShRotation::Apply(const double* in, double* out, int channels) const {
  ApplyBands(m_, bands_, in, out, channels);
}

template <typename T>
static void RotateZ(int bands, double angle, const T* in, T* out) {
  // g(phi) = f(phi - angle): for each m > 0 the (cos m phi, sin m phi) pair
  // turns by m * angle. The Condon-Shortley sign is shared by +m and -m.
  out[0] = in[0];
  for (int l = 1; l < bands; ++l) out[l * (l + 1)] = in[l * (l + 1)];
  double c1 = std::cos(angle), s1 = std::sin(angle);
  double c = c1, s = s1;  // cos(m angle), sin(m angle) by recurrence
  for (int m = 1; m < bands; ++m) {
    for (int l = m; l < bands; ++l) {
      const int center = l * (l + 1);
      const T a = in[center + m], b = in[center - m];
      out[center + m] = T(a * c - b * s);
      out[center - m] = T(a * s + b * c);
    }
    const double cn = c * c1 - s * s1;
    s = s * c1 + c * s1;
    c = cn;
  }
}

void ShRotateZ(int bands, double angle, const float* in, float* out) {
  RotateZ(bands, angle, in, out);
}
void ShRotateZ(int bands, double angle, const double* in, double* out) {
  RotateZ(bands, angle, in, out);
}

Status ShRotate(int bands, const DMat3& r, std::span<const float> in, std::span<float> out) {
  auto rot = ShRotation::Make(bands, r);
  if (!rot) return rot.status();
  const size_t n = size_t(ShCoefficientCount(bands));
  if (in.size() < n || out.size() < n)
    return MakeError("SH rotation: " + std::to_string(bands) + " bands need " +
                     std::to_string(n) + " coefficients in and out");
  rot->Apply(in.data(), out.data());
  return Status::Ok();
}

}  // namespace shl
