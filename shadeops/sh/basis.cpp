#include "shadeops/sh/basis.h"

#include <array>
#include <cmath>
#include <string>

#include "shadeops/sh/basis_poly.h"

namespace shl {

namespace {

// Recurrence constants of the normalised Legendre functions
// Q_l^m = K(l,m) P_l^m(z) / sin^m(theta) (times sqrt2 for m > 0):
//   Q_m^m     = -sqrt((2m+1)/(2m)) Q_{m-1}^{m-1}   (Condon-Shortley sign)
//   Q_l^m     = a_lm z Q_{l-1}^m - b_lm Q_{l-2}^m
// with a_lm = sqrt((4l^2-1)/(l^2-m^2)), b_lm = sqrt(((l-1)^2-m^2)(2l+1)/((2l-3)(l^2-m^2))).
// They stay O(1) for every band, unlike factorials, so nothing overflows.
struct RecurrenceTables {
  std::array<double, kShMaxBands> diag{};                 // Q_m^m (sqrt2 folded in for m>0)
  std::array<double, kShMaxBands * kShMaxBands> a{}, b{};  // [l * kShMaxBands + m]

  RecurrenceTables() {
    double q = std::sqrt(1.0 / (4 * kPi));
    for (int m = 0; m < kShMaxBands; ++m) {
      if (m > 0) q *= -std::sqrt((2.0 * m + 1) / (2.0 * m));
      diag[m] = m > 0 ? q * std::sqrt(2.0) : q;
      for (int l = m + 1; l < kShMaxBands; ++l) {
        const double l2 = double(l) * l, m2 = double(m) * m;
        a[l * kShMaxBands + m] = std::sqrt((4 * l2 - 1) / (l2 - m2));
        b[l * kShMaxBands + m] =
            l == m + 1 ? 0.0
                       : std::sqrt(((l - 1.0) * (l - 1.0) - m2) * (2.0 * l + 1) /
                                   ((2.0 * l - 3) * (l2 - m2)));
      }
    }
  }
};

const RecurrenceTables& Tables() {
  static const RecurrenceTables tables;
  return tables;
}

template <typename T>
void EvalGeneric(int bands, T x, T y, T z, const T* diag, const T* a, const T* b, T* out) {
  T c = 1, s = 0;  // Re, Im of (x + i y)^m
  for (int m = 0; m < bands; ++m) {
    T qPrev = 0, q = diag[m];
    for (int l = m; l < bands; ++l) {
      if (l > m) {
        const T next = a[l * kShMaxBands + m] * z * q - b[l * kShMaxBands + m] * qPrev;
        qPrev = q;
        q = next;
      }
      const int center = l * (l + 1);
      if (m == 0) {
        out[center] = q;
      } else {
        out[center + m] = q * c;
        out[center - m] = q * s;
      }
    }
    const T cNext = x * c - y * s;
    s = x * s + y * c;
    c = cNext;
  }
}

template <typename T>
void EvalFast(int bands, T x, T y, T z, T* out) {
  switch (bands) {
    case 1: detail::ShPoly1<T>(x, y, z, out); break;
    case 2: detail::ShPoly2<T>(x, y, z, out); break;
    case 3: detail::ShPoly3<T>(x, y, z, out); break;
    case 4: detail::ShPoly4<T>(x, y, z, out); break;
    case 5: detail::ShPoly5<T>(x, y, z, out); break;
    case 6: detail::ShPoly6<T>(x, y, z, out); break;
    case 7: detail::ShPoly7<T>(x, y, z, out); break;
    case 8: detail::ShPoly8<T>(x, y, z, out); break;
    default: DCHECK(false);
  }
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

int ShBandOf(int index) {
  int l = int(std::sqrt(double(index)));
  while (l * l > index) --l;
  while ((l + 1) * (l + 1) <= index) ++l;
  return l;
}

// The scalar float entry points compute in double and round once at the
// end: on x86-64 scalar double arithmetic costs the same as float, and the
// result is then correctly rounded to within an ulp (a float recurrence
// accumulates ~l ulp by band l).
void ShEvalGeneric(int bands, const Vec3& d, float* out) {
  DCHECK(bands >= 1 && bands <= kShMaxBands);
  const RecurrenceTables& t = Tables();
  double tmp[kShMaxBands * kShMaxBands];
  EvalGeneric<double>(bands, d.x, d.y, d.z, t.diag.data(), t.a.data(), t.b.data(), tmp);
  for (int i = 0; i < bands * bands; ++i) out[i] = float(tmp[i]);
}

void ShEvalGeneric(int bands, const DVec3& d, double* out) {
  DCHECK(bands >= 1 && bands <= kShMaxBands);
  const RecurrenceTables& t = Tables();
  EvalGeneric<double>(bands, d.x, d.y, d.z, t.diag.data(), t.a.data(), t.b.data(), out);
}

void ShEvalFast(int bands, const Vec3& d, float* out) {
  // Up to 16 coefficients float arithmetic stays within 3e-7 of double; the
  // longer recurrences of higher bands run in double and round once.
  if (bands <= 4) return EvalFast<float>(bands, d.x, d.y, d.z, out);
  double tmp[kShMaxFastBands * kShMaxFastBands];
  EvalFast<double>(bands, d.x, d.y, d.z, tmp);
  for (int i = 0; i < bands * bands; ++i) out[i] = float(tmp[i]);
}
void ShEvalFast(int bands, const DVec3& d, double* out) {
  EvalFast<double>(bands, d.x, d.y, d.z, out);
}

Status ShCheckBands(int bands, int maxBands) {
  if (bands < 1 || bands > maxBands)
    return MakeError("SH band count " + std::to_string(bands) + " out of range 1.." +
                     std::to_string(maxBands));
  return Status::Ok();
}

Status ShCheckDirection(const DVec3& d, double tol) {
  if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z))
    return MakeError("SH direction (" + Num(d.x) + ", " + Num(d.y) + ", " + Num(d.z) +
                     ") is not finite");
  const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  if (std::abs(len - 1.0) > tol)
    return MakeError("SH direction (" + Num(d.x) + ", " + Num(d.y) + ", " + Num(d.z) +
                     ") is not unit length (|d| = " + Num(len) + ")");
  return Status::Ok();
}

template <typename V, typename T>
static Status EvalChecked(int bands, const V& dir, std::span<T> out, double tol) {
  if (Status s = ShCheckBands(bands); !s) return s;
  if (Status s = ShCheckDirection(DVec3(dir), tol); !s) return s;
  if (out.size() < size_t(ShCoefficientCount(bands)))
    return MakeError("SH output holds " + std::to_string(out.size()) + " values, " +
                     std::to_string(bands) + " bands need " +
                     std::to_string(ShCoefficientCount(bands)));
  if (bands <= kShMaxFastBands)
    ShEvalFast(bands, dir, out.data());
  else
    ShEvalGeneric(bands, dir, out.data());
  return Status::Ok();
}

Status ShEvalChecked(int bands, const DVec3& dir, std::span<double> out) {
  return EvalChecked(bands, dir, out, 1e-4);
}
Status ShEvalChecked(int bands, const Vec3& dir, std::span<float> out) {
  return EvalChecked(bands, dir, out, 1e-3);  // float inputs carry ~1e-7 rounding
}

void ShEvalSpherical(int bands, double theta, double phi, double* out) {
  ShEvalGeneric(bands, DirectionFromSpherical(theta, phi), out);
}

double ShBasis(int l, int m, double theta, double phi) {
  DCHECK(l >= 0 && l < kShMaxBands && m >= -l && m <= l);
  // Only the m column is needed: run the recurrence for |m| alone.
  const RecurrenceTables& t = Tables();
  const int am = m < 0 ? -m : m;
  const double z = std::cos(theta), st = std::sin(theta);
  double qPrev = 0, q = t.diag[am];
  for (int ll = am + 1; ll <= l; ++ll) {
    const double next = t.a[ll * kShMaxBands + am] * z * q - t.b[ll * kShMaxBands + am] * qPrev;
    qPrev = q;
    q = next;
  }
  const double sm = std::pow(st, am);
  if (m > 0) return q * sm * std::cos(am * phi);
  if (m < 0) return q * sm * std::sin(am * phi);
  return q;
}

}  // namespace shl
