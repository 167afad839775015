#include "shadeops/sh/rotation.h"

#include <cmath>
#include <cstdint>
#include <string>

namespace shl {

namespace {

// View of one band matrix, indexed by (m, m') in [-l, l].
struct BandRef {
  double* p;
  int l;
  double& operator()(int m, int n) const { return p[(m + l) * (2 * l + 1) + (n + l)]; }
};

// R's entries row-major in the working precision: a[row][col].
template <typename T>
struct Rows3 {
  T a[3][3];
  explicit Rows3(const DMat3& r) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a[i][j] = T(r[j][i]);  // glm: r[col][row]
  }
};

// Band 1 in closed form. Our band-1 functions are k (-y, z, -x) for
// m = -1, 0, 1, so sum_m c_m Y_1^m(w) = k v.w with v = (-c_1, -c_-1, c_0);
// f(R^T w) = k (R v).w, so the rotated v is R v. in may equal out.
template <typename T>
inline __attribute__((always_inline)) void RotateBand1(const Rows3<T>& r, const T* in, T* out) {
  const T v[3] = {-in[3], -in[1], in[2]};
  T w[3];
  for (int i = 0; i < 3; ++i) w[i] = r.a[i][0] * v[0] + r.a[i][1] * v[1] + r.a[i][2] * v[2];
  out[1] = -w[1];
  out[2] = w[2];
  out[3] = -w[0];
}

// Band 2 in closed form. Each band-2 function is a traceless quadratic form,
// Y_2^m(w) = k w^T Q_m w with k = sqrt(15 / (16 pi)) and, for m = -2..2,
// Q = E_xy, -E_yz, diag(-1, -1, 2) / sqrt(3), -E_xz, diag(1, -1, 0)
// (E_ij: ones at (i, j) and (j, i)). The coefficients c describe the form
// C = sum_m c_m Q_m; f(R^T w) is the form R C R^T; and because
// integral (w^T A w)(w^T B w) dw = 8 pi / 15 tr(A B) for traceless A, B, the
// rotated coefficients are c'_m = tr(Q_m R C R^T) / 2. in may equal out.
template <typename T>
inline __attribute__((always_inline)) void RotateBand2(const Rows3<T>& r, const T* in, T* out) {
  constexpr T kInvSqrt3 = T(0.57735026918962576451);
  constexpr T kHalfSqrt3 = T(0.86602540378443864676);
  const T* c = in + 6;  // c[m], m = -2..2
  const T d = c[0] * kInvSqrt3;
  const T cm[3][3] = {{c[2] - d, c[-2], -c[1]},
                      {c[-2], -c[2] - d, -c[-1]},
                      {-c[1], -c[-1], 2 * d}};
  // A = R C, then the upper half of A R^T.
  T a[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      a[i][j] = r.a[i][0] * cm[0][j] + r.a[i][1] * cm[1][j] + r.a[i][2] * cm[2][j];
  auto rc = [&](int i, int j) {
    return a[i][0] * r.a[j][0] + a[i][1] * r.a[j][1] + a[i][2] * r.a[j][2];
  };
  const T xx = rc(0, 0), yy = rc(1, 1), zz = rc(2, 2), xy = rc(0, 1), yz = rc(1, 2),
          xz = rc(0, 2);
  T* o = out + 6;
  o[-2] = xy;
  o[-1] = -yz;
  o[0] = kHalfSqrt3 * zz;  // (2 zz - xx - yy) / (2 sqrt 3), trace 0
  o[1] = -xz;
  o[2] = T(0.5) * (xx - yy);
}

}  // namespace

void ShRotation::Build(int bands, const DMat3& r) { BuildFrom(bands, r, 3); }

ShRotation ShRotation::ByRecurrence(int bands, const DMat3& r) {
  ShRotation rot;
  rot.BuildFrom(bands, r, 2);
  return rot;
}

// Bands below firstRecurrence (at most 3) come from the closed forms: band
// l's column n is the closed-form rotation of the unit coefficient vector
// e_n. The rest come from the Ivanic-Ruedenberg recurrence.
void ShRotation::BuildFrom(int bands, const DMat3& r, int firstRecurrence) {
  DCHECK(bands >= 1 && bands <= kShMaxBands);
  DCHECK(firstRecurrence == 2 || firstRecurrence == 3);
  bands_ = bands;
  m_.assign(BandOffset(bands), 0.0);
  m_[0] = 1.0;
  if (bands == 1) return;

  const Rows3<double> rows(r);
  const int closed = std::min(bands, firstRecurrence);
  for (int n = 1; n < closed * closed; ++n) {
    double e[9] = {}, col[9];
    e[n] = 1;
    RotateBand1(rows, e, col);
    if (closed > 2) RotateBand2(rows, e, col);
    const int l = ShBandOf(n), i = n - l * l, s = 2 * l + 1;
    for (int k = 0; k < s; ++k) m_[BandOffset(l) + k * s + i] = col[l * l + k];
  }
  // The recurrence works in the basis without the Condon-Shortley phase
  // (band 1 is then R itself, permuted); Y_l^m(ours) = (-1)^m Y_l^m(without),
  // so each matrix changes by the similarity diag((-1)^m). Undo it on the
  // closed-form bands here, redo it on every band at the end.
  FlipCondonShortley(1, closed);
  const BandRef r1{&m_[BandOffset(1)], 1};

  // Ivanic-Ruedenberg recurrence (1996, erratum 1998) for the higher bands.
  for (int l = closed; l < bands; ++l) {
    const BandRef prev{&m_[BandOffset(l - 1)], l - 1};
    const BandRef cur{&m_[BandOffset(l)], l};
    // P(i, a, b) of the paper: combines band 1 row i with band l-1.
    auto P = [&](int i, int a, int b) {
      if (b == l) return r1(i, 1) * prev(a, l - 1) - r1(i, -1) * prev(a, -l + 1);
      if (b == -l) return r1(i, 1) * prev(a, -l + 1) + r1(i, -1) * prev(a, l - 1);
      return r1(i, 0) * prev(a, b);
    };
    // u, v, w of the paper factor into a part depending on m and 1/sqrt(den(n)),
    // so a band needs O(l) square roots instead of O(l^2).
    double invDen[2 * kShMaxBands + 1];
    for (int n = -l; n <= l; ++n)
      invDen[n + l] = 1 / std::sqrt((n == l || n == -l) ? 2.0 * l * (2.0 * l - 1)
                                                        : double(l + n) * (l - n));
    for (int m = -l; m <= l; ++m) {
      const int am = m < 0 ? -m : m;
      const double uNum = std::sqrt(double(l + m) * (l - m));
      // v = 0.5 sqrt((1+d_m0)(l+|m|-1)(l+|m|)/den) (1-2 d_m0)
      const double vNum = m == 0 ? -0.5 * std::sqrt(2.0 * (l - 1) * l)
                                 : 0.5 * std::sqrt(double(l + am - 1) * (l + am));
      const double wNum = m == 0 ? 0.0 : -0.5 * std::sqrt(double(l - am - 1) * (l - am));
      for (int n = -l; n <= l; ++n) {
        const double u = uNum * invDen[n + l], v = vNum * invDen[n + l], w = wNum * invDen[n + l];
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

  FlipCondonShortley(1, bands);
}

void ShRotation::FlipCondonShortley(int firstBand, int endBand) {
  for (int l = firstBand; l < endBand; ++l) {
    const BandRef cur{&m_[BandOffset(l)], l};
    for (int m = -l; m <= l; ++m)
      for (int n = -l; n <= l; ++n)
        if ((m + n) & 1) cur(m, n) = -cur(m, n);
  }
}

static Status CheckRotationMatrix(const DMat3& r) {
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
  return Status::Ok();
}

Expected<ShRotation> ShRotation::Make(int bands, const DMat3& r) {
  if (Status s = ShCheckBands(bands); !s) return s;
  if (Status s = CheckRotationMatrix(r); !s) return s;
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

// Rotation about z given cos and sin of the angle, of bands firstBand and up
// (the others are left alone).
template <typename T>
static inline __attribute__((always_inline)) void RotateZCs(int firstBand, int bands,
                                                            double c1d, double s1d,
                                                            const T* in, T* out) {
  const T c1 = T(c1d), s1 = T(s1d);
  // g(phi) = f(phi - angle): for each m > 0 the (cos m phi, sin m phi) pair
  // turns by m * angle. The Condon-Shortley sign is shared by +m and -m.
  for (int l = firstBand; l < bands; ++l) out[l * (l + 1)] = in[l * (l + 1)];
  T c = c1, s = s1;  // cos(m angle), sin(m angle) by recurrence
  for (int m = 1; m < bands; ++m) {
    for (int l = std::max(m, firstBand); l < bands; ++l) {
      const int center = l * (l + 1);
      const T a = in[center + m], b = in[center - m];
      out[center + m] = a * c - b * s;
      out[center - m] = a * s + b * c;
    }
    const T cn = c * c1 - s * s1;
    s = s * c1 + c * s1;
    c = cn;
  }
}

void ShRotateZ(int bands, double angle, const float* in, float* out) {
  RotateZCs(0, bands, std::cos(angle), std::sin(angle), in, out);
}
void ShRotateZ(int bands, double angle, const double* in, double* out) {
  RotateZCs(0, bands, std::cos(angle), std::sin(angle), in, out);
}

namespace {

// Band matrices of K = Rx(-90 deg), which maps +z to +y, and of K^T, for
// every band, in compressed rows: about half their entries are exactly zero,
// and row-wise storage lets each output accumulate in a register.
struct SparseBands {
  struct Band {
    std::vector<int> rowStart;  // 2l+2 entries
    std::vector<int> cols;
    std::vector<float> valuesF;
    std::vector<double> values;
  };
  std::vector<Band> bands;
};

struct QuarterTurnTables {
  SparseBands k, kt;
  QuarterTurnTables() {
    const ShRotation rot(kShMaxBands, DMat3(1, 0, 0, 0, 0, -1, 0, 1, 0));
    k.bands.resize(kShMaxBands);
    kt.bands.resize(kShMaxBands);
    for (int l = 0; l < kShMaxBands; ++l) {
      const int s = 2 * l + 1;
      for (int t = 0; t < 2; ++t) {
        SparseBands::Band& band = (t == 0 ? k : kt).bands[l];
        for (int i = 0; i < s; ++i) {
          band.rowStart.push_back(int(band.cols.size()));
          for (int j = 0; j < s; ++j) {
            const double v = t == 0 ? rot.Band(l)[i * s + j] : rot.Band(l)[j * s + i];
            if (std::abs(v) <= 1e-14) continue;
            band.cols.push_back(j);
            band.values.push_back(v);
            band.valuesF.push_back(float(v));
          }
        }
        band.rowStart.push_back(int(band.cols.size()));
      }
    }
  }
};

const QuarterTurnTables& QuarterTurn() {
  static const QuarterTurnTables k;
  return k;
}

// out = M in for bands firstBand >= 1 and up of a sparse band set M; in != out.
template <typename T>
inline __attribute__((always_inline)) void ApplySparse(const SparseBands& m, int firstBand,
                                                       int bands, const T* in, T* out) {
  for (int l = firstBand; l < bands; ++l) {
    const SparseBands::Band& band = m.bands[l];
    const T* x = in + l * l;
    T* y = out + l * l;
    const int* cols = band.cols.data();
    const T* vals;
    if constexpr (sizeof(T) == sizeof(float))
      vals = band.valuesF.data();
    else
      vals = band.values.data();
    for (int i = 0; i < 2 * l + 1; ++i) {
      T sum = 0;
      for (int e = band.rowStart[i]; e < band.rowStart[i + 1]; ++e) sum += vals[e] * x[cols[e]];
      y[i] = sum;
    }
  }
}

// Bands 3 and up of a rotation: R = Rz(a) K Rz(b) K^T Rz(c).
template <typename T>
inline __attribute__((always_inline)) void RotateHighBands(int bands, const DMat3& r,
                                                           const T* in, T* out) {
  constexpr int kFirst = 3;
  // R = Rz(a) Ry(b) Rz(c): R13 = ca sb, R23 = sa sb, R31 = -sb cc,
  // R32 = sb sc, R33 = cb (row, col; glm indexes r[col][row]).
  const double r13 = r[2][0], r23 = r[2][1], r31 = r[0][2], r32 = r[1][2], r33 = r[2][2];
  const double sb = std::sqrt(r13 * r13 + r23 * r23);
  double ca, sa, cc, sc, cb = r33;
  if (sb > 1e-8) {
    const double inv = 1 / sb;
    ca = r13 * inv;
    sa = r23 * inv;
    cc = -r31 * inv;
    sc = r32 * inv;
  } else {
    // b = 0: R = Rz(a + c); b = pi: R = Rz(a) Ry(pi) Rz(c) with R11 = -cos(a - c).
    // Put everything in a (c = 0).
    cc = 1;
    sc = 0;
    const double sign = r33 > 0 ? 1.0 : -1.0;
    ca = sign * r[0][0];
    sa = sign * r[0][1];
    const double n = std::sqrt(ca * ca + sa * sa);
    ca /= n;
    sa /= n;
    cb = sign;
  }
  const QuarterTurnTables& k = QuarterTurn();
  T a[kShMaxBands * kShMaxBands], b[kShMaxBands * kShMaxBands];
  RotateZCs(kFirst, bands, cc, sc, in, a);
  ApplySparse(k.kt, kFirst, bands, a, b);
  RotateZCs(kFirst, bands, cb, sb > 1e-8 ? sb : 0.0, b, a);
  ApplySparse(k.k, kFirst, bands, a, out);
  RotateZCs(kFirst, bands, ca, sa, out, out);
}

// Bands 1 and 2 in closed form straight from R's entries, the rest through
// Euler angles read off R. Band 0 and the closed forms only touch indices
// below 9, which the high bands never read, so in may equal out.
template <typename T>
inline __attribute__((always_inline)) void RotateDirect(int bands, const DMat3& r, const T* in,
                                                        T* out) {
  out[0] = in[0];
  if (bands < 2) return;
  const Rows3<T> rows(r);
  RotateBand1(rows, in, out);
  if (bands < 3) return;
  RotateBand2(rows, in, out);
  if (bands > 3) RotateHighBands(bands, r, in, out);
}

}  // namespace

// Constant band counts let the compiler unroll the small cases.
template <typename T>
void RotateDirectDispatch(int bands, const DMat3& r, const T* in, T* out) {
  switch (bands) {
    case 2: return RotateDirect(2, r, in, out);
    case 3: return RotateDirect(3, r, in, out);
    case 4: return RotateDirect(4, r, in, out);
    default: return RotateDirect(bands, r, in, out);
  }
}

void ShRotateDirect(int bands, const DMat3& r, const float* in, float* out) {
  RotateDirectDispatch(bands, r, in, out);
}
void ShRotateDirect(int bands, const DMat3& r, const double* in, double* out) {
  RotateDirectDispatch(bands, r, in, out);
}

Status ShRotate(int bands, const DMat3& r, std::span<const float> in, std::span<float> out) {
  if (Status s = ShCheckBands(bands); !s) return s;
  if (Status s = CheckRotationMatrix(r); !s) return s;
  const size_t n = size_t(ShCoefficientCount(bands));
  if (in.size() < n || out.size() < n)
    return MakeError("SH rotation: " + std::to_string(bands) + " bands need " +
                     std::to_string(n) + " coefficients in and out");
  ShRotateDirect(bands, r, in.data(), out.data());
  return Status::Ok();
}

}  // namespace shl
