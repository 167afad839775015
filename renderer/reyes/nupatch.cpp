#include "renderer/reyes/nupatch.h"

#include <algorithm>
#include <cmath>

namespace shl::reyes {
namespace {

constexpr int kMaxOrder = 32;

// de Boor's algorithm in one direction: the point at t of the span
// [k[span], k[span+1]] of a B-spline of the given order whose control
// values are ctrl(span - order + 1 .. span).
template <class Ctrl>
glm::dvec4 DeBoor(const std::vector<double>& k, int order, int span, double t, Ctrl&& ctrl) {
  const int p = order - 1;
  glm::dvec4 d[kMaxOrder];
  for (int j = 0; j <= p; ++j) d[j] = ctrl(span - p + j);
  for (int r = 1; r <= p; ++r)
    for (int j = p; j >= r; --j) {
      const double lo = k[size_t(span - p + j)], hi = k[size_t(span + 1 + j - r)];
      const double a = hi > lo ? (t - lo) / (hi - lo) : 0;
      d[j] = (1 - a) * d[j - 1] + a * d[j];
    }
  return d[p];
}

// The tensor-product surface at (U, V) of the control values ctrl(i, j).
template <class Ctrl>
glm::dvec4 EvalNet(const NurbsNet& n, int uSpan, int vSpan, double U, double V, Ctrl&& ctrl) {
  return DeBoor(n.vKnot, n.vOrder, vSpan, V, [&](int j) {
    return DeBoor(n.uKnot, n.uOrder, uSpan, U, [&](int i) { return ctrl(i, j); });
  });
}

std::string Count(const char* what, size_t got, size_t want) {
  return std::string(what) + " has " + std::to_string(got) + " values, " + std::to_string(want) + " wanted";
}

PatchMeshResult Failed(std::string message) {
  PatchMeshResult r;
  r.error = std::move(message);
  return r;
}

}  // namespace

glm::dvec4 NuPatchSpan::EvalHomogeneous(double U, double V) const {
  return EvalNet(*net, uSpan, vSpan, U, V, [&](int i, int j) { return net->points[size_t(j) * net->nu + i]; });
}

DVec3 NuPatchSpan::Eval(double u, double v) const {
  const glm::dvec4 h = EvalHomogeneous(ua + (ub - ua) * u, va + (vb - va) * v);
  return h.w != 0 ? DVec3(h) / h.w : DVec3(h);
}

bool TrimLoops::Kept(double u, double v) const {
  bool inside = false;
  for (const auto& loop : loops)
    for (size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
      const glm::dvec2 &a = loop[i], &b = loop[j];
      if ((a.y > v) != (b.y > v) && u < a.x + (v - a.y) * (b.x - a.x) / (b.y - a.y)) inside = !inside;
    }
  return inside;
}

bool TrimLoops::Crosses(double u0, double u1, double v0, double v1) const {
  auto in = [&](const glm::dvec2& p) { return p.x >= u0 && p.x <= u1 && p.y >= v0 && p.y <= v1; };
  // Segment a-b against segment c-d (proper or touching intersection).
  auto meet = [](glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 d) {
    auto side = [](glm::dvec2 p, glm::dvec2 q, glm::dvec2 r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
    const double d1 = side(c, d, a), d2 = side(c, d, b), d3 = side(a, b, c), d4 = side(a, b, d);
    return ((d1 <= 0 && d2 >= 0) || (d1 >= 0 && d2 <= 0)) && ((d3 <= 0 && d4 >= 0) || (d3 >= 0 && d4 <= 0));
  };
  const glm::dvec2 c[4] = {{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}};
  for (const auto& loop : loops)
    for (size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
      const glm::dvec2 &a = loop[j], &b = loop[i];
      if (std::max(a.x, b.x) < u0 || std::min(a.x, b.x) > u1 || std::max(a.y, b.y) < v0 || std::min(a.y, b.y) > v1) continue;
      if (in(a) || in(b)) return true;
      for (int e = 0; e < 4; ++e)
        if (meet(a, b, c[e], c[(e + 1) % 4])) return true;
    }
  return false;
}

std::shared_ptr<const TrimLoops> MakeTrimLoops(ri::Ints nCurves, ri::Ints order, ri::Floats knot, ri::Floats min,
                                               ri::Floats max, ri::Ints n, ri::Floats u, ri::Floats v, ri::Floats w,
                                               std::string* error) {
  constexpr int kSamplesPerSpan = 16;
  auto trim = std::make_shared<TrimLoops>();
  size_t curve = 0, k = 0, cp = 0;  // next curve, knot, control point
  for (int count : nCurves) {
    std::vector<glm::dvec2> loop;
    for (int c = 0; c < count; ++c, ++curve) {
      if (curve >= order.size() || curve >= n.size() || curve >= min.size() || curve >= max.size()) {
        *error = "fewer orders, counts or ranges than curves";
        return nullptr;
      }
      const int o = order[curve], m = n[curve];
      if (o < 2 || o > kMaxOrder || m < o) {
        *error = "curve " + std::to_string(curve) + ": order " + std::to_string(o) + " and " + std::to_string(m) +
                 " points do not make a curve";
        return nullptr;
      }
      if (k + size_t(m + o) > knot.size() || cp + size_t(m) > u.size() || cp + size_t(m) > v.size() ||
          cp + size_t(m) > w.size()) {
        *error = "fewer knots or control points than the curves need";
        return nullptr;
      }
      const std::vector<double> kn(knot.begin() + long(k), knot.begin() + long(k + size_t(m + o)));
      for (size_t i = 1; i < kn.size(); ++i)
        if (!(kn[i] >= kn[i - 1])) {
          *error = "curve " + std::to_string(curve) + ": the knots must be non-decreasing";
          return nullptr;
        }
      const double lo = std::max(double(min[curve]), kn[size_t(o - 1)]), hi = std::min(double(max[curve]), kn[size_t(m)]);
      for (int span = o - 1; span < m; ++span) {
        const double a = std::max(lo, kn[size_t(span)]), b = std::min(hi, kn[size_t(span) + 1]);
        if (!(a < b)) continue;
        for (int s = 0; s < kSamplesPerSpan; ++s) {
          const double t = a + (b - a) * s / kSamplesPerSpan;
          const glm::dvec4 h = DeBoor(kn, o, span, t, [&](int i) {
            return glm::dvec4(u[cp + size_t(i)], v[cp + size_t(i)], w[cp + size_t(i)], 0);
          });
          if (h.z != 0) loop.emplace_back(h.x / h.z, h.y / h.z);
        }
      }
      k += size_t(m + o);
      cp += size_t(m);
    }
    if (loop.size() >= 3) trim->loops.push_back(std::move(loop));
  }
  return trim;
}

Box NuPatchSpan::CameraBound() const {
  if (trim) {
    double a, b, c, d;
    KnotRect(a, b, c, d);
    if ((OneMicropolygon() || !trim->Crosses(a, b, c, d)) && !trim->Kept(0.5 * (a + b), 0.5 * (c + d))) return Box{};
  }
  Box b;
  for (int j = vSpan - net->vOrder + 1; j <= vSpan; ++j)
    for (int i = uSpan - net->uOrder + 1; i <= uSpan; ++i) {
      const glm::dvec4& p = net->points[size_t(j) * net->nu + i];
      if (!(p.w > 0)) return ParametricSurface::CameraBound();  // no hull property: sample instead
      b.Add(cameraFromObject.Point(DVec3(p) / p.w));
    }
  return b;
}

bool NuPatchSpan::DiceSize(int gridSize, int* nu, int* nv, bool* splitU) const {
  if (trim && !OneMicropolygon()) {
    double a, b, c, d;
    KnotRect(a, b, c, d);
    if (trim->Crosses(a, b, c, d)) {
      *splitU = rateU * (u1 - u0) >= rateV * (v1 - v0);
      return false;
    }
  }
  return ParametricSurface::DiceSize(gridSize, nu, nv, splitU);
}

PatchMeshResult MakeNuPatch(int nu, int uOrder, ri::Floats uKnot, float uMin, float uMax, int nv, int vOrder,
                            ri::Floats vKnot, float vMin, float vMax, const ri::ParamList& params,
                            std::shared_ptr<const TrimLoops> trim) {
  PatchMeshResult res;
  if (uOrder < 2 || vOrder < 2 || uOrder > kMaxOrder || vOrder > kMaxOrder) {
    res.error = "orders " + std::to_string(uOrder) + " and " + std::to_string(vOrder) + " must be in 2.." +
                std::to_string(kMaxOrder);
    return res;
  }
  if (nu < uOrder || nv < vOrder) {
    res.error = "nu " + std::to_string(nu) + " and nv " + std::to_string(nv) + " must be at least the orders";
    return res;
  }
  if (uKnot.size() != size_t(nu + uOrder)) return Failed(Count("uknot", uKnot.size(), size_t(nu + uOrder)));
  if (vKnot.size() != size_t(nv + vOrder)) return Failed(Count("vknot", vKnot.size(), size_t(nv + vOrder)));
  auto net = std::make_shared<NurbsNet>();
  net->nu = nu, net->nv = nv, net->uOrder = uOrder, net->vOrder = vOrder;
  net->uKnot.assign(uKnot.begin(), uKnot.end());
  net->vKnot.assign(vKnot.begin(), vKnot.end());
  for (const auto* k : {&net->uKnot, &net->vKnot})
    for (size_t i = 0; i < k->size(); ++i)
      if (!std::isfinite((*k)[i]) || (i > 0 && (*k)[i] < (*k)[i - 1])) {
        res.error = "the knots must be finite and non-decreasing";
        return res;
      }
  const size_t nPoints = size_t(nu) * size_t(nv);
  if (const ri::Param* Pw = params.Find("Pw")) {
    if (Pw->floats.size() != nPoints * 4) return Failed(Count("\"Pw\"", Pw->floats.size(), nPoints * 4));
    net->points.resize(nPoints);
    for (size_t i = 0; i < nPoints; ++i)
      net->points[i] = glm::dvec4(Pw->floats[i * 4], Pw->floats[i * 4 + 1], Pw->floats[i * 4 + 2], Pw->floats[i * 4 + 3]);
  } else if (const ri::Param* P = params.Find("P")) {
    if (P->floats.size() != nPoints * 3) return Failed(Count("\"P\"", P->floats.size(), nPoints * 3));
    net->points.resize(nPoints);
    for (size_t i = 0; i < nPoints; ++i) net->points[i] = glm::dvec4(P->floats[i * 3], P->floats[i * 3 + 1], P->floats[i * 3 + 2], 1);
  } else {
    res.error = "needs \"P\" or \"Pw\"";
    return res;
  }
  for (const glm::dvec4& p : net->points)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.w)) {
      res.error = "a control point is not finite";
      return res;
    }
  // The surface is defined over [k[order-1], k[n]]; umin..umax within it.
  const double uLo = std::max(double(uMin), net->uKnot[size_t(uOrder - 1)]), uHi = std::min(double(uMax), net->uKnot[size_t(nu)]);
  const double vLo = std::max(double(vMin), net->vKnot[size_t(vOrder - 1)]), vHi = std::min(double(vMax), net->vKnot[size_t(nv)]);
  if (!(uLo < uHi) || !(vLo < vHi)) {
    res.error = "umin..umax and vmin..vmax leave no part of the knot range";
    return res;
  }
  const int uSegments = nu - uOrder + 1, vSegments = nv - vOrder + 1;
  const size_t nVarying = size_t(uSegments + 1) * size_t(vSegments + 1), nUniform = size_t(uSegments) * vSegments;
  for (const ri::Param& p : params) {
    if (p.name == "P" || p.name == "Pw" || p.floats.empty()) continue;
    const size_t comps = size_t(p.decl.ValuesPerElement());
    size_t want = 0;
    switch (p.decl.storage) {
      case ri::StorageClass::Vertex: want = nPoints; break;
      case ri::StorageClass::Uniform: want = nUniform; break;
      case ri::StorageClass::Constant: continue;
      default: want = nVarying;
    }
    if (p.floats.size() != want * comps) return Failed(Count(("\"" + p.name + "\"").c_str(), p.floats.size(), want * comps));
  }
  std::shared_ptr<const NurbsNet> shared = net;
  for (int vs = vOrder - 1; vs < nv; ++vs)
    for (int us = uOrder - 1; us < nu; ++us) {
      const double ua = std::max(uLo, net->uKnot[size_t(us)]), ub = std::min(uHi, net->uKnot[size_t(us) + 1]);
      const double va = std::max(vLo, net->vKnot[size_t(vs)]), vb = std::min(vHi, net->vKnot[size_t(vs) + 1]);
      if (!(ua < ub) || !(va < vb)) continue;
      auto span = std::make_unique<NuPatchSpan>();
      span->net = shared;
      if (trim && !trim->loops.empty()) span->trim = trim;
      span->uSpan = us, span->vSpan = vs;
      span->ua = ua, span->ub = ub, span->va = va, span->vb = vb;
      span->shownU0 = ua, span->shownU1 = ub, span->shownV0 = va, span->shownV1 = vb;  // u, v: the knot parameters
      const int su = us - (uOrder - 1), sv = vs - (vOrder - 1);
      const int varying[4] = {su + sv * (uSegments + 1), su + 1 + sv * (uSegments + 1), su + (sv + 1) * (uSegments + 1),
                              su + 1 + (sv + 1) * (uSegments + 1)};
      std::vector<PrimVar> vars = PrimVarsFromParams(params, varying, su + sv * uSegments, varying);
      // The segment's corner values, bilinear in the knot parameters, at
      // this piece's corners (narrower where umin/umax cut the segment);
      // vertex variables evaluated there through the rational basis.
      const double k0 = net->uKnot[size_t(us)], k1 = net->uKnot[size_t(us) + 1];
      const double l0 = net->vKnot[size_t(vs)], l1 = net->vKnot[size_t(vs) + 1];
      const double cu[4] = {ua, ub, ua, ub}, cv[4] = {va, va, vb, vb};
      for (PrimVar& var : vars) {
        if (!var.perCorner) continue;
        const ri::Param* p = params.Find(var.name);
        const bool vertex = p && p->decl.storage == ri::StorageClass::Vertex;
        std::vector<float> at(var.values.size());
        for (int c = 0; c < 4; ++c) {
          if (vertex) {
            for (int k = 0; k < var.comps; ++k) {
              const glm::dvec4 h = EvalNet(*net, us, vs, cu[c], cv[c], [&](int i, int j) {
                const size_t idx = size_t(j) * nu + i;
                const double w = net->points[idx].w;
                return glm::dvec4(double(p->floats[idx * size_t(var.comps) + size_t(k)]) * w, 0, 0, w);
              });
              at[size_t(c * var.comps + k)] = float(h.w != 0 ? h.x / h.w : h.x);
            }
          } else {
            InterpolatePrimVar(var, (cu[c] - k0) / (k1 - k0), (cv[c] - l0) / (l1 - l0), &at[size_t(c * var.comps)]);
          }
        }
        var.values = std::move(at);
      }
      span->vars = std::make_shared<const std::vector<PrimVar>>(std::move(vars));
      res.patches.push_back(std::move(span));
    }
  if (res.patches.empty()) res.error = "no knot span of positive length";
  return res;
}

}  // namespace shl::reyes
