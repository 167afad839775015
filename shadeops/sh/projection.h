// Projection onto the SH basis and back (thesis eq. 2.11-2.13, 3.20).
//
// Sampled projection (eq. 2.13): c_i = w * sum_k f(w_k) Y_i(w_k) with w the
// solid angle per sample (4pi/N on the sphere, 2pi/N on the hemisphere, see
// sampling.h). ShBasisTable caches Y_i at a fixed sample set so repeated
// projections (one per baked point) are a multiply-add. Transfer vectors for
// the bake: visibility V (eq. 2.13), shadowed diffuse V max(n.w, 0)
// (eq. 2.12), unshadowed diffuse max(n.w, 0) (eq. 2.11, sampled or exact).
// ShProjectFunction integrates a callback with a Gauss-Legendre x uniform-phi
// product rule that is exact for band-limited integrands. ShReconstruct
// evaluates sum c_i Y_i(w); ShDot is the relighting integral of eq. 3.20.
// Windowing (Hanning or Lanczos sigma factors per band) damps ringing; every
// projection takes it as an option. Coefficient arrays are ShIndex-ordered;
// multi-channel arrays interleave channels: c[i * channels + ch].
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string_view>
#include <vector>

#include "shadeops/sh/basis.h"
#include "util/error.h"
#include "util/math.h"

namespace shl {

enum class ShWindow { None, Hanning, Lanczos };

// Factor for band l of a `bands`-band expansion: Hanning (1+cos(pi l/bands))/2,
// Lanczos sinc(l/bands) = sin(pi l/bands)/(pi l/bands); 1 for None and l=0.
double ShWindowFactor(ShWindow window, int l, int bands);
// Multiplies every coefficient of band l by ShWindowFactor (in place).
void ShApplyWindow(ShWindow window, int bands, float* coeffs, int channels = 1);
void ShApplyWindow(ShWindow window, int bands, double* coeffs, int channels = 1);
Expected<ShWindow> ParseShWindow(std::string_view name);  // none, hanning, lanczos

// Y_i at a fixed set of sample directions, for fast repeated projection.
struct ShBasisTable {
  int bands = 0;
  int coefficients = 0;
  double weight = 0;        // solid angle per sample
  std::vector<Vec3> dirs;
  std::vector<float> basis;  // basis[k * coefficients + i] = Y_i(dirs[k])

  // Checked: bands in 1..kShMaxBands, every direction unit length, weight > 0.
  static Expected<ShBasisTable> Make(int bands, std::vector<Vec3> dirs, double weight);
  size_t size() const { return dirs.size(); }
};

// Eq. 2.13 with a table: out[i] = weight * sum_k values[k] Y_i(w_k).
// values.size() must equal table.size(); out holds table.coefficients.
Status ShProject(const ShBasisTable& table, std::span<const float> values, std::span<float> out,
                 ShWindow window = ShWindow::None);
// Binary visibility (1 = unoccluded) projected as in eq. 2.13.
Status ShProjectVisibility(const ShBasisTable& table, std::span<const uint8_t> visible,
                           std::span<float> out, ShWindow window = ShWindow::None);
// Shadowed diffuse transfer (eq. 2.12): V(w) max(n.w, 0).
Status ShProjectShadowedDiffuse(const ShBasisTable& table, std::span<const uint8_t> visible,
                                const Vec3& normal, std::span<float> out,
                                ShWindow window = ShWindow::None);
// Unshadowed diffuse transfer (eq. 2.11): max(n.w, 0), sampled.
Status ShProjectUnshadowedDiffuse(const ShBasisTable& table, const Vec3& normal,
                                  std::span<float> out, ShWindow window = ShWindow::None);
// The exact unshadowed transfer: T_lm = Ahat_l Y_lm(n) (see irradiance.h).
void ShUnshadowedDiffuseExact(int bands, const DVec3& normal, double* out);

// Projection of samples without a table (directions evaluated on the fly).
// weight = solid angle per sample; cosineNormal, if non-null, multiplies the
// integrand by max(n.w, 0) (the cosine-weighted variant).
Status ShProjectSamples(int bands, std::span<const Vec3> dirs, std::span<const float> values,
                        double weight, std::span<float> out, const Vec3* cosineNormal = nullptr,
                        ShWindow window = ShWindow::None);

// Callback projection by quadrature: order = number of Gauss-Legendre nodes
// in z (2*order nodes in phi); 0 chooses bands + 8. Exact (to rounding) for
// integrands that are polynomials of degree < 2*order in the direction.
Expected<std::vector<double>> ShProjectFunction(int bands,
                                                const std::function<double(const DVec3&)>& f,
                                                int order = 0, ShWindow window = ShWindow::None);
// Same, restricted to the +z hemisphere (f treated as 0 for z < 0).
Expected<std::vector<double>> ShProjectFunctionHemisphere(
    int bands, const std::function<double(const DVec3&)>& f, int order = 0,
    ShWindow window = ShWindow::None);

// sum_i c_i Y_i(dir) (unchecked: coeffs holds ShCoefficientCount(bands)).
double ShReconstruct(int bands, const double* coeffs, const DVec3& dir);
float ShReconstruct(int bands, const float* coeffs, const Vec3& dir);

// Eq. 3.20: integral of the product of two SH functions = sum a_i b_i.
double ShDot(std::span<const float> a, std::span<const float> b);
double ShDot(std::span<const double> a, std::span<const double> b);

// Gauss-Legendre nodes and weights on [-1, 1] (n >= 1), used for quadrature.
void GaussLegendre(int n, std::vector<double>& nodes, std::vector<double>& weights);

}  // namespace shl
