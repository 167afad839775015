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
  x0 = std::clamp(int(std::ceil(o.xRes * double(o.crop[0]))), 0, o.xRes);
  x1 = std::clamp(int(std::ceil(o.xRes * double(o.crop[1]))), x0, o.xRes);
  y0 = std::clamp(int(std::ceil(o.yRes * double(o.crop[2]))), 0, o.yRes);
  y1 = std::clamp(int(std::ceil(o.yRes * double(o.crop[3]))), y0, o.yRes);
  margin = int(std::ceil(std::max(o.filter.xWidth, o.filter.yWidth) * 0.5f));
  hither = o.hither;
  yon = o.yon;
}

}  // namespace shl::reyes
