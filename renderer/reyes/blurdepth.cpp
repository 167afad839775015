#include "renderer/reyes/blurdepth.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shl::reyes {
namespace {

constexpr double kEpsilon = 0x1p-24;  // float's unit roundoff

// The least lower bound on the sum of the float weights of triangle (a, b,
// c) of the quad over every lens point, as 1 - delta; delta < 0 when none.
// The corners move with the lens by k_c * l: apart from the common move
// (which keeps the shape) by at most `wobble` each (the spread of the k_c,
// plus the rounding of the moved corners to float).
double WeightSumDeficit(const double p[4][2], int a, int b, int c, double wobble) {
  const double ux = p[b][0] - p[a][0], uy = p[b][1] - p[a][1];
  const double vx = p[c][0] - p[a][0], vy = p[c][1] - p[a][1];
  const double wx = p[c][0] - p[b][0], wy = p[c][1] - p[b][1];
  const double lu = std::sqrt(ux * ux + uy * uy), lv = std::sqrt(vx * vx + vy * vy), lw = std::sqrt(wx * wx + wy * wy);
  // Twice the area, at least, over the lens: each edge vector moves by at
  // most 2 * wobble.
  const double area2 = std::abs(ux * vy - uy * vx) - 2 * wobble * (lu + lv) - 4 * wobble * wobble;
  const double edge = std::max({lu, lv, lw}) + 2 * wobble;
  if (!(area2 > 0)) return -1;
  // An edge function dx * (y - py) - dy * (x - px) is off by at most about
  // 4 eps times the sum of the products' sizes, each at most edge^2 (the
  // sample lies in the triangle): the three numerators and the
  // denominators together by 32 eps edge^2 against the area; twice that,
  // and the roundings of the divisions and the depth's sum, for margin.
  return 64 * kEpsilon * edge * edge / area2 + 16 * kEpsilon;
}

}  // namespace

float QuadDepthFloor(const double p[4][2], const double k[4][2], const float z[4], double bend) {
  constexpr float kNone = -std::numeric_limits<float>::infinity();
  double wobble = 0, magnitude = 0;
  for (int axis = 0; axis < 2; ++axis) {
    double lo = k[0][axis], hi = lo;
    for (int c = 1; c < 4; ++c) lo = std::min(lo, k[c][axis]), hi = std::max(hi, k[c][axis]);
    for (int c = 0; c < 4; ++c) magnitude = std::max(magnitude, std::abs(p[c][axis]) + std::abs(k[c][axis]));
    wobble = std::max(wobble, 0.5 * (hi - lo));
  }
  // Both axes' spread, the bend, and float's rounding of the moved corners.
  wobble = wobble * std::sqrt(2.0) + std::abs(bend) * std::sqrt(2.0) + 4 * kEpsilon * magnitude + 1e-30;
  const double first = WeightSumDeficit(p, 0, 1, 2, wobble), second = WeightSumDeficit(p, 0, 2, 3, wobble);
  const double deficit = std::max(first, second);
  const float zMin = std::min(std::min(z[0], z[1]), std::min(z[2], z[3]));
  if (first < 0 || second < 0 || !(deficit < 0.5) || !(zMin > 0)) return kNone;
  return std::nextafter(float(double(zMin) * (1 - deficit)), kNone);
}

}  // namespace shl::reyes
