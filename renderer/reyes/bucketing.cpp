#include "renderer/reyes/bucketing.h"

namespace shl::reyes {

bool RasterBound(const Camera& cam, const Box& b, double r[4]) {
  if (cam.perspective && b.lo.z <= kEyePlane) return false;
  r[0] = r[1] = 1e300, r[2] = r[3] = -1e300;
  for (int k = 0; k < 8; ++k) {
    const DVec3 p((k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y, (k & 4) ? b.hi.z : b.lo.z);
    const DVec3 q = cam.ToRaster(p);
    r[0] = std::min(r[0], q.x), r[1] = std::min(r[1], q.y);
    r[2] = std::max(r[2], q.x), r[3] = std::max(r[3], q.y);
  }
  return true;
}

double DofScale(const Options& o, const Camera& cam) {
  return o.DepthOfFieldOn() ? cam.focal * o.focalLength / (2 * o.fStop) : 0;
}

bool BlurredRasterBound(const Options& o, const Camera& cam, const Box& b, double r[4]) {
  if (!RasterBound(cam, b, r)) return false;
  const double scale = DofScale(o, cam);
  if (scale > 0) {
    const double inv = 1 / double(o.focalDistance);
    const double coc = scale * std::max(std::abs(inv - 1 / b.lo.z), std::abs(inv - 1 / b.hi.z));
    const double cx = coc * cam.xRes / (cam.screen[1] - cam.screen[0]), cy = coc * cam.yRes / (cam.screen[3] - cam.screen[2]);
    r[0] -= cx, r[2] += cx, r[1] -= cy, r[3] += cy;
  }
  return true;
}

bool OutsidePyramid(const Camera& cam, const Rect& r, Box b) {
  if (b.hi.z < 0) return true;
  b.lo.z = std::max(b.lo.z, 0.0);
  const double* s = cam.screen;
  const double left = s[0] + (s[1] - s[0]) * r.x0 / cam.xRes, right = s[0] + (s[1] - s[0]) * r.x1 / cam.xRes;
  const double top = s[3] - (s[3] - s[2]) * r.y0 / cam.yRes, bottom = s[3] - (s[3] - s[2]) * r.y1 / cam.yRes;
  // Each plane as (a, c) of a * coordinate + c * z >= 0 inside, on x or y.
  struct Plane {
    int axis;
    double a, c;
  } planes[4] = {{0, cam.focal, -left}, {0, -cam.focal, right}, {1, cam.focal, -bottom}, {1, -cam.focal, top}};
  for (const Plane& pl : planes) {
    bool allOutside = true;
    for (int k = 0; k < 8 && allOutside; ++k) {
      const double x = (k & 1) ? b.hi.x : b.lo.x, y = (k & 2) ? b.hi.y : b.lo.y, z = (k & 4) ? b.hi.z : b.lo.z;
      if (pl.a * (pl.axis == 0 ? x : y) + pl.c * z >= 0) allOutside = false;
    }
    if (allOutside) return true;
  }
  return false;
}

}  // namespace shl::reyes
