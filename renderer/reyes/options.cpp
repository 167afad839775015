#include "renderer/reyes/options.h"

#include <algorithm>
#include <cmath>

namespace shl::reyes {

Options::Options() { filter.func = FindFilter(filter.name); }

Camera::Camera(const Options& o) : perspective(o.perspective), xRes(o.xRes), yRes(o.yRes) {
  const double frame = o.frameAspect > 0 ? o.frameAspect : double(o.xRes) * o.pixelAspect / o.yRes;
  if (o.screenWindowSet) {
    for (int i = 0; i < 4; ++i) screen[i] = o.screen[i];
  } else if (frame >= 1) {
    screen[0] = -frame, screen[1] = frame, screen[2] = -1, screen[3] = 1;
  } else {
    screen[0] = -1, screen[1] = 1, screen[2] = -1 / frame, screen[3] = 1 / frame;
  }
  focal = 1 / std::tan(double(o.fov) * kPi / 360);
  // RISpec: the crop window covers pixels ceil(xres*xmin) .. ceil(xres*xmax)-1.
  // The fractions come as floats (0.2f is 0.2000000030), so a product a
  // rounding above a whole number counts as that number.
  auto edge = [](int res, float f) { return int(std::ceil(res * double(f) - 1e-6 * res)); };
  x0 = std::clamp(edge(o.xRes, o.crop[0]), 0, o.xRes);
  x1 = std::clamp(edge(o.xRes, o.crop[1]), x0, o.xRes);
  y0 = std::clamp(edge(o.yRes, o.crop[2]), 0, o.yRes);
  y1 = std::clamp(edge(o.yRes, o.crop[3]), y0, o.yRes);
  margin = int(std::ceil(std::max(o.filter.xWidth, o.filter.yWidth) * 0.5f));
  hither = o.hither;
  yon = o.yon;
}

}  // namespace shl::reyes
