// Where primitives fall on the frame's buckets: raster bounds of
// camera-space boxes (grown by depth of field's circle of confusion), the
// eye plane and its splits, the view pyramid of a bucket, and the layout
// of the frame's buckets. Shared by the hider (hider.cpp) and the frame's
// split tree (splittree.h).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "renderer/reyes/options.h"
#include "renderer/reyes/primitive.h"

namespace shl::reyes {

struct Rect {
  int x0, y0, x1, y1;  // [x0, x1) x [y0, y1)
  bool Overlaps(double bx0, double by0, double bx1, double by1) const {
    return bx1 >= x0 && bx0 < x1 && by1 >= y0 && by0 < y1;
  }
};

// Perspective points nearer than this are not projected: pieces reaching
// it are eye-split.
constexpr double kEyePlane = 1e-6;

// Where eye splits cut: a little beyond kEyePlane, so that the part in
// front has a raster bound despite rounding (and the part behind holds only
// what hither clips or what lies within 1e-5 of the eye).
inline double EyeSplitDepth(const Camera& cam) { return std::max(cam.hither, 10 * kEyePlane); }

// Raster bound of a camera-space box; false when it reaches the eye plane.
bool RasterBound(const Camera& cam, const Box& b, double r[4]);

// Depth of field: the circle of confusion of a point at depth z, in screen
// units, is dofScale * |1/focaldistance - 1/z| (thin lens: the lens radius
// focallength / (2 fstop) seen through the projection's focal factor).
double DofScale(const Options& o, const Camera& cam);

// RasterBound grown by the largest circle of confusion over the box's depths.
bool BlurredRasterBound(const Options& o, const Camera& cam, const Box& b, double r[4]);

// True when the camera-space box lies wholly outside one side of the view
// pyramid through raster rectangle r (perspective). Works for boxes that
// reach behind the eye, which have no raster bound: only their part in
// front (z >= 0) is tested, as the side planes extended behind the eye
// bound the mirrored pyramid there.
bool OutsidePyramid(const Camera& cam, const Rect& r, Box b);

// The micropolygon side in pixels that the primitive's ShadingRate asks for.
inline double MicroSide(const Primitive& p) {
  return std::sqrt(std::max(p.attributes->shadingRate * p.shadingRateScale, 1e-4f));
}

// The frame's buckets: their pixels, and the pixels whose samples they
// compute (the filter's margin beyond their edges).
struct BucketLayout {
  int bw = 16, bh = 16, nbx = 0, nby = 0, mx = 0, my = 0, x0 = 0, y0 = 0;
  std::vector<Rect> own, samples;
  // Buckets [*bx0, *bx1] x [*by0, *by1] may overlap raster bound r.
  void Range(const double r[4], int* bx0, int* bx1, int* by0, int* by1) const {
    auto range = [](double lo, double hi, int origin, int size, int margin, int count, int* a, int* b) {
      *a = int(std::clamp(std::floor((lo - origin - margin) / size) - 1, 0.0, double(count - 1)));
      *b = int(std::clamp(std::floor((hi - origin + margin) / size) + 1, 0.0, double(count - 1)));
    };
    range(r[0], r[2], x0, bw, mx, nbx, bx0, bx1);
    range(r[1], r[3], y0, bh, my, nby, by0, by1);
  }
  int Overlapping(const double r[4]) const {
    int bx0, bx1, by0, by1, n = 0;
    Range(r, &bx0, &bx1, &by0, &by1);
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx) n += samples[size_t(by) * nbx + bx].Overlaps(r[0], r[1], r[2], r[3]);
    return n;
  }
};

}  // namespace shl::reyes
