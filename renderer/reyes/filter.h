// Pixel filters (RISpec 3.2 appendix E plus the usual renderer extras), as
// weights of a sample at offset (x, y) from the pixel centre for a filter of
// total widths (xw, yw) in pixels.
#pragma once

#include <string>
#include <string_view>

namespace shl::reyes {

using FilterFunc = float (*)(float x, float y, float xw, float yw);

struct PixelFilter {
  std::string name = "gaussian";
  FilterFunc func = nullptr;  // set by FindFilter
  float xWidth = 2, yWidth = 2;
  float operator()(float x, float y) const { return func(x, y, xWidth, yWidth); }
};

// The filter called name ("box", "triangle", "gaussian", "catmull-rom",
// "separable-catmull-rom", "sinc", "mitchell", "disk", "blackman-harris"),
// also spelled as the RiXxxFilter function names RIB writers use; nullptr
// if unknown.
FilterFunc FindFilter(std::string_view name);

// --- quadric: the 1-D factor of a separable filter, so that
// f(x, y) = factor(x, xw) * factor(y, yw) up to rounding (within the
// ellipse of the widths as well for *radial ones: the gaussian), or nullptr
// (catmull-rom, disk: functions of the radius).
using FilterFactor = float (*)(float x, float w);
FilterFactor FindSeparableFactor(std::string_view name, bool* radial);

}  // namespace shl::reyes
