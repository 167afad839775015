// The RISpec quadrics with partial sweeps, as parametric surfaces over
// u (the sweep, theta = u * thetamax) and v (along the profile).
//
// Every quadric is a profile curve in the xz plane (the hyperboloid's leaves
// it for a line in space) swept about z: P(u, v) = Rz(u * thetamax) *
// profile(v). Lattices and grids are evaluated separably (one sin/cos per
// column, one profile point per row) with exact derivatives, and Eval is
// the same arithmetic, so a point is the same bits however it is asked for
// (neighbouring pieces' shared edges, stitch.h).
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
  // Exact: the sweep's and the profile's derivatives.
  void Derivatives(double u, double v, DVec3& dPdu, DVec3& dPdv) const override;
  void EvalLattice(double ua, double ub, int nu, double va, double vb, int nv, DVec3* P, DVec3* dPdu,
                   DVec3* dPdv) const override;
  std::unique_ptr<ParametricSurface> Clone() const override { return std::make_unique<Quadric>(*this); }
  // The surface bulges between lattice points by far less than a quarter of
  // a cell's diagonal for anything as smooth as a quadric sampled 8x8.
  double BoundPad() const override { return 0.25; }
  bool RatePerPiece() const override { return true; }  // --- dicerate

 private:
  // The profile at v: the point before the sweep and its derivative in v.
  struct ProfilePoint {
    DVec3 p, dp;
  };
  // What the profile needs that does not depend on v (the sphere's two
  // arcsines).
  struct ProfileSetup {
    double phiMin = 0, phiMax = 0;
  };
  ProfileSetup Setup() const;
  ProfilePoint Profile(const ProfileSetup& s, double v) const;
};

}  // namespace shl::reyes
