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

// --- quadric: the separable filters' factors (the 2-D functions above
// are their products).
float Box1(float x, float w) { return std::abs(x) <= w * 0.5f ? 1.f : 0.f; }
float Triangle1(float x, float w) {
  const float h = w * 0.5f, ax = std::abs(x);
  return ax > h ? 0.f : (h - ax) / h;
}
float Gaussian1(float x, float w) {
  x *= 2 / w;
  return std::abs(x) > 1.f ? 0.f : std::exp(-2.f * x * x);
}
float SeparableCatmullRom1(float x, float w) { return std::abs(x) > w * 0.5f ? 0.f : CatmullRom1(x); }
float WindowedSinc1(float x, float w) {
  const float h = w * 0.5f;
  return std::abs(x) > h ? 0.f : Sinc1(x) * (0.5f + 0.5f * std::cos(kPi * x / h));
}
float MitchellFactor(float x, float w) { return std::abs(x) > w * 0.5f ? 0.f : Mitchell1(4 * x / w); }
float BlackmanHarrisFactor(float x, float w) { return std::abs(x) > w * 0.5f ? 0.f : BlackmanHarris1(x, w); }

struct FilterEntry {
  std::string_view name, riName;
  FilterFunc f;
  FilterFactor factor;  // --- quadric: null unless separable
  bool radial = false;  // the factors' product is cut to the ellipse of the widths
};
constexpr FilterEntry kFilters[] = {
    {"box", "RiBoxFilter", Box, Box1},
    {"triangle", "RiTriangleFilter", Triangle, Triangle1},
    {"gaussian", "RiGaussianFilter", Gaussian, Gaussian1, true},
    {"catmull-rom", "RiCatmullRomFilter", CatmullRom, nullptr},
    {"separable-catmull-rom", "RiSeparableCatmullRomFilter", SeparableCatmullRom, SeparableCatmullRom1},
    {"sinc", "RiSincFilter", Sinc, WindowedSinc1},
    {"mitchell", "RiMitchellFilter", Mitchell, MitchellFactor},
    {"disk", "RiDiskFilter", Disk, nullptr},
    {"blackman-harris", "RiBlackmanHarrisFilter", BlackmanHarris, BlackmanHarrisFactor},
};

const FilterEntry* FindEntry(std::string_view name) {
  for (const FilterEntry& e : kFilters)
    if (name == e.name || name == e.riName) return &e;
  return nullptr;
}

}  // namespace

FilterFactor FindSeparableFactor(std::string_view name, bool* radial) {
  const FilterEntry* e = FindEntry(name);
  *radial = e && e->radial;
  return e ? e->factor : nullptr;
}

FilterFunc FindFilter(std::string_view name) {
  const FilterEntry* e = FindEntry(name);
  return e ? e->f : nullptr;
}

}  // namespace shl::reyes
