#include "tools/shref/envsampler.h"

#include <algorithm>
#include <cmath>

namespace shl {

Expected<EnvSampler> EnvSampler::Load(const std::string& path, LatLongLayout layout, bool mapUpY) {
  auto image = ReadImage(path);
  if (!image) return MakeError(image.message());
  EnvSampler s;
  s.map_ = std::move(*image);
  s.layout_ = layout;
  s.mapUpY_ = mapUpY;
  const int w = s.map_.width, h = s.map_.height;
  if (w != 2 * h) return MakeError(path + ": " + std::to_string(w) + "x" + std::to_string(h) +
                                   " is not a lat-long map (width must be twice the height)");
  const size_t n = size_t(w) * h;
  s.cdf_.resize(n);
  s.density_.resize(n);
  double total = 0;
  for (int y = 0; y < h; ++y) {
    const double omega = LatLongTexelSolidAngle(y, w, h);
    for (int x = 0; x < w; ++x) {
      const float* p = s.map_.At(x, y);
      const float r = p[0], g = s.map_.channels > 1 ? p[1] : p[0], b = s.map_.channels > 2 ? p[2] : p[0];
      if (!std::isfinite(r) || !std::isfinite(g) || !std::isfinite(b))
        return MakeError(path + ": texel " + std::to_string(x) + "," + std::to_string(y) + " is not finite");
      // A floor keeps every direction reachable (the pdf never 0 where light is).
      const double lum = std::max(0.2126 * r + 0.7152 * g + 0.0722 * b, 0.0) + 1e-6;
      total += lum * omega;
      s.cdf_[size_t(y) * w + x] = total;
      s.density_[size_t(y) * w + x] = lum;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    s.cdf_[i] /= total;
    s.density_[i] /= total;
  }
  s.cdf_.back() = 1;
  return s;
}

int EnvSampler::Texel(const DVec3& m) const {
  double theta, phi;
  SphericalFromDirection(m, theta, phi);
  const double u = layout_ == LatLongLayout::Thesis ? phi / (2 * kPi) : (kPi - phi) / (2 * kPi);
  const int w = map_.width, h = map_.height;
  int x = int(std::floor((u - std::floor(u)) * w));
  int y = int(theta / kPi * h);
  x = std::clamp(x, 0, w - 1), y = std::clamp(y, 0, h - 1);
  return y * w + x;
}

Vec3 EnvSampler::Radiance(const DVec3& w) const {
  if (map_.pixels.empty()) return Vec3(0);
  const int t = Texel(ToMap(w));
  const float* p = &map_.pixels[size_t(t) * map_.channels];
  return map_.channels >= 3 ? Vec3(p[0], p[1], p[2]) : Vec3(p[0]);
}

double EnvSampler::Pdf(const DVec3& w) const { return density_[size_t(Texel(ToMap(w)))]; }

DVec3 EnvSampler::Sample(double u1, double u2, double u3, double& pdf) const {
  const size_t i = size_t(std::upper_bound(cdf_.begin(), cdf_.end(), u1) - cdf_.begin());
  const size_t t = std::min(i, cdf_.size() - 1);
  const int w = map_.width, h = map_.height;
  const int x = int(t % size_t(w)), y = int(t / size_t(w));
  // Uniform in solid angle over the texel: uniform in cos(theta) and phi.
  const double c0 = std::cos(kPi * y / h), c1 = std::cos(kPi * (y + 1) / h);
  const double cosTheta = c0 + (c1 - c0) * u2;
  const double u = (x + u3) / w;
  const double phi = layout_ == LatLongLayout::Thesis ? 2 * kPi * u : kPi - 2 * kPi * u;
  const double sinTheta = std::sqrt(std::max(0.0, 1 - cosTheta * cosTheta));
  pdf = density_[t];
  return ToWorld(DVec3(sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta));
}

}  // namespace shl
