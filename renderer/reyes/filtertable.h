// A pixel filter's weights looked up rather than computed: the hider
// weighs every sample for each of the (about nine) pixels whose filter
// reaches it, which for the default gaussian was an exp() each. Separable
// filters (filter.h FindSeparableFactor) become two tables of their 1-D
// factors over the half widths, linearly interpolated (within 1e-5 of the
// peak, about 1e-6 for the default gaussian; a pixel is the weighted mean
// of its samples, so the image moves by less still); their support (and
// the gaussian's ellipse) is tested exactly, so what is outside the filter
// stays outside. Other filters are called.
#pragma once

#include <cmath>
#include <vector>

#include "renderer/reyes/filter.h"

namespace shl::reyes {

class FilterTable {
 public:
  explicit FilterTable(const PixelFilter& f);

  // The weight of a sample at offset (x, y) from the pixel centre.
  float operator()(float x, float y) const {
    if (tableX_.empty()) return filter_(x, y);
    const float qx = x * invHalfX_, qy = y * invHalfY_;  // -1..1 inside the widths
    const float ax = std::abs(qx), ay = std::abs(qy);
    if (!(ax <= 1.f && ay <= 1.f) || (radial_ && qx * qx + qy * qy > 1.f)) return 0.f;
    return Lookup(tableX_, ax) * Lookup(tableY_, ay);
  }

  // --- perf21: the weight of a separable table from per-axis factors, so
  // that a sample's factors for the pixels its filter reaches are looked up
  // once per axis (3 + 3) instead of once per pixel (9) for the default
  // gaussian. Combine(FactorX(x), FactorY(y)) is operator()(x, y) but for
  // the sign of a zero (weights of 0 are skipped either way).
  struct Factor {
    float f;  // the axis' factor, 0 outside the width
    float q;  // the offset in half widths (for the ellipse of radial filters)
  };
  bool Separable() const { return !tableX_.empty(); }
  // No weight is negative (a separable filter whose factors are all >= 0:
  // box, triangle, gaussian): then pixels whose samples are all 0 are +0,
  // never -0, which lets the hider leave a bucket where nothing was drawn
  // as the frame was initialised.
  bool NonNegative() const { return nonNegative_; }
  Factor FactorX(float x) const { return AxisFactor(tableX_, x * invHalfX_); }
  Factor FactorY(float y) const { return AxisFactor(tableY_, y * invHalfY_); }
  float Combine(Factor x, Factor y) const { return radial_ && x.q * x.q + y.q * y.q > 1.f ? 0.f : x.f * y.f; }

 private:
  static constexpr int kIntervals = 1024;  // per half width
  static float Lookup(const std::vector<float>& t, float a) {
    const float at = a * kIntervals;
    const int i = std::min(int(at), kIntervals - 1);
    const float f = at - float(i);
    return t[size_t(i)] + f * (t[size_t(i) + 1] - t[size_t(i)]);
  }

  static Factor AxisFactor(const std::vector<float>& t, float q) {
    const float a = std::abs(q);
    return {a <= 1.f ? Lookup(t, a) : 0.f, q};
  }

  PixelFilter filter_;
  bool radial_ = false;
  float invHalfX_ = 1, invHalfY_ = 1;
  std::vector<float> tableX_, tableY_;  // the factor at |q| = i / kIntervals, i = 0..kIntervals
  bool nonNegative_ = false;
};

}  // namespace shl::reyes
