#include "shadeops/sh/projection.h"

#include <cmath>
#include <string>

#include "shadeops/sh/irradiance.h"

namespace shl {

namespace {

// Evaluates Y_i(dir) with the fastest evaluator that covers `bands`.
inline void Eval(int bands, const Vec3& d, float* out) {
  if (bands <= kShMaxFastBands)
    ShEvalFast(bands, d, out);
  else
    ShEvalGeneric(bands, d, out);
}
inline void Eval(int bands, const DVec3& d, double* out) {
  if (bands <= kShMaxFastBands)
    ShEvalFast(bands, d, out);
  else
    ShEvalGeneric(bands, d, out);
}

Status CheckOut(size_t have, int coeffs) {
  if (have < size_t(coeffs))
    return MakeError("SH output holds " + std::to_string(have) + " values, need " +
                     std::to_string(coeffs));
  return Status::Ok();
}

Status CheckCount(size_t have, size_t want, const char* what) {
  if (have != want)
    return MakeError(std::string("SH projection: ") + what + " has " + std::to_string(have) +
                     " entries for " + std::to_string(want) + " samples");
  return Status::Ok();
}

// Accumulates weight * sum_k f_k Y(k) over a table in double, writes floats.
template <typename F>
void Accumulate(const ShBasisTable& t, F&& f, std::span<float> out, ShWindow window) {
  const int n = t.coefficients;
  std::vector<double> acc(size_t(n), 0.0);
  for (size_t k = 0; k < t.size(); ++k) {
    const float v = f(k);
    if (v == 0.f) continue;
    const float* y = &t.basis[k * size_t(n)];
    for (int i = 0; i < n; ++i) acc[i] += double(v) * y[i];
  }
  for (int i = 0; i < n; ++i) out[i] = float(acc[i] * t.weight);
  ShApplyWindow(window, t.bands, out.data());
}

}  // namespace

double ShWindowFactor(ShWindow window, int l, int bands) {
  if (l <= 0 || bands <= 0) return 1.0;
  const double t = double(l) / bands;
  switch (window) {
    case ShWindow::None: return 1.0;
    case ShWindow::Hanning: return 0.5 * (1 + std::cos(kPi * t));
    case ShWindow::Lanczos: return std::sin(kPi * t) / (kPi * t);
  }
  return 1.0;
}

template <typename T>
static void ApplyWindow(ShWindow window, int bands, T* c, int channels) {
  if (window == ShWindow::None) return;
  for (int l = 1; l < bands; ++l) {
    const T w = T(ShWindowFactor(window, l, bands));
    for (int i = l * l; i < (l + 1) * (l + 1); ++i)
      for (int ch = 0; ch < channels; ++ch) c[i * channels + ch] *= w;
  }
}
void ShApplyWindow(ShWindow window, int bands, float* c, int channels) {
  ApplyWindow(window, bands, c, channels);
}
void ShApplyWindow(ShWindow window, int bands, double* c, int channels) {
  ApplyWindow(window, bands, c, channels);
}

Expected<ShWindow> ParseShWindow(std::string_view name) {
  if (name == "none") return ShWindow::None;
  if (name == "hanning" || name == "hann") return ShWindow::Hanning;
  if (name == "lanczos") return ShWindow::Lanczos;
  return MakeError("unknown SH window '" + std::string(name) + "' (use none, hanning or lanczos)");
}

Expected<ShBasisTable> ShBasisTable::Make(int bands, std::vector<Vec3> dirs, double weight) {
  if (Status s = ShCheckBands(bands); !s) return s;
  if (!(weight > 0) || !std::isfinite(weight))
    return MakeError("SH basis table: sample weight must be positive and finite");
  for (size_t k = 0; k < dirs.size(); ++k)
    if (Status s = ShCheckDirection(DVec3(dirs[k]), 1e-3); !s)
      return MakeError("SH basis table: sample " + std::to_string(k) + ": " + s.message());
  ShBasisTable t;
  t.bands = bands;
  t.coefficients = ShCoefficientCount(bands);
  t.weight = weight;
  t.basis.resize(dirs.size() * size_t(t.coefficients));
  for (size_t k = 0; k < dirs.size(); ++k) Eval(bands, dirs[k], &t.basis[k * t.coefficients]);
  t.dirs = std::move(dirs);
  return t;
}

Status ShProject(const ShBasisTable& t, std::span<const float> values, std::span<float> out,
                 ShWindow window) {
  if (Status s = CheckCount(values.size(), t.size(), "values"); !s) return s;
  if (Status s = CheckOut(out.size(), t.coefficients); !s) return s;
  Accumulate(t, [&](size_t k) { return values[k]; }, out, window);
  return Status::Ok();
}

Status ShProjectVisibility(const ShBasisTable& t, std::span<const uint8_t> visible,
                           std::span<float> out, ShWindow window) {
  if (Status s = CheckCount(visible.size(), t.size(), "visibility"); !s) return s;
  if (Status s = CheckOut(out.size(), t.coefficients); !s) return s;
  Accumulate(t, [&](size_t k) { return visible[k] ? 1.f : 0.f; }, out, window);
  return Status::Ok();
}

Status ShProjectShadowedDiffuse(const ShBasisTable& t, std::span<const uint8_t> visible,
                                const Vec3& n, std::span<float> out, ShWindow window) {
  if (Status s = CheckCount(visible.size(), t.size(), "visibility"); !s) return s;
  if (Status s = CheckOut(out.size(), t.coefficients); !s) return s;
  Accumulate(
      t, [&](size_t k) { return visible[k] ? std::max(0.f, glm::dot(n, t.dirs[k])) : 0.f; }, out,
      window);
  return Status::Ok();
}

Status ShProjectUnshadowedDiffuse(const ShBasisTable& t, const Vec3& n, std::span<float> out,
                                  ShWindow window) {
  if (Status s = CheckOut(out.size(), t.coefficients); !s) return s;
  Accumulate(t, [&](size_t k) { return std::max(0.f, glm::dot(n, t.dirs[k])); }, out, window);
  return Status::Ok();
}

void ShUnshadowedDiffuseExact(int bands, const DVec3& n, double* out) {
  // max(n.w, 0) is the clamped cosine rotated to n; a zonal function with
  // coefficients z_l rotates to sqrt(4pi/(2l+1)) z_l Y_lm(n), and
  // sqrt(4pi/(2l+1)) A_l = Ahat_l.
  ShEvalGeneric(bands, n, out);
  ShConvolveIrradiance(bands, out, out);
}

Status ShProjectSamples(int bands, std::span<const Vec3> dirs, std::span<const float> values,
                        double weight, std::span<float> out, const Vec3* cosineNormal,
                        ShWindow window) {
  if (Status s = ShCheckBands(bands); !s) return s;
  if (Status s = CheckCount(values.size(), dirs.size(), "values"); !s) return s;
  const int n = ShCoefficientCount(bands);
  if (Status s = CheckOut(out.size(), n); !s) return s;
  std::vector<double> acc(size_t(n), 0.0);
  std::vector<float> y(static_cast<size_t>(n));
  for (size_t k = 0; k < dirs.size(); ++k) {
    if (Status s = ShCheckDirection(DVec3(dirs[k]), 1e-3); !s)
      return MakeError("SH projection: sample " + std::to_string(k) + ": " + s.message());
    double v = values[k];
    if (cosineNormal) v *= std::max(0.f, glm::dot(*cosineNormal, dirs[k]));
    if (v == 0) continue;
    Eval(bands, dirs[k], y.data());
    for (int i = 0; i < n; ++i) acc[i] += v * y[i];
  }
  for (int i = 0; i < n; ++i) out[i] = float(acc[i] * weight);
  ShApplyWindow(window, bands, out.data());
  return Status::Ok();
}

void GaussLegendre(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  nodes.assign(size_t(n), 0.0);
  weights.assign(size_t(n), 0.0);
  // P_n(x) and P_n'(x) by the three-term recurrence.
  auto legendre = [n](double x, double& p, double& dp) {
    double p0 = 1, p1 = x;
    for (int k = 2; k <= n; ++k) {
      const double p2 = ((2.0 * k - 1) * x * p1 - (k - 1.0) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    p = p1;
    dp = n * (x * p1 - p0) / (x * x - 1);
  };
  // Newton iteration from the usual cosine initial guesses; roots are symmetric.
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5)), p, dp;
    for (int iter = 0; iter < 100; ++iter) {
      legendre(x, p, dp);
      const double dx = p / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    legendre(x, p, dp);
    nodes[i] = x;
    nodes[n - 1 - i] = -x;
    weights[i] = weights[n - 1 - i] = 2 / ((1 - x * x) * dp * dp);
  }
  if (n % 2 == 1) nodes[n / 2] = 0;
}

static Expected<std::vector<double>> ProjectFunction(int bands,
                                                     const std::function<double(const DVec3&)>& f,
                                                     int order, ShWindow window, bool hemisphere) {
  if (Status s = ShCheckBands(bands); !s) return s;
  if (order == 0) order = bands + 8;
  if (order < 1 || order > 4096)
    return MakeError("SH quadrature order " + std::to_string(order) + " out of range 1..4096");
  std::vector<double> zs, ws;
  GaussLegendre(order, zs, ws);
  const int nPhi = 2 * order;
  const int n = ShCoefficientCount(bands);
  std::vector<double> acc(size_t(n), 0.0), y(static_cast<size_t>(n));
  for (int i = 0; i < order; ++i) {
    // For the hemisphere map the nodes from [-1, 1] onto z in [0, 1].
    const double z = hemisphere ? 0.5 * (zs[i] + 1) : zs[i];
    const double wz = hemisphere ? 0.5 * ws[i] : ws[i];
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    for (int j = 0; j < nPhi; ++j) {
      const double phi = 2 * kPi * (j + 0.5) / nPhi;
      const DVec3 d(r * std::cos(phi), r * std::sin(phi), z);
      const double v = f(d);
      if (v == 0) continue;
      Eval(bands, d, y.data());
      const double w = v * wz * (2 * kPi / nPhi);
      for (int k = 0; k < n; ++k) acc[k] += w * y[k];
    }
  }
  ShApplyWindow(window, bands, acc.data());
  return acc;
}

Expected<std::vector<double>> ShProjectFunction(int bands,
                                                const std::function<double(const DVec3&)>& f,
                                                int order, ShWindow window) {
  return ProjectFunction(bands, f, order, window, false);
}

Expected<std::vector<double>> ShProjectFunctionHemisphere(
    int bands, const std::function<double(const DVec3&)>& f, int order, ShWindow window) {
  return ProjectFunction(bands, f, order, window, true);
}

double ShReconstruct(int bands, const double* c, const DVec3& dir) {
  double y[kShMaxBands * kShMaxBands];
  Eval(bands, dir, y);
  double sum = 0;
  for (int i = 0; i < ShCoefficientCount(bands); ++i) sum += c[i] * y[i];
  return sum;
}

float ShReconstruct(int bands, const float* c, const Vec3& dir) {
  float y[kShMaxBands * kShMaxBands];
  Eval(bands, dir, y);
  float sum = 0;
  for (int i = 0; i < ShCoefficientCount(bands); ++i) sum += c[i] * y[i];
  return sum;
}

double ShDot(std::span<const float> a, std::span<const float> b) {
  const size_t n = std::min(a.size(), b.size());
  double sum = 0;
  for (size_t i = 0; i < n; ++i) sum += double(a[i]) * b[i];
  return sum;
}

double ShDot(std::span<const double> a, std::span<const double> b) {
  const size_t n = std::min(a.size(), b.size());
  double sum = 0;
  for (size_t i = 0; i < n; ++i) sum += a[i] * b[i];
  return sum;
}

}  // namespace shl
