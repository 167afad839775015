#include "renderer/reyes/stitch.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "renderer/reyes/displacement.h"
#include "renderer/reyes/motion.h"
#include "renderer/reyes/patchedges.h"

namespace shl::reyes {
namespace {

// A polyline segment is halved while it is longer than this many
// micropolygon sides on screen (or a quarter of a grid's side, whichever
// is less: pieces are seldom shorter than that along a side, and a
// segment longer than the piece has ends the piece does not hold)...
constexpr double kLongSegment = 4;
// ...or longer than one side and bent by more than this fraction of one
// (its midpoint that far off its chord), so that where a line turns on
// screen (around a silhouette) it keeps the grid's own resolution.
constexpr double kBentSegment = 0.01;
// Halvings of a line at most (binary fractions stay exact far beyond it).
constexpr int kMaxDepth = 40;

// Parameter point of the line at t.
void LinePoint(bool alongU, double at, double t, double* u, double* v) {
  *u = alongU ? t : at;
  *v = alongU ? at : t;
}

struct LineWalker {
  const ParametricSurface& s;
  const PieceRates& r;
  bool alongU;
  double at, lo, hi;
  std::vector<std::pair<double, double>>& out;
  std::vector<PieceRates::WalkNode>& nodes;  // the line's halvings so far (PieceRates::walks)
  // --- cracks: walk this border curve in its own parameter instead.
  const EdgeCurve* curve = nullptr;

  glm::dvec2 Raster(double t) const {
    double u, v;
    LinePoint(alongU, at, t, &u, &v);
    const DVec3 q = r.camera.ToClampedRaster(s.cameraFromObject.Point(curve ? curve->Eval(t) : s.Eval(u, v)));
    return {q.x, q.y};
  }

  // Node k's halving decided (its midpoint projected) the first time a walk reaches it.
  void Decide(size_t k, int depth) const {
    const double a = nodes[k].a, b = nodes[k].b;
    const glm::dvec2 pa(nodes[k].pa[0], nodes[k].pa[1]), pb(nodes[k].pb[0], nodes[k].pb[1]);
    // The midpoint as ParametricSurface::Split cuts, so that both agree to
    // the last bit.
    const double m = a + (b - a) * 0.5;
    const glm::dvec2 pm = Raster(m);
    const double len = glm::length(pm - pa) + glm::length(pb - pm);
    const glm::dvec2 chord = pb - pa;
    const double chordLen = glm::length(chord);
    const double bend = chordLen > 0 ? std::abs(chord.x * (pm.y - pa.y) - chord.y * (pm.x - pa.x)) / chordLen
                                     : glm::length(pm - pa);
    const double side = curve ? r.borderSide : r.microSide;
    const double longSegment = curve ? r.borderLongSegment : r.longSegment;
    const bool halve = depth < kMaxDepth && (len > longSegment || (len > side && bend > kBentSegment * side));
    if (!halve) {
      nodes[k].firstChild = -1;
      return;
    }
    nodes[k].firstChild = int(nodes.size());
    nodes.push_back({a, m, {pa.x, pa.y}, {pm.x, pm.y}});
    nodes.push_back({m, b, {pm.x, pm.y}, {pb.x, pb.y}});
  }

  void Walk(size_t k, int depth) const {
    if (nodes[k].b <= lo || nodes[k].a >= hi) return;
    if (nodes[k].firstChild == -2) Decide(k, depth);
    const int child = nodes[k].firstChild;
    if (child < 0) {
      out.emplace_back(nodes[k].a, nodes[k].b);
      return;
    }
    Walk(size_t(child), depth + 1);
    Walk(size_t(child) + 1, depth + 1);
  }
};

// Index of parameter t among n vertices over [lo, hi], or -1 when t is not
// one of them.
int VertexIndex(double t, double lo, double hi, int n) {
  const double x = (t - lo) / (hi - lo) * (n - 1);
  const double k = std::round(x);
  return std::abs(x - k) < 1e-6 && k >= 0 && k <= n - 1 ? int(k) : -1;
}

}  // namespace

std::shared_ptr<const PieceRates> MakePieceRates(const ParametricSurface& s, const Camera& camera, double microSide,
                                                int gridSize) {
  auto r = std::make_shared<PieceRates>(camera);
  r->microSide = microSide;
  const double segmentSides = std::clamp(0.25 * std::sqrt(double(gridSize)), 1.0, kLongSegment);
  r->longSegment = microSide * segmentSides;
  r->borderSide = s.attributes ? std::sqrt(std::max(double(s.attributes->shadingRate), 1e-4)) : microSide;
  r->borderLongSegment = r->borderSide * segmentSides;
  r->u0 = s.u0, r->u1 = s.u1, r->v0 = s.v0, r->v1 = s.v1;
  // A seam: the two end lines of one parameter are the same curve (checked
  // at three points, against the distance to the middle of the range).
  auto closed = [&](bool inU) {
    for (double f : {0.25, 0.5, 0.75}) {
      double ua, va, ub, vb, um, vm;
      const double at = inU ? s.v0 + (s.v1 - s.v0) * f : s.u0 + (s.u1 - s.u0) * f;
      LinePoint(inU, at, inU ? s.u0 : s.v0, &ua, &va);
      LinePoint(inU, at, inU ? s.u1 : s.v1, &ub, &vb);
      LinePoint(inU, at, inU ? 0.5 * (s.u0 + s.u1) : 0.5 * (s.v0 + s.v1), &um, &vm);
      const DVec3 a = s.Eval(ua, va), b = s.Eval(ub, vb);
      const double scale = glm::length(s.Eval(um, vm) - a);
      if (!(scale > 0) || glm::length(b - a) > 1e-6 * scale) return false;
    }
    return true;
  };
  r->seamU = closed(true), r->seamV = closed(false);
  EdgeCurve border;
  r->stitchBorders = s.BoundaryCurve(true, 0, border);
  // The displacement bound in pixels, at the surface's nearest depth.
  const DVec3 pad = s.attributes ? DisplacementPad(*s.attributes, s.cameraFromObject) : DVec3(0);
  if (pad.x > 0 || pad.y > 0) {
    const Box b = s.CameraBound();
    const double perUnit = (camera.perspective ? camera.focal / std::max(b.lo.z, 1e-6) : 1) * camera.xRes /
                           (camera.screen[1] - camera.screen[0]);
    r->offscreen = std::min(std::max(pad.x, pad.y) * perUnit, 1e4);
  }
  return r;
}

bool SharedLine(const PieceRates& r, bool alongU, double at) {
  // A line along u sits at a v: shared inside (v0, v1), or on a v seam.
  const double lo = alongU ? r.v0 : r.u0, hi = alongU ? r.v1 : r.u1;
  const bool seam = alongU ? r.seamV : r.seamU;
  return (at > lo && at < hi) || (seam && (at == lo || at == hi)) || (r.stitchBorders && (at == 0 || at == 1));
}

void EdgeSegments(const ParametricSurface& s, const PieceRates& r, bool alongU, double at, double lo, double hi,
                  std::vector<std::pair<double, double>>& out) {
  out.clear();
  EdgeCurve border;
  if (r.stitchBorders && (at == 0 || at == 1) && s.BoundaryCurve(alongU, at, border)) {
    // --- cracks: the border's polyline over the whole curve, mapped back
    // to this surface's parameter (exact: binary fractions of [0, 1]).
    // Walked afresh (the halvings kept in r are the surface's own lines').
    const double clo = std::min(border.FromSurface(lo), border.FromSurface(hi));
    const double chi = std::max(border.FromSurface(lo), border.FromSurface(hi));
    std::vector<PieceRates::WalkNode> fresh;
    const LineWalker walker{s, r, alongU, at, clo, chi, out, fresh, &border};
    const glm::dvec2 pa = walker.Raster(0), pb = walker.Raster(1);
    fresh.push_back({0, 1, {pa.x, pa.y}, {pb.x, pb.y}});
    walker.Walk(0, 0);
    if (border.reversed) {
      for (auto& [a, b] : out) std::tie(a, b) = std::pair(1 - b, 1 - a);
      std::reverse(out.begin(), out.end());
    }
    return;
  }
  std::lock_guard<std::mutex> lock(r.walkMutex);
  std::vector<PieceRates::WalkNode>& nodes = r.walks[{alongU, at}];
  const LineWalker walker{s, r, alongU, at, lo, hi, out, nodes};
  if (nodes.empty()) {
    const double a = alongU ? r.u0 : r.v0, b = alongU ? r.u1 : r.v1;
    const glm::dvec2 pa = walker.Raster(a), pb = walker.Raster(b);
    nodes.push_back({a, b, {pa.x, pa.y}, {pb.x, pb.y}});
  }
  walker.Walk(0, 0);
}

int EdgeMultiple(const ParametricSurface& s, const PieceRates& r, bool alongU) {
  const double lo = alongU ? s.u0 : s.v0, hi = alongU ? s.u1 : s.v1;
  std::vector<std::pair<double, double>> segs;
  double multiple = 1;
  for (double at : {alongU ? s.v0 : s.u0, alongU ? s.v1 : s.u1}) {
    if (!SharedLine(r, alongU, at)) continue;
    EdgeSegments(s, r, alongU, at, lo, hi, segs);
    for (const auto& [a, b] : segs)
      if (a >= lo && b <= hi) multiple = std::max(multiple, std::round((hi - lo) / (b - a)));
  }
  return int(std::min(multiple, 1e6));
}

void StitchEdges(const ParametricSurface& s, const PieceRates& r, int nu, int nv, std::vector<float>& P,
                 size_t key) {
  std::vector<std::pair<double, double>> segs;
  for (int side = 0; side < 4; ++side) {
    // 0: v = v0, 1: v = v1 (along u); 2: u = u0, 3: u = u1 (along v).
    const bool alongU = side < 2;
    const double at = side == 0 ? s.v0 : side == 1 ? s.v1 : side == 2 ? s.u0 : s.u1;
    if (!SharedLine(r, alongU, at)) continue;
    const double lo = alongU ? s.u0 : s.v0, hi = alongU ? s.u1 : s.v1;
    const int n = alongU ? nu : nv;
    auto index = [&](int k) {
      const int i = alongU ? k : (side == 3 ? nu - 1 : 0), j = alongU ? (side == 1 ? nv - 1 : 0) : k;
      return size_t(j) * size_t(nu) + size_t(i);
    };
    EdgeSegments(s, r, alongU, at, lo, hi, segs);
    for (const auto& [a, b] : segs) {
      // The segment's ends: this grid's (shaded) points where they are
      // its vertices, else the surface's (a segment reaching beyond the
      // piece: exact for undisplaced surfaces only).
      const int ka = VertexIndex(a, lo, hi, n), kb = VertexIndex(b, lo, hi, n);
      auto end = [&](double t, int k) {
        if (k >= 0) {
          const size_t i = index(k);
          return DVec3(P[i * 3], P[i * 3 + 1], P[i * 3 + 2]);
        }
        double u, v;
        LinePoint(alongU, at, t, &u, &v);
        return MotionKeyPoint(s, key, u, v);
      };
      const DVec3 pa = end(a, ka), pb = end(b, kb);
      // Vertices strictly between the ends; corners stay.
      const int first = std::max(1, int(std::floor((a - lo) / (hi - lo) * (n - 1))) + 1);
      const int last = std::min(n - 2, int(std::ceil((b - lo) / (hi - lo) * (n - 1))) - 1);
      for (int k = first; k <= last; ++k) {
        if (k == ka || k == kb) continue;
        const double t = lo + (hi - lo) * k / (n - 1);
        if (t <= a || t >= b) continue;
        const double f = ka >= 0 && kb >= 0 ? double(k - ka) / double(kb - ka) : (t - a) / (b - a);
        const DVec3 p = (1 - f) * pa + f * pb;
        const size_t ik = index(k);
        for (int c = 0; c < 3; ++c) P[ik * 3 + c] = float(p[c]);
      }
    }
  }
}

}  // namespace shl::reyes
