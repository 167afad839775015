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

// Band 3 in closed form, the same idea one degree up. On the unit sphere
// each band-3 function is a homogeneous cubic (multiply the lower-degree
// terms by x^2 + y^2 + z^2 = 1), i.e. a symmetric 3-tensor T contracted with
// w three times; f(R^T w) is the tensor with every index turned by R,
// T'_ijk = R_ia R_jb R_kc T_abc, and stays harmonic (traceless), so it is
// again a band-3 function whose coefficients can be read off 8 of its 10
// monomials. Our band 3 (Condon-Shortley phase), homogenised:
//   Y_3^0  = a0 (2z^3 - 3x^2 z - 3y^2 z)   Y_3^+-1 = -a1 (4z^2 - x^2 - y^2) {x, y}
//   Y_3^2  = a2 (x^2 - y^2) z              Y_3^-2  = 2 a2 xyz
//   Y_3^3  = -a3 (x^3 - 3xy^2)             Y_3^-3  = -a3 (3x^2 y - y^3)
// with a0 = sqrt(7/16pi), a1 = sqrt(21/32pi), a2 = sqrt(105/16pi),
// a3 = sqrt(35/32pi). About 130 multiplications against ~200 for the Euler
// path, and no square root or division. in may equal out.
template <typename T>
inline __attribute__((always_inline)) void RotateBand3(const Rows3<T>& r, const T* in, T* out) {
  constexpr T a0 = T(0.3731763325901154), a1 = T(0.4570457994644658),
              a2 = T(1.445305721320277), a3 = T(0.5900435899266435);
  constexpr T third = T(1.0 / 3.0), sixth = T(1.0 / 6.0);
  const T* c = in + 12;  // c[m], m = -3..3
  // The monomial coefficients of f, divided by their multiplicities (3 for
  // x^2 y and the like, 6 for xyz), are the tensor entries. Index 0, 1, 2 =
  // x, y, z; t[i][j][k] is filled for every permutation.
  const T xxx = a1 * c[1] - a3 * c[3], yyy = a1 * c[-1] + a3 * c[-3], zzz = 2 * a0 * c[0];
  const T xxy = third * (a1 * c[-1] - 3 * a3 * c[-3]), xyy = third * (a1 * c[1] + 3 * a3 * c[3]);
  const T xxz = third * (a2 * c[2] - 3 * a0 * c[0]), yyz = third * (-a2 * c[2] - 3 * a0 * c[0]);
  const T xzz = third * (-4 * a1 * c[1]), yzz = third * (-4 * a1 * c[-1]);
  const T xyz = sixth * (2 * a2 * c[-2]);
  // Symmetric pairs (bc) in the order xx, xy, xz, yy, yz, zz.
  const T t[3][6] = {{xxx, xxy, xxz, xyy, xyz, xzz},
                     {xxy, xyy, xyz, yyy, yyz, yzz},
                     {xxz, xyz, xzz, yyz, yzz, zzz}};
  // Turn the first index: A[i][(bc)] = R_ia T_a(bc).
  T A[3][6];
  for (int i = 0; i < 3; ++i)
    for (int p = 0; p < 6; ++p) A[i][p] = r.a[i][0] * t[0][p] + r.a[i][1] * t[1][p] + r.a[i][2] * t[2][p];
  // Turn the second: B[(ij)][c] = R_jb A[i][(bc)]; B is symmetric in (ij).
  constexpr int kPair[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
  constexpr int kFirst[6] = {0, 0, 0, 1, 1, 2}, kSecond[6] = {0, 1, 2, 1, 2, 2};
  T B[6][3];
  for (int q = 0; q < 6; ++q) {
    const int i = kFirst[q], j = kSecond[q];
    for (int k = 0; k < 3; ++k)
      B[q][k] = r.a[j][0] * A[i][kPair[0][k]] + r.a[j][1] * A[i][kPair[1][k]] +
                r.a[j][2] * A[i][kPair[2][k]];
  }
  // Turn the third index only where the read-off needs it: T'_(ij)k.
  auto turned = [&](int q, int k) {
    return r.a[k][0] * B[q][0] + r.a[k][1] * B[q][1] + r.a[k][2] * B[q][2];
  };
  // Monomial coefficients of f' = tensor entries times multiplicities.
  const T pXyz = 6 * turned(1, 2), pZzz = turned(5, 2), pXxz = 3 * turned(0, 2),
          pYyz = 3 * turned(3, 2), pXzz = 3 * turned(2, 2), pYzz = 3 * turned(4, 2),
          pXxx = turned(0, 0), pYyy = turned(3, 1);
  constexpr T inv4a1 = T(-0.25) / a1, inv2a2 = T(0.5) / a2, inv2a0 = T(0.5) / a0,
              inva3 = T(1) / a3;
  T* o = out + 12;
  const T c1 = pXzz * inv4a1, cm1 = pYzz * inv4a1;
  o[-3] = (pYyy - a1 * cm1) * inva3;
  o[-2] = pXyz * inv2a2;
  o[-1] = cm1;
  o[0] = pZzz * inv2a0;
  o[1] = c1;
  o[2] = (pXxz - pYyz) * inv2a2;
  o[3] = (a1 * c1 - pXxx) * inva3;
}

}  // namespace

void ShRotation::Build(int bands, const DMat3& r) { BuildFrom(bands, r, true); }

ShRotation ShRotation::ByRecurrence(int bands, const DMat3& r) {
  ShRotation rot;
  rot.BuildFrom(bands, r, false);
  return rot;
}

// Band 1 is R permuted; band 2 comes from the closed form when closedBand2
// (column n = the rotation of the unit coefficient vector e_n), else from
// the recurrence like every higher band. (The band-3 closed form costs more
// than the recurrence when all 49 entries are wanted, so Build does not use
// it; ShRotateDirect does.)
void ShRotation::BuildFrom(int bands, const DMat3& r, bool closedBand2) {
  DCHECK(bands >= 1 && bands <= kShMaxBands);
  bands_ = bands;
  m_.assign(BandOffset(bands), 0.0);
  m_[0] = 1.0;
  if (bands == 1) return;

  // The recurrence works in the basis without the Condon-Shortley phase,
  // whose band-1 functions are proportional to (y, z, x): there band 1 is R
  // itself, permuted. Our basis has Y_l^m(ours) = (-1)^m Y_l^m(without), so
  // each matrix changes by the similarity diag((-1)^m), applied at the end.
  // glm stores columns: r[col][row]; the coefficient map is c' = R c.
  const BandRef r1{&m_[BandOffset(1)], 1};
  const int axis[3] = {1, 2, 0};  // m = -1, 0, 1 -> y, z, x
  for (int m = -1; m <= 1; ++m)
    for (int n = -1; n <= 1; ++n) r1(m, n) = r[axis[n + 1]][axis[m + 1]];
  int firstRecurrence = 2;
  if (closedBand2 && bands > 2) {
    const Rows3<double> rows(r);
    const BandRef r2{&m_[BandOffset(2)], 2};
    for (int n = -2; n <= 2; ++n) {
      double e[9] = {}, col[9];
      e[6 + n] = 1;
      RotateBand2(rows, e, col);
      // Stored without the phase, like the recurrence's bands.
      for (int m = -2; m <= 2; ++m) r2(m, n) = (m + n) & 1 ? -col[6 + m] : col[6 + m];
    }
    firstRecurrence = 3;
  }

  // Ivanic-Ruedenberg recurrence (1996, erratum 1998) for the higher bands.
  for (int l = firstRecurrence; l < bands; ++l) {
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

  for (int l = 1; l < bands; ++l) {
    const BandRef cur{&m_[BandOffset(l)], l};
    for (int m = -l; m <= l; ++m)
      for (int n = -l; n <= l; ++n)
        if ((m + n) & 1) cur(m, n) = -cur(m, n);
  }
}

static Status CheckOrthonormal(const DMat3& r) {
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
  return Status::Ok();
}

static Status CheckRotationMatrix(const DMat3& r) {
  if (Status s = CheckOrthonormal(r); !s) return s;
  if (glm::determinant(r) < 0)
    return MakeError("SH rotation: matrix is a reflection (det < 0; use ShRotation::MakeOrthogonal)");
  return Status::Ok();
}

Expected<ShRotation> ShRotation::Make(int bands, const DMat3& r) {
  if (Status s = ShCheckBands(bands); !s) return s;
  if (Status s = CheckRotationMatrix(r); !s) return s;
  return ShRotation(bands, r);
}

Expected<ShRotation> ShRotation::MakeOrthogonal(int bands, const DMat3& q) {
  if (Status s = ShCheckBands(bands); !s) return s;
  if (Status s = CheckOrthonormal(q); !s) return s;
  if (glm::determinant(q) > 0) return ShRotation(bands, q);
  ShRotation rot(bands, -q);
  for (int l = 1; l < bands; l += 2) {
    double* m = &rot.m_[BandOffset(l)];
    for (int k = 0; k < (2 * l + 1) * (2 * l + 1); ++k) m[k] = -m[k];
  }
  return rot;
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

// Eight vectors at a time: each band's input slices are gathered into
// lanes so the inner loop is one matrix entry times eight lanes.
template <typename T>
static void ApplyManyBands(const std::vector<double>& mats, int bands, size_t count, const T* in,
                           T* out, size_t stride) {
  constexpr size_t kLanes = 8;
  if (stride == 0) stride = size_t(ShCoefficientCount(bands));
  double x[(2 * kShMaxBands - 1) * kLanes];
  for (size_t k0 = 0; k0 < count; k0 += kLanes) {
    const size_t lanes = std::min(kLanes, count - k0);
    const T* src = in + k0 * stride;
    T* dst = out + k0 * stride;
    for (size_t v = 0; v < lanes; ++v) dst[v * stride] = src[v * stride];
    size_t offset = 1;
    for (int l = 1; l < bands; ++l) {
      const int size = 2 * l + 1, base = l * l;
      for (int j = 0; j < size; ++j)
        for (size_t v = 0; v < kLanes; ++v)
          x[j * kLanes + v] = v < lanes ? double(src[v * stride + base + j]) : 0.0;
      const double* m = &mats[offset];
      for (int i = 0; i < size; ++i) {
        double acc[kLanes] = {};
        for (int j = 0; j < size; ++j) {
          const double mij = m[i * size + j];
          for (size_t v = 0; v < kLanes; ++v) acc[v] += mij * x[j * kLanes + v];
        }
        for (size_t v = 0; v < lanes; ++v) dst[v * stride + base + i] = T(acc[v]);
      }
      offset += size_t(size) * size;
    }
  }
}

void ShRotation::ApplyMany(size_t count, const float* in, float* out, size_t stride) const {
  ApplyManyBands(m_, bands_, count, in, out, stride);
}
void ShRotation::ApplyMany(size_t count, const double* in, double* out, size_t stride) const {
  ApplyManyBands(m_, bands_, count, in, out, stride);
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

// Bands 4 and up of a rotation: R = Rz(a) K Rz(b) K^T Rz(c).
template <typename T>
inline __attribute__((always_inline)) void RotateHighBands(int bands, const DMat3& r,
                                                           const T* in, T* out) {
  constexpr int kFirst = 4;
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

// Bands 1 to 3 in closed form straight from R's entries, the rest through
// Euler angles read off R. Band 0 and the closed forms only touch indices
// below 16, which the high bands never read, so in may equal out.
template <typename T>
inline __attribute__((always_inline)) void RotateDirect(int bands, const DMat3& r, const T* in,
                                                        T* out) {
  out[0] = in[0];
  if (bands < 2) return;
  const Rows3<T> rows(r);
  RotateBand1(rows, in, out);
  if (bands < 3) return;
  RotateBand2(rows, in, out);
  if (bands < 4) return;
  RotateBand3(rows, in, out);
  if (bands > 4) RotateHighBands(bands, r, in, out);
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
