#include "shadeops/sh/irradiance.h"

#include <cmath>

#include "shadeops/sh/basis.h"

namespace shl {

double ShIrradianceFactor(int l) {
  if (l == 0) return kPi;
  if (l == 1) return 2 * kPi / 3;
  if (l < 0 || l % 2 == 1) return 0;
  // Eq. 28 times sqrt(4pi/(2l+1)): 2pi (-1)^(l/2-1) / ((l+2)(l-1)) * l!/(2^l (l/2)!^2).
  // The bracket is C(l, l/2)/2^l = prod_{k=1}^{l/2} (2k-1)/(2k): a product of
  // numbers below one, so it neither overflows nor loses digits for large l.
  double central = 1;
  for (int k = 1; k <= l / 2; ++k) central *= (2.0 * k - 1) / (2.0 * k);
  const double sign = (l / 2 - 1) % 2 == 0 ? 1.0 : -1.0;
  return 2 * kPi * sign / ((l + 2.0) * (l - 1.0)) * central;
}

double ShClampedCosineCoefficient(int l) {
  if (l < 0) return 0;
  return std::sqrt((2.0 * l + 1) / (4 * kPi)) * ShIrradianceFactor(l);
}

template <typename T>
static void Convolve(int bands, const T* in, T* out, int channels) {
  for (int l = 0; l < bands; ++l) {
    const T a = T(ShIrradianceFactor(l));
    for (int i = l * l; i < (l + 1) * (l + 1); ++i)
      for (int c = 0; c < channels; ++c) out[i * channels + c] = a * in[i * channels + c];
  }
}

void ShConvolveIrradiance(int bands, const float* in, float* out, int channels) {
  Convolve(bands, in, out, channels);
}
void ShConvolveIrradiance(int bands, const double* in, double* out, int channels) {
  Convolve(bands, in, out, channels);
}

DMat4 ShIrradianceMatrix(const double L[9]) {
  // Our band 0..2 functions (Condon-Shortley signs):
  //   Y00 = k0, Y1-1 = -k1 y, Y10 = k1 z, Y11 = -k1 x,
  //   Y2-2 = k2 xy, Y2-1 = -k2 yz, Y20 = k3 (3z^2 - 1), Y21 = -k2 xz, Y22 = k4 (x^2 - y^2)
  // E(n) = sum Ahat_l L_lm Y_lm(n) rewritten as v^T M v with v = (x, y, z, 1);
  // off-diagonal terms are split evenly between M[i][j] and M[j][i].
  const double k0 = 0.5 / std::sqrt(kPi), k1 = std::sqrt(3 / (4 * kPi)),
               k2 = std::sqrt(15 / (4 * kPi)), k3 = std::sqrt(5 / (16 * kPi)),
               k4 = std::sqrt(15 / (16 * kPi));
  const double a0 = kPi, a1 = 2 * kPi / 3, a2 = kPi / 4;
  DMat4 m(0.0);
  auto set = [&](int i, int j, double v) {
    m[i][j] = v;
    m[j][i] = v;
  };
  set(0, 0, a2 * k4 * L[8]);
  set(1, 1, -a2 * k4 * L[8]);
  set(2, 2, 3 * a2 * k3 * L[6]);
  set(3, 3, a0 * k0 * L[0] - a2 * k3 * L[6]);
  set(0, 1, 0.5 * a2 * k2 * L[4]);
  set(0, 2, -0.5 * a2 * k2 * L[7]);
  set(1, 2, -0.5 * a2 * k2 * L[5]);
  set(0, 3, -0.5 * a1 * k1 * L[3]);
  set(1, 3, -0.5 * a1 * k1 * L[1]);
  set(2, 3, 0.5 * a1 * k1 * L[2]);
  return m;
}

Mat4 ShIrradianceMatrix(const float L[9]) {
  double d[9];
  for (int i = 0; i < 9; ++i) d[i] = L[i];
  return Mat4(ShIrradianceMatrix(d));
}

ShIrradianceMatricesRgb ShIrradianceMatrices(const Vec3 lighting[9]) {
  float r[9], g[9], b[9];
  for (int i = 0; i < 9; ++i) {
    r[i] = lighting[i].x;
    g[i] = lighting[i].y;
    b[i] = lighting[i].z;
  }
  return {ShIrradianceMatrix(r), ShIrradianceMatrix(g), ShIrradianceMatrix(b)};
}

}  // namespace shl
