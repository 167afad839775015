#include "renderer/reyes/triangulate.h"

#include <algorithm>
#include <cmath>

namespace shl::reyes {
namespace {

struct V2 {
  double x = 0, y = 0;
};

// Twice the signed area of triangle abc: positive when counter-clockwise.
double Cross(const V2& a, const V2& b, const V2& c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

bool Same(const V2& a, const V2& b, double eps) { return std::abs(a.x - b.x) <= eps && std::abs(a.y - b.y) <= eps; }

// Newell's normal: the best-fit plane's normal of a closed loop, its
// length twice the loop's area, pointing by the right-hand rule.
DVec3 NewellNormal(const DVec3* p, int n) {
  DVec3 nrm(0);
  for (int i = 0; i < n; ++i) {
    const DVec3& a = p[i];
    const DVec3& b = p[(i + 1) % n];
    nrm.x += (a.y - b.y) * (a.z + b.z);
    nrm.y += (a.z - b.z) * (a.x + b.x);
    nrm.z += (a.x - b.x) * (a.y + b.y);
  }
  return nrm;
}

// A frame of the plane with normal n: (u, v, n) right-handed, so a loop
// wound counter-clockwise about n is counter-clockwise in (u, v).
void PlaneAxes(const DVec3& n, DVec3& u, DVec3& v) {
  const DVec3 a = std::abs(n.x) < 0.6 ? DVec3(1, 0, 0) : DVec3(0, 1, 0);
  u = glm::normalize(glm::cross(a, n));
  v = glm::cross(n, u);
}

double SignedArea(const std::vector<V2>& p, const std::vector<int>& ring) {
  double a = 0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const V2& s = p[size_t(ring[i])];
    const V2& t = p[size_t(ring[(i + 1) % ring.size()])];
    a += s.x * t.y - t.x * s.y;
  }
  return 0.5 * a;
}

// Splices hole (wound clockwise) into ring (counter-clockwise) through a
// bridge from the hole's rightmost vertex M to a vertex of ring it sees
// (Eberly, "Triangulation by Ear Clipping", section 3): the ring then runs
// ..., P, M, around the hole, M, P, ...
void BridgeHole(const std::vector<V2>& p, std::vector<int>& ring, const std::vector<int>& hole, double eps) {
  size_t mi = 0;
  for (size_t i = 1; i < hole.size(); ++i)
    if (p[size_t(hole[i])].x > p[size_t(hole[mi])].x) mi = i;
  const V2 M = p[size_t(hole[mi])];
  // The nearest edge the ray from M towards +x hits.
  long best = -1;
  double bestX = 1e300;
  for (size_t i = 0; i < ring.size(); ++i) {
    const V2& a = p[size_t(ring[i])];
    const V2& b = p[size_t(ring[(i + 1) % ring.size()])];
    if ((a.y > M.y) == (b.y > M.y)) continue;
    const double x = a.x + (M.y - a.y) * (b.x - a.x) / (b.y - a.y);
    if (x >= M.x - eps && x < bestX) bestX = x, best = long(i);
  }
  size_t at = 0;  // ring position of the bridge's other end
  if (best < 0) {
    // Outside the boundary (bad input): bridge to the nearest vertex.
    double d = 1e300;
    for (size_t i = 0; i < ring.size(); ++i) {
      const V2& q = p[size_t(ring[i])];
      const double di = (q.x - M.x) * (q.x - M.x) + (q.y - M.y) * (q.y - M.y);
      if (di < d) d = di, at = i;
    }
  } else {
    const size_t ia = size_t(best), ib = (size_t(best) + 1) % ring.size();
    const V2 I{bestX, M.y};
    at = p[size_t(ring[ia])].x >= p[size_t(ring[ib])].x ? ia : ib;
    const V2 P = p[size_t(ring[at])];
    if (!Same(I, P, eps) && !Same(I, M, eps)) {  // (a hole touching the edge sees both its ends)
      // Vertices inside triangle M, I, P hide P: take the one closest in
      // angle to the ray (then in distance), which M sees.
      const double orient = Cross(M, I, P) >= 0 ? 1 : -1;
      double bestTan = 1e300, bestDist = 1e300;
      for (size_t i = 0; i < ring.size(); ++i) {
        const V2& q = p[size_t(ring[i])];
        if (Same(q, P, eps) || q.x < M.x) continue;
        if (orient * Cross(M, I, q) < -eps || orient * Cross(I, P, q) < -eps || orient * Cross(P, M, q) < -eps)
          continue;
        const double dx = q.x - M.x, dy = std::abs(q.y - M.y);
        const double tan = dx > 0 ? dy / dx : 1e300;
        const double dist = dx * dx + dy * dy;
        if (tan < bestTan - 1e-12 || (tan <= bestTan + 1e-12 && dist < bestDist)) bestTan = tan, bestDist = dist, at = i;
      }
    }
  }
  std::vector<int> spliced;
  spliced.reserve(ring.size() + hole.size() + 2);
  spliced.insert(spliced.end(), ring.begin(), ring.begin() + long(at) + 1);
  for (size_t k = 0; k <= hole.size(); ++k) spliced.push_back(hole[(mi + k) % hole.size()]);
  spliced.insert(spliced.end(), ring.begin() + long(at), ring.end());
  ring = std::move(spliced);
}

// Ear clipping of a counter-clockwise ring. Every pass removes one vertex,
// so it ends; where no clean ear exists (collinear runs, self-touching or
// crossing input) it drops a flat vertex or clips the most convex one.
void ClipEars(const std::vector<V2>& p, std::vector<int> ring, double eps, std::vector<std::array<int, 3>>& tris) {
  size_t start = 0;
  while (ring.size() >= 3) {
    const size_t n = ring.size();
    if (n == 3) {
      if (Cross(p[size_t(ring[0])], p[size_t(ring[1])], p[size_t(ring[2])]) > eps)
        tris.push_back({ring[0], ring[1], ring[2]});
      return;
    }
    long ear = -1, flat = -1, convex = -1;
    double convexArea = 0;
    for (size_t k = 0; k < n && ear < 0; ++k) {
      const size_t i = (start + k) % n, ip = (i + n - 1) % n, in = (i + 1) % n;
      const V2 &a = p[size_t(ring[ip])], &b = p[size_t(ring[i])], &c = p[size_t(ring[in])];
      const double cr = Cross(a, b, c);
      if (cr <= eps) {
        // A spike (collinear, doubling back) adds nothing: drop it.
        if (std::abs(cr) <= eps && flat < 0) flat = long(i);
        continue;
      }
      if (cr > convexArea) convexArea = cr, convex = long(i);
      bool empty = true;
      for (size_t m = 0; m < n && empty; ++m) {
        if (m == i || m == ip || m == in) continue;
        const V2& q = p[size_t(ring[m])];
        if (Same(q, a, eps) || Same(q, b, eps) || Same(q, c, eps)) continue;
        if (Cross(a, b, q) >= -eps && Cross(b, c, q) >= -eps && Cross(c, a, q) >= -eps) empty = false;
      }
      if (empty) ear = long(i);
    }
    const long pick = ear >= 0 ? ear : flat >= 0 ? flat : convex;
    if (pick < 0) return;  // nothing convex is left: the rest has no area this way round
    const size_t i = size_t(pick);
    if (ear >= 0 || flat < 0) tris.push_back({ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]});
    ring.erase(ring.begin() + long(i));
    start = i == 0 ? 0 : i - 1;  // neighbours of the cut are the likeliest next ears
  }
}

}  // namespace

bool TriangulateLoops(const std::vector<DVec3>& pts, const std::vector<int>& loopSizes,
                      std::vector<std::array<int, 3>>& tris) {
  if (loopSizes.empty() || loopSizes[0] < 3) return false;
  size_t total = 0;
  for (int s : loopSizes) {
    if (s < 0) return false;
    total += size_t(s);
  }
  if (total > pts.size()) return false;
  for (size_t i = 0; i < total; ++i)
    if (!std::isfinite(pts[i].x) || !std::isfinite(pts[i].y) || !std::isfinite(pts[i].z)) return false;
  const DVec3 normal = NewellNormal(pts.data(), loopSizes[0]);
  DVec3 lo(1e300), hi(-1e300);
  for (size_t i = 0; i < total; ++i) lo = glm::min(lo, pts[i]), hi = glm::max(hi, pts[i]);
  const double extent = glm::length(hi - lo);
  const double len = glm::length(normal);
  if (!(extent > 0) || !(len > 1e-12 * extent * extent)) return false;
  DVec3 ax, ay;
  PlaneAxes(normal / len, ax, ay);
  std::vector<V2> p(total);
  for (size_t i = 0; i < total; ++i) p[i] = V2{glm::dot(pts[i], ax), glm::dot(pts[i], ay)};
  const double eps = 1e-12 * extent;         // coincidence of coordinates
  const double areaEps = 1e-12 * extent * extent;  // of twice a triangle's area

  // Loops without repeated consecutive points.
  std::vector<std::vector<int>> loops;
  size_t base = 0;
  for (int s : loopSizes) {
    std::vector<int> loop;
    for (int k = 0; k < s; ++k) {
      const int idx = int(base) + k;
      if (loop.empty() || !Same(p[size_t(loop.back())], p[size_t(idx)], eps)) loop.push_back(idx);
    }
    while (loop.size() > 1 && Same(p[size_t(loop.back())], p[size_t(loop.front())], eps)) loop.pop_back();
    base += size_t(s);
    if (loops.empty() && loop.size() < 3) return false;
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  std::vector<int> ring = loops[0];
  if (SignedArea(p, ring) < 0) std::reverse(ring.begin(), ring.end());  // a figure-eight's net winding
  // Holes clockwise, rightmost first (each bridge then stays clear of the
  // holes still to come).
  std::vector<std::vector<int>> holes(loops.begin() + 1, loops.end());
  for (auto& h : holes)
    if (SignedArea(p, h) > 0) std::reverse(h.begin(), h.end());
  auto maxX = [&](const std::vector<int>& h) {
    double m = -1e300;
    for (int i : h) m = std::max(m, p[size_t(i)].x);
    return m;
  };
  std::sort(holes.begin(), holes.end(), [&](const auto& a, const auto& b) { return maxX(a) > maxX(b); });
  for (const auto& h : holes) BridgeHole(p, ring, h, eps);
  const size_t before = tris.size();
  ClipEars(p, std::move(ring), areaEps, tris);
  return tris.size() > before;
}

bool IsConvexQuad(const DVec3 q[4]) {
  const DVec3 n = NewellNormal(q, 4);
  const double len = glm::length(n);
  if (!(len > 0)) return false;
  for (int i = 0; i < 4; ++i) {
    const DVec3 e1 = q[(i + 1) % 4] - q[i], e2 = q[(i + 2) % 4] - q[(i + 1) % 4];
    if (!(glm::dot(glm::cross(e1, e2), n) > 1e-12 * len * len)) return false;
  }
  return true;
}

}  // namespace shl::reyes
