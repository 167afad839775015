// Patch "bilinear": P(u, v) = bilinear blend of four points (u-major:
// (0,0), (1,0), (0,1), (1,1)). Polygons become these too (polygon.h).
#pragma once

#include <memory>

#include "renderer/reyes/patchedges.h"
#include "renderer/reyes/primitive.h"

namespace shl::reyes {

class BilinearPatch : public ParametricSurface {
 public:
  DVec3 corner[4];

  DVec3 Eval(double u, double v) const override {
    return (1 - u) * (1 - v) * corner[0] + u * (1 - v) * corner[1] + (1 - u) * v * corner[2] + u * v * corner[3];
  }
  void Derivatives(double u, double v, DVec3& dPdu, DVec3& dPdv) const override {
    dPdu = (1 - v) * (corner[1] - corner[0]) + v * (corner[3] - corner[2]);
    dPdv = (1 - u) * (corner[2] - corner[0]) + u * (corner[3] - corner[1]);
  }
  std::unique_ptr<ParametricSurface> Clone() const override { return std::make_unique<BilinearPatch>(*this); }
  // Inside the convex hull of its corners, which are lattice points.
  double BoundPad() const override { return 0; }
  bool RatePerPiece() const override { return true; }  // --- dicerate
  // --- cracks: its straight sides, stitched only when displaced (an
  // undisplaced straight side has its neighbour's vertices on it, whatever
  // their number).
  bool BoundaryCurve(bool alongU, double at, EdgeCurve& out) const override {
    if (!attributes || !attributes->displacement) return false;
    const int a = alongU ? (at == 0 ? 0 : 2) : (at == 0 ? 0 : 1), b = alongU ? a + 1 : a + 2;
    out.points[0] = glm::dvec4(corner[a], 1), out.points[1] = glm::dvec4(corner[b], 1);
    out.count = 2;
    out.Canonicalize();
    return true;
  }
};

}  // namespace shl::reyes
