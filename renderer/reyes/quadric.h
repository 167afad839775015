// The RISpec quadrics with partial sweeps, as parametric surfaces over
// u (the sweep, theta = u * thetamax) and v (along the profile).
#pragma once

#include <memory>

#include "renderer/reyes/primitive.h"

namespace shl::reyes {

enum class QuadricKind { Sphere, Cylinder, Cone, Disk, Paraboloid, Hyperboloid, Torus };

class Quadric : public ParametricSurface {
 public:
  QuadricKind kind = QuadricKind::Sphere;
  // Parameters in RISpec order (radius, zmin, zmax, ... per kind), thetamax in radians.
  double a = 1, b = -1, c = 1, d = 0, e = 0;
  double thetaMax = 2 * kPi;
  DVec3 p1{0}, p2{0};  // hyperboloid end points

  DVec3 Eval(double u, double v) const override;
  std::unique_ptr<ParametricSurface> Clone() const override { return std::make_unique<Quadric>(*this); }
  // The surface bulges between lattice points by far less than a quarter of
  // a cell's diagonal for anything as smooth as a quadric sampled 8x8.
  double BoundPad() const override { return 0.25; }
  bool RatePerPiece() const override { return true; }  // --- dicerate
};

}  // namespace shl::reyes
