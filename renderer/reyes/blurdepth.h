// Depth of field and motion blur in the hider: samples behind an opaque
// surface skip the exact test. A still micropolygon seen through a lens
// point has its corners at p_c + k_c * l (raster; a moving one during a
// shutter interval, at p_c + k_c * l give or take its path's bend, l the
// time's place in the interval from -1 to 1), and the hider gives a sample inside
// one of its triangles the depth l0 z_a + l1 z_b + l2 z_c from barycentric
// weights computed in float. Those weights are each at least 0 and sum to
// 1 within a bound set by the triangle's shape (the rounding of its edge
// functions against its area), so the depth is at least the least corner
// depth minus that bound. A sample whose nearest opaque depth is no
// farther than this floor keeps nothing from the micropolygon (Insert
// drops it), so it need not be tested: the image is the same, bit for bit.
#pragma once

#include <algorithm>
#include <limits>

namespace shl::reyes {

// The floor for the quad with raster corners p (l = 0), shifts k per unit
// of l on each axis (|l| <= 1 on each), as the hider applies them, each
// corner off that by at most `bend` more, and depths z (the least float
// camera depths it interpolates), split as the hider splits it into
// triangles (0, 1, 2) and (0, 2, 3). -infinity when no useful floor exists
// (a triangle so thin, or so deformed, that its weights may sum to much
// less than 1, or a corner at or before the eye).
float QuadDepthFloor(const double p[4][2], const double k[4][2], const float z[4], double bend = 0);

// QuadDepthFloor made when first needed: only a sample with an opaque
// surface at or before the quad's nearest corner can be hidden, and most
// micropolygons meet none.
class LazyDepthFloor {
 public:
  void Set(const double p[4][2], const double k[4][2], const float z[4], double bend) {
    std::copy(&p[0][0], &p[0][0] + 8, &p_[0][0]), std::copy(&k[0][0], &k[0][0] + 8, &k_[0][0]);
    std::copy(z, z + 4, z_);
    bend_ = bend, known_ = false;
    near_ = std::min(std::min(z[0], z[1]), std::min(z[2], z[3]));
  }
  // Whether a sample whose nearest opaque depth is opaqueZ keeps nothing of the quad.
  bool Hides(float opaqueZ) {
    if (!(opaqueZ <= near_)) return false;
    if (!known_) floor_ = QuadDepthFloor(p_, k_, z_, bend_), known_ = true;
    return opaqueZ <= floor_;
  }

 private:
  double p_[4][2], k_[4][2], bend_ = 0;
  float z_[4], near_ = -std::numeric_limits<float>::infinity(), floor_ = 0;
  bool known_ = false;
};

}  // namespace shl::reyes
