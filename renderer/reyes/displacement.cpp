#include "renderer/reyes/displacement.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "renderer/reyes/motion.h"

namespace shl::reyes {
namespace {

DVec3 At(const std::vector<float>& a, int i) { return {a[size_t(i) * 3], a[size_t(i) * 3 + 1], a[size_t(i) * 3 + 2]}; }
void Put(std::vector<float>& a, int i, const DVec3& v) {
  a[size_t(i) * 3] = float(v.x), a[size_t(i) * 3 + 1] = float(v.y), a[size_t(i) * 3 + 2] = float(v.z);
}

// P's difference at point i towards its neighbour i + step: forward, or
// backward (P[i] - P[i + step]) for a step back on the last column or row.
DVec3 Diff(const Grid& g, int i, int step) {
  return step > 0 ? At(g.P, i + step) - At(g.P, i) : At(g.P, i) - At(g.P, i + step);
}

// dPdu x dPdv by grid differences at point i (column col, row row), as the
// shading VM's calculatenormal() computes it: a difference that collapses
// (below 1% of the other, as along a sphere's pole) is taken from the
// neighbouring row or column. The caller walks the grid by rows, so no
// point's row and column cost a division.
DVec3 DifferenceNormal(const Grid& g, int i, int col, int row) {
  const int su = col + 1 >= g.nu ? -1 : 1, sv = row + 1 >= g.nv ? -g.nu : g.nu;
  DVec3 pu = Diff(g, i, su), pv = Diff(g, i, sv);
  // Squared lengths: the same test (1% of the length is 1e-4 of its square) without two square roots per point.
  const double lu2 = glm::dot(pu, pu), lv2 = glm::dot(pv, pv);
  if (lu2 < 1e-4 * lv2) pu = Diff(g, i + sv, su);
  else if (lv2 < 1e-4 * lu2) pv = Diff(g, i + su, sv);
  return glm::cross(pu, pv);
}

// Calls f(i, DifferenceNormal at i) for every point, row by row.
template <typename F>
void ForDifferenceNormals(const Grid& g, F&& f) {
  for (int row = 0, i = 0; row < g.nv; ++row)
    for (int col = 0; col < g.nu; ++col, ++i) f(i, DifferenceNormal(g, i, col, row));
}

}  // namespace

DVec3 DisplacementPad(const Attributes& a, const Xform& cameraFromObject) {
  if (!(a.displacementBound > 0)) return DVec3(0);
  const Xform& m = a.boundInObject ? cameraFromObject : a.cameraFromBoundSpace;
  // Row-vector convention: camera axis k of a vector is sum_j v_j m(j, k).
  DVec3 pad;
  for (int k = 0; k < 3; ++k)
    pad[k] = a.displacementBound * std::sqrt(m(0, k) * m(0, k) + m(1, k) * m(1, k) + m(2, k) * m(2, k));
  return pad;
}

Box DisplacedBound(const Primitive& p) {
  Box b = MotionBound(p);
  if (b.Empty() || !p.attributes || !p.attributes->displacement) return b;
  const DVec3 pad = DisplacementPad(*p.attributes, p.cameraFromObject);
  b.lo -= pad, b.hi += pad;
  return b;
}

float NormalSign(const Grid& g) {
  if (g.nu < 2 || g.nv < 2) return 1;  // a row of points has no differences across it
  double sum = 0;
  ForDifferenceNormals(g, [&](int i, const DVec3& n) { sum += glm::dot(n, At(g.Ng, i)); });
  return sum < 0 ? -1.f : 1.f;
}

void RecomputeNg(Grid& g, float sign) {
  if (g.nu < 2 || g.nv < 2) return;
  ForDifferenceNormals(g, [&](int i, const DVec3& n) {
    const double len = glm::length(n);
    if (len > 0 && std::isfinite(len)) Put(g.Ng, i, n * (double(sign) / len));
  });
}

DVec3 ApplyDisplacement(Grid& g, float sign, const std::vector<float>& newP, const std::vector<float>& newN,
                        bool perspective) {
  const int n = g.Size();
  DVec3 moved(0);
  bool any = false;
  for (int i = 0; i < n; ++i) {
    const DVec3 d = glm::abs(At(newP, i) - At(g.P, i));
    moved = glm::max(moved, d);
    any = any || d != DVec3(0);
  }
  g.P = newP;
  if (any) RecomputeNg(g, sign);
  for (int i = 0; i < n; ++i) {
    const DVec3 p = At(g.P, i);
    Put(g.I, i, perspective ? p : DVec3(0, 0, p.z));
    // RISpec: a shader that moves P and does not set N gets the normal of
    // the moved surface. (g.N still holds point i's normal before the shader.)
    const bool setByShader = newN[size_t(i) * 3] != g.N[size_t(i) * 3] ||
                             newN[size_t(i) * 3 + 1] != g.N[size_t(i) * 3 + 1] ||
                             newN[size_t(i) * 3 + 2] != g.N[size_t(i) * 3 + 2];
    if (setByShader) Put(g.N, i, At(newN, i));
    else if (any) Put(g.N, i, At(g.Ng, i));
  }
  return moved;
}

void WarnBeyondBound(OnceWarnings& once, const std::string& shader, const DVec3& moved, const DVec3& pad) {
  // A little slack for rounding: a displacement exactly at the bound is fine.
  const double slack = 1e-4 * std::max({pad.x, pad.y, pad.z, 1e-6});
  if (moved.x <= pad.x + slack && moved.y <= pad.y + slack && moved.z <= pad.z + slack) return;
  if (!once.First("displacementbound " + shader)) return;
  char buf[160];
  std::snprintf(buf, sizeof buf, "moves points by up to %.3g along a camera axis, beyond its displacementbound (%.3g)",
                std::max({moved.x, moved.y, moved.z}), std::max({pad.x, pad.y, pad.z}));
  Report(Severity::Warning, {}, "Displacement \"" + shader + "\": " + buf + "; parts of it may be missing");
}

}  // namespace shl::reyes
