// Convolution with the clamped cosine and irradiance (Ramamoorthi chapter,
// eq. 24-31), for the real basis of basis.h.
//
// ShClampedCosineCoefficient(l) is A_l of eq. 28: the Y_l^0 coefficient of
// max(cos theta, 0). ShIrradianceFactor(l) is Ahat_l = sqrt(4pi/(2l+1)) A_l
// (pi, 2pi/3, pi/4, 0, -pi/24, 0, pi/64, ...; eq. 29), so irradiance
// coefficients are E_lm = Ahat_l L_lm (eq. 24, ShConvolveIrradiance).
// ShIrradianceMatrix builds the symmetric 4x4 M of eq. 31 so that
// E(n) = (n,1)^T M (n,1) for 9 lighting coefficients. Its constants are
// derived for OUR signs (Condon-Shortley), not copied from the chapter, whose
// published matrix assumes a basis without that phase.
#pragma once

#include "util/math.h"

namespace shl {

double ShClampedCosineCoefficient(int l);  // A_l (eq. 28), any l >= 0
double ShIrradianceFactor(int l);          // Ahat_l = sqrt(4pi/(2l+1)) A_l

// E_lm = Ahat_l L_lm for every coefficient of `bands` bands (channels
// interleaved); in may equal out.
void ShConvolveIrradiance(int bands, const float* lighting, float* irradiance, int channels = 1);
void ShConvolveIrradiance(int bands, const double* lighting, double* irradiance,
                          int channels = 1);

// M of eq. 31 from 9 lighting coefficients L_lm (one channel).
Mat4 ShIrradianceMatrix(const float lighting[9]);
DMat4 ShIrradianceMatrix(const double lighting[9]);
// For RGB lighting given as 9 Vec3.
struct ShIrradianceMatricesRgb {
  Mat4 r, g, b;
};
ShIrradianceMatricesRgb ShIrradianceMatrices(const Vec3 lighting[9]);

// E(n) = (n,1)^T M (n,1); n need not be normalised by the caller's choice
// but the result is the irradiance only for unit n.
inline float ShIrradiance(const Mat4& m, const Vec3& n) {
  const Vec4 v(n, 1.f);
  return glm::dot(v, m * v);
}
inline Vec3 ShIrradiance(const ShIrradianceMatricesRgb& m, const Vec3& n) {
  return {ShIrradiance(m.r, n), ShIrradiance(m.g, n), ShIrradiance(m.b, n)};
}

}  // namespace shl
