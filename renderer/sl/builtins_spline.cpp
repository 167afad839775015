// spline(): cubic interpolation of control values along a float parameter,
// with the RenderMan bases (RISpec 3.2 section 15.2, "spline").
#include <algorithm>
#include <string>

#include "renderer/sl/builtins.h"
#include "util/basis.h"

namespace shl::sl {
namespace {

// The shading language's basis names: RISpec's Basis names, "bspline" as
// other compilers spell it, and "linear" (straight segments between the
// inner values: like catmull-rom, the first and last values are not reached).
const CubicBasis* SplineBasis(const std::string& name) {
  static constexpr CubicBasis kLinear = {"linear", {0, 0, 0, 0, 0, 0, 0, 0, 0, -1, 1, 0, 0, 1, 0, 0}, 1};
  if (name == "linear") return &kLinear;
  if (name == "bspline") return FindStandardBasis("b-spline");
  return FindStandardBasis(name);
}

// result = spline(basis, t, values[]) for every point the result needs.
void Evaluate(CallContext& c, const std::string& basisName, const ArgRef& result, const ArgRef& t,
              const ArgRef& values) {
  const CubicBasis* basis = SplineBasis(basisName);
  if (!basis) {
    c.error = "spline: unknown basis \"" + basisName + "\" (catmull-rom, bezier, bspline, hermite, linear, power)";
    return;
  }
  const int n = values.len, step = basis->step;
  if (n < 4 || (n - 4) % step != 0) {
    c.error = "spline: the " + basisName + " basis needs 4 + " + std::to_string(step) + "k values, not " +
              std::to_string(n);
    return;
  }
  const int segments = (n - 4) / step + 1;
  const int comps = Components(result.type);
  ForPoints(c, result, [&](int i) {
    // t in [0, 1] spans the segments evenly.
    const float x = std::clamp(GetF(t, i), 0.f, 1.f) * float(segments);
    const int seg = std::min(FloorToInt(x), segments - 1);
    const float u = x - float(seg);
    const float powers[4] = {u * u * u, u * u, u, 1};
    float w[4] = {0, 0, 0, 0};
    for (int r = 0; r < 4; ++r)
      for (int j = 0; j < 4; ++j) w[j] += powers[r] * basis->m[r * 4 + j];
    for (int k = 0; k < comps; ++k) {
      float sum = 0;
      for (int j = 0; j < 4; ++j)
        sum += w[j] * values.f[size_t(seg * step + j) * values.elemStride + size_t(i) * values.stride + size_t(k)];
      result.f[size_t(i) * result.stride + size_t(k)] = sum;
    }
  });
}

}  // namespace

void SplineBuiltin(CallContext& c, ArgRef* a, int) {
  Evaluate(c, a[1].s ? a[1].s[0] : std::string(), a[0], a[2], a[3]);
}

void SplineCatmullRomBuiltin(CallContext& c, ArgRef* a, int) { Evaluate(c, "catmull-rom", a[0], a[1], a[2]); }

}  // namespace shl::sl
