// The standard cubic basis matrices of RISpec 3.2 section 4.2 (Basis), in
// its convention: a segment is [t^3 t^2 t 1] * M * [p0 p1 p2 p3]^T, and the
// next segment starts `step` control points later. Shared by the RIB front
// end (Basis "bezier" ...) and the shading language's spline().
#pragma once

#include <string_view>

namespace shl {

struct CubicBasis {
  std::string_view name;
  float m[16];
  int step;
};

// "bezier", "b-spline", "catmull-rom", "hermite", "power"; nullptr otherwise.
inline const CubicBasis* FindStandardBasis(std::string_view name) {
  static constexpr CubicBasis kBases[] = {
      {"bezier", {-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0}, 3},
      {"b-spline",
       {-1.f / 6, 3.f / 6, -3.f / 6, 1.f / 6, 3.f / 6, -6.f / 6, 3.f / 6, 0, -3.f / 6, 0, 3.f / 6, 0, 1.f / 6,
        4.f / 6, 1.f / 6, 0},
       1},
      {"catmull-rom", {-0.5f, 1.5f, -1.5f, 0.5f, 1, -2.5f, 2, -0.5f, -0.5f, 0, 0.5f, 0, 0, 1, 0, 0}, 1},
      {"hermite", {2, 1, -2, 1, -3, -2, 3, -1, 0, 1, 0, 0, 1, 0, 0, 0}, 2},
      {"power", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, 4},
  };
  for (const CubicBasis& b : kBases)
    if (b.name == name) return &b;
  return nullptr;
}

}  // namespace shl
