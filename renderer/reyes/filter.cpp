#include "renderer/reyes/filter.h"

#include <cmath>
#include <numbers>

namespace shl::reyes {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

float Box(float x, float y, float xw, float yw) {
  return std::abs(x) <= xw * 0.5f && std::abs(y) <= yw * 0.5f ? 1.f : 0.f;
}
float Triangle(float x, float y, float xw, float yw) {
  const float hx = xw * 0.5f, hy = yw * 0.5f;
  const float ax = std::abs(x), ay = std::abs(y);
  if (ax > hx || ay > hy) return 0;
  return (hx - ax) / hx * (hy - ay) / hy;
}
// RISpec's gaussian: exp(-2 (x^2 + y^2)) with x, y scaled so the half width is 1.
float Gaussian(float x, float y, float xw, float yw) {
  x *= 2 / xw, y *= 2 / yw;
  if (x * x + y * y > 1.f) return 0;
  return std::exp(-2.f * (x * x + y * y));
}
float CatmullRom1(float x) {
  x = std::abs(x);
  const float x2 = x * x;
  if (x < 1) return 1.5f * x * x2 - 2.5f * x2 + 1;
  if (x < 2) return -0.5f * x * x2 + 2.5f * x2 - 4 * x + 2;
  return 0;
}
// RISpec's radial Catmull-Rom (its width is normally 4).
float CatmullRom(float x, float y, float xw, float yw) {
  const float r = std::sqrt(x * x + y * y);
  if (std::abs(x) > xw * 0.5f || std::abs(y) > yw * 0.5f) return 0;
  return CatmullRom1(r);
}
float SeparableCatmullRom(float x, float y, float xw, float yw) {
  if (std::abs(x) > xw * 0.5f || std::abs(y) > yw * 0.5f) return 0;
  return CatmullRom1(x) * CatmullRom1(y);
}
float Sinc1(float x) {
  if (std::abs(x) < 1e-6f) return 1;
  return std::sin(kPi * x) / (kPi * x);
}
// Windowed by a Lanczos-like cosine lobe so the cut at the width is smooth.
float Sinc(float x, float y, float xw, float yw) {
  const float hx = xw * 0.5f, hy = yw * 0.5f;
  if (std::abs(x) > hx || std::abs(y) > hy) return 0;
  return Sinc1(x) * Sinc1(y) * (0.5f + 0.5f * std::cos(kPi * x / hx)) * (0.5f + 0.5f * std::cos(kPi * y / hy));
}
// Mitchell-Netravali, B = C = 1/3, over [-2, 2] scaled to the width.
float Mitchell1(float x) {
  constexpr float B = 1.f / 3, C = 1.f / 3;
  x = std::abs(x);
  const float x2 = x * x, x3 = x2 * x;
  if (x < 1) return ((12 - 9 * B - 6 * C) * x3 + (-18 + 12 * B + 6 * C) * x2 + (6 - 2 * B)) / 6;
  if (x < 2) return ((-B - 6 * C) * x3 + (6 * B + 30 * C) * x2 + (-12 * B - 48 * C) * x + (8 * B + 24 * C)) / 6;
  return 0;
}
float Mitchell(float x, float y, float xw, float yw) {
  if (std::abs(x) > xw * 0.5f || std::abs(y) > yw * 0.5f) return 0;
  return Mitchell1(4 * x / xw) * Mitchell1(4 * y / yw);
}
float Disk(float x, float y, float xw, float yw) {
  x *= 2 / xw, y *= 2 / yw;
  return x * x + y * y <= 1 ? 1.f : 0.f;
}
float BlackmanHarris1(float x, float w) {
  // The window over [-w/2, w/2].
  const float t = 2 * kPi * (x / w + 0.5f);
  return 0.35875f - 0.48829f * std::cos(t) + 0.14128f * std::cos(2 * t) - 0.01168f * std::cos(3 * t);
}
float BlackmanHarris(float x, float y, float xw, float yw) {
  if (std::abs(x) > xw * 0.5f || std::abs(y) > yw * 0.5f) return 0;
  return BlackmanHarris1(x, xw) * BlackmanHarris1(y, yw);
}

}  // namespace

FilterFunc FindFilter(std::string_view name) {
  struct Entry {
    std::string_view name, riName;
    FilterFunc f;
  };
  static const Entry kFilters[] = {
      {"box", "RiBoxFilter", Box},
      {"triangle", "RiTriangleFilter", Triangle},
      {"gaussian", "RiGaussianFilter", Gaussian},
      {"catmull-rom", "RiCatmullRomFilter", CatmullRom},
      {"separable-catmull-rom", "RiSeparableCatmullRomFilter", SeparableCatmullRom},
      {"sinc", "RiSincFilter", Sinc},
      {"mitchell", "RiMitchellFilter", Mitchell},
      {"disk", "RiDiskFilter", Disk},
      {"blackman-harris", "RiBlackmanHarrisFilter", BlackmanHarris},
  };
  for (const Entry& e : kFilters)
    if (name == e.name || name == e.riName) return e.f;
  return nullptr;
}

}  // namespace shl::reyes
