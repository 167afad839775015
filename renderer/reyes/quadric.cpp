#include "renderer/reyes/quadric.h"

#include <algorithm>
#include <cmath>

namespace shl::reyes {

DVec3 Quadric::Eval(double u, double v) const {
  const double theta = u * thetaMax, ct = std::cos(theta), st = std::sin(theta);
  switch (kind) {
    case QuadricKind::Sphere: {  // a radius, b zmin, c zmax
      const double r = a;
      const double phiMin = std::asin(std::clamp(b / r, -1.0, 1.0));
      const double phiMax = std::asin(std::clamp(c / r, -1.0, 1.0));
      const double phi = phiMin + v * (phiMax - phiMin);
      return {r * ct * std::cos(phi), r * st * std::cos(phi), r * std::sin(phi)};
    }
    case QuadricKind::Cylinder:  // a radius, b zmin, c zmax
      return {a * ct, a * st, b + v * (c - b)};
    case QuadricKind::Cone: {  // a height, b radius
      const double r = b * (1 - v);
      return {r * ct, r * st, v * a};
    }
    case QuadricKind::Disk: {  // a height, b radius
      const double r = b * (1 - v);
      return {r * ct, r * st, a};
    }
    case QuadricKind::Paraboloid: {  // a rmax, b zmin, c zmax
      const double z = b + v * (c - b);
      const double r = c > 0 ? a * std::sqrt(std::max(0.0, z / c)) : 0;
      return {r * ct, r * st, z};
    }
    case QuadricKind::Hyperboloid: {
      const DVec3 p = p1 + v * (p2 - p1);
      return {p.x * ct - p.y * st, p.x * st + p.y * ct, p.z};
    }
    case QuadricKind::Torus: {  // a major, b minor, c phimin, d phimax (radians)
      const double phi = c + v * (d - c);
      const double r = a + b * std::cos(phi);
      return {r * ct, r * st, b * std::sin(phi)};
    }
  }
  return {};
}

}  // namespace shl::reyes
