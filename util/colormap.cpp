// Colormap (imageio.h): plain arithmetic, so it stays in shl_imageio rather
// than in the image module.
#include <algorithm>
#include <array>
#include <cmath>

#include "util/imageio.h"

namespace shl {

Vec3 Colormap(float t) {
  // Control points of matplotlib's viridis at t = 0, 1/8, ..., 1.
  static constexpr std::array<std::array<float, 3>, 9> kStops = {{{0.267f, 0.005f, 0.329f},
                                                                  {0.279f, 0.175f, 0.483f},
                                                                  {0.231f, 0.322f, 0.546f},
                                                                  {0.173f, 0.448f, 0.557f},
                                                                  {0.129f, 0.569f, 0.549f},
                                                                  {0.153f, 0.680f, 0.502f},
                                                                  {0.369f, 0.788f, 0.383f},
                                                                  {0.678f, 0.863f, 0.190f},
                                                                  {0.993f, 0.906f, 0.144f}}};
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.f, 1.f) * 8.f;
  int i = std::min(int(t), 7);
  float f = t - float(i);
  const auto& a = kStops[i];
  const auto& b = kStops[i + 1];
  return {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])};
}

}  // namespace shl
