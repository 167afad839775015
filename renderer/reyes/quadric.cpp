#include "renderer/reyes/quadric.h"

#include <algorithm>
#include <cmath>

namespace shl::reyes {
namespace {

// The profile point q swept by the angle whose cosine and sine are ct, st.
DVec3 Swept(const DVec3& q, double ct, double st) { return {q.x * ct - q.y * st, q.x * st + q.y * ct, q.z}; }

}  // namespace

Quadric::ProfileSetup Quadric::Setup() const {
  ProfileSetup s;
  if (kind == QuadricKind::Sphere) {  // a radius, b zmin, c zmax
    s.phiMin = std::asin(std::clamp(b / a, -1.0, 1.0));
    s.phiMax = std::asin(std::clamp(c / a, -1.0, 1.0));
  }
  return s;
}

Quadric::ProfilePoint Quadric::Profile(const ProfileSetup& s, double v) const {
  switch (kind) {
    case QuadricKind::Sphere: {  // a radius, b zmin, c zmax
      const double dPhi = s.phiMax - s.phiMin, phi = s.phiMin + v * dPhi;
      const double cp = std::cos(phi), sp = std::sin(phi);
      return {{a * cp, 0, a * sp}, {-a * sp * dPhi, 0, a * cp * dPhi}};
    }
    case QuadricKind::Cylinder:  // a radius, b zmin, c zmax
      return {{a, 0, b + v * (c - b)}, {0, 0, c - b}};
    case QuadricKind::Cone:  // a height, b radius
      return {{b * (1 - v), 0, v * a}, {-b, 0, a}};
    case QuadricKind::Disk:  // a height, b radius
      return {{b * (1 - v), 0, a}, {-b, 0, 0}};
    case QuadricKind::Paraboloid: {  // a rmax, b zmin, c zmax
      const double z = b + v * (c - b);
      const double q = c > 0 ? std::max(0.0, z / c) : 0;
      const double r = a * std::sqrt(q);
      // dr/dz = a / (2 sqrt(z c)): infinite at the apex, where the radius
      // (and so dPdu) vanishes and the dicer takes the normal just inside.
      const double drdz = q > 0 ? a / (2 * c * std::sqrt(q)) : 0;
      return {{r, 0, z}, {drdz * (c - b), 0, c - b}};
    }
    case QuadricKind::Hyperboloid:
      return {p1 + v * (p2 - p1), p2 - p1};
    case QuadricKind::Torus: {  // a major, b minor, c phimin, d phimax (radians)
      const double dPhi = d - c, phi = c + v * dPhi;
      const double cp = std::cos(phi), sp = std::sin(phi);
      return {{a + b * cp, 0, b * sp}, {-b * sp * dPhi, 0, b * cp * dPhi}};
    }
  }
  return {};
}

DVec3 Quadric::Eval(double u, double v) const {
  const double theta = u * thetaMax;
  return Swept(Profile(Setup(), v).p, std::cos(theta), std::sin(theta));
}

void Quadric::Derivatives(double u, double v, DVec3& dPdu, DVec3& dPdv) const {
  const double theta = u * thetaMax, ct = std::cos(theta), st = std::sin(theta);
  const ProfilePoint q = Profile(Setup(), v);
  // d/du of the rotation by u * thetamax is thetamax times a quarter turn.
  dPdu = thetaMax * DVec3(-q.p.x * st - q.p.y * ct, q.p.x * ct - q.p.y * st, 0);
  dPdv = Swept(q.dp, ct, st);
}

void Quadric::EvalLattice(double ua, double ub, int nu, double va, double vb, int nv, DVec3* P, DVec3* dPdu,
                          DVec3* dPdv) const {
  // The same parameters and arithmetic as Eval at each point.
  thread_local std::vector<double> ct, st;
  ct.resize(size_t(nu)), st.resize(size_t(nu));
  for (int i = 0; i < nu; ++i) {
    const double theta = (ua + (ub - ua) * i / (nu - 1)) * thetaMax;
    ct[size_t(i)] = std::cos(theta), st[size_t(i)] = std::sin(theta);
  }
  const ProfileSetup s = Setup();
  for (int j = 0; j < nv; ++j) {
    const ProfilePoint q = Profile(s, va + (vb - va) * j / (nv - 1));
    const size_t row = size_t(j) * size_t(nu);
    for (int i = 0; i < nu; ++i) {
      const double c = ct[size_t(i)], sn = st[size_t(i)];
      P[row + size_t(i)] = Swept(q.p, c, sn);
      if (dPdu) dPdu[row + size_t(i)] = thetaMax * DVec3(-q.p.x * sn - q.p.y * c, q.p.x * c - q.p.y * sn, 0);
      if (dPdv) dPdv[row + size_t(i)] = Swept(q.dp, c, sn);
    }
  }
}

}  // namespace shl::reyes
