#include "renderer/reyes/filtertable.h"

#include <algorithm>

namespace shl::reyes {

FilterTable::FilterTable(const PixelFilter& f) : filter_(f) {
  const FilterFactor factor = FindSeparableFactor(f.name, &radial_);
  if (!factor || !(f.xWidth > 0) || !(f.yWidth > 0)) return;
  const float hx = f.xWidth * 0.5f, hy = f.yWidth * 0.5f;
  invHalfX_ = 1 / hx, invHalfY_ = 1 / hy;
  tableX_.resize(kIntervals + 1), tableY_.resize(kIntervals + 1);
  for (int i = 0; i <= kIntervals; ++i) {
    // The last entry just inside the width, where the factor still holds
    // (a factor may drop to 0 exactly at its edge).
    const float q = std::min(float(i) / kIntervals, std::nextafter(1.f, 0.f));
    tableX_[size_t(i)] = factor(q * hx, f.xWidth);
    tableY_[size_t(i)] = factor(q * hy, f.yWidth);
  }
  const auto negative = [](float v) { return !(v >= 0); };
  nonNegative_ = std::none_of(tableX_.begin(), tableX_.end(), negative) &&
                 std::none_of(tableY_.begin(), tableY_.end(), negative);
}

}  // namespace shl::reyes
