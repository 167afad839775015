#include "renderer/reyes/bicubic.h"

#include <algorithm>
#include <cmath>

#include "renderer/reyes/patch.h"

namespace shl::reyes {
namespace {

// Control points of the cubic Bezier c restricted to [a, b]: its blossom
// at (a,a,a), (a,a,b), (a,b,b), (b,b,b).
void Restrict(const glm::dvec4 c[4], double a, double b, glm::dvec4 out[4]) {
  auto blossom = [&](double t1, double t2, double t3) {
    glm::dvec4 p[3], q[2];
    for (int i = 0; i < 3; ++i) p[i] = (1 - t1) * c[i] + t1 * c[i + 1];
    for (int i = 0; i < 2; ++i) q[i] = (1 - t2) * p[i] + t2 * p[i + 1];
    return (1 - t3) * q[0] + t3 * q[1];
  };
  out[0] = blossom(a, a, a), out[1] = blossom(a, a, b), out[2] = blossom(a, b, b), out[3] = blossom(b, b, b);
}

}  // namespace

void BezierFromBasis(const ri::Matrix& basis, double c[16]) {
  // The inverse of the Bezier basis: Bezier control points from power
  // coefficients [a3 a2 a1 a0].
  static constexpr double kBezierInverse[16] = {0, 0, 0, 1, 0, 0, 1. / 3, 1, 0, 1. / 3, 2. / 3, 1, 1, 1, 1, 1};
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += kBezierInverse[r * 4 + k] * double(basis[size_t(k * 4 + col)]);
      c[r * 4 + col] = s;
    }
}

DVec3 BicubicPatch::Eval(double u, double v) const {
  double bu[4], bv[4];
  Bernstein3(u, bu);
  Bernstein3(v, bv);
  glm::dvec4 h(0);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) h += bu[i] * bv[j] * bezier[j * 4 + i];
  return DVec3(h) / h.w;
}

void BicubicPatch::Derivatives(double u, double v, DVec3& dPdu, DVec3& dPdv) const {
  double bu[4], bv[4], du[4], dv[4];
  Bernstein3(u, bu, du);
  Bernstein3(v, bv, dv);
  glm::dvec4 h(0), hu(0), hv(0);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      h += bu[i] * bv[j] * bezier[j * 4 + i];
      hu += du[i] * bv[j] * bezier[j * 4 + i];
      hv += bu[i] * dv[j] * bezier[j * 4 + i];
    }
  // The quotient rule on (x, y, z) / w.
  dPdu = (DVec3(hu) * h.w - DVec3(h) * hu.w) / (h.w * h.w);
  dPdv = (DVec3(hv) * h.w - DVec3(h) * hv.w) / (h.w * h.w);
}

Box BicubicPatch::CameraBound() const {
  glm::dvec4 rows[16], net[16];
  for (int j = 0; j < 4; ++j) Restrict(&bezier[j * 4], u0, u1, &rows[j * 4]);
  for (int i = 0; i < 4; ++i) {
    const glm::dvec4 col[4] = {rows[i], rows[4 + i], rows[8 + i], rows[12 + i]};
    glm::dvec4 r[4];
    Restrict(col, v0, v1, r);
    for (int j = 0; j < 4; ++j) net[j * 4 + i] = r[j];
  }
  Box b;
  for (const glm::dvec4& p : net) {
    if (!(p.w > 0)) return ParametricSurface::CameraBound();  // no hull property: sample instead
    b.Add(cameraFromObject.Point(DVec3(p) / p.w));
  }
  return b;
}

bool BicubicPatch::BoundaryCurve(bool alongU, double at, EdgeCurve& out) const {
  // Row j (v = j / 3) along u, column i (u = i / 3) along v.
  const int line = at == 0 ? 0 : 3;
  for (int k = 0; k < 4; ++k) out.points[size_t(k)] = alongU ? bezier[line * 4 + k] : bezier[k * 4 + line];
  out.count = 4;
  out.Canonicalize();
  return true;
}

PatchMeshResult MakePatchMesh(std::string_view type, int nu, std::string_view uWrap, int nv, std::string_view vWrap,
                              const ri::ParamList& params, const Attributes& at) {
  PatchMeshResult res;
  const bool bicubic = type == "bicubic";
  if (!bicubic && type != "bilinear") {
    res.error = "unknown type \"" + std::string(type) + "\" (bilinear, bicubic)";
    return res;
  }
  for (std::string_view w : {uWrap, vWrap})
    if (w != "periodic" && w != "nonperiodic") {
      res.error = "unknown wrap \"" + std::string(w) + "\" (periodic, nonperiodic)";
      return res;
    }
  const bool uPeriodic = uWrap == "periodic", vPeriodic = vWrap == "periodic";
  // Patches along one direction (RISpec 5.3, PatchMesh), or 0 when n does
  // not fit the step.
  auto patches = [&](int n, int step, bool periodic) {
    if (!bicubic) return periodic ? (n >= 2 ? n : 0) : (n >= 2 ? n - 1 : 0);
    if (step < 1) return 0;
    if (periodic) return n >= 4 && n % step == 0 ? n / step : 0;
    return n >= 4 && (n - 4) % step == 0 ? (n - 4) / step + 1 : 0;
  };
  const int uStep = bicubic ? at.uStep : 1, vStep = bicubic ? at.vStep : 1;
  const int nuPatches = patches(nu, uStep, uPeriodic), nvPatches = patches(nv, vStep, vPeriodic);
  if (nuPatches == 0 || nvPatches == 0) {
    res.error = "nu " + std::to_string(nu) + " and nv " + std::to_string(nv) + " do not make whole " +
                std::string(type) + " patches (" + std::string(uWrap) + " u step " + std::to_string(uStep) + ", " +
                std::string(vWrap) + " v step " + std::to_string(vStep) + ")";
    return res;
  }
  const size_t nPoints = size_t(nu) * size_t(nv);
  std::vector<DVec3> pts;
  std::vector<double> weights;  // of "Pw" points; empty: all 1
  // Allocated only once the points are known to be there.
  auto given = [&](const char* name, size_t per) {
    const ri::Param* p = params.Find(name);
    if (!p || p->floats.size() != nPoints * per) return (const ri::Param*)nullptr;
    pts.resize(nPoints);
    return p;
  };
  if (const ri::Param* P = given("P", 3)) {
    for (size_t i = 0; i < nPoints; ++i) pts[i] = DVec3(P->floats[i * 3], P->floats[i * 3 + 1], P->floats[i * 3 + 2]);
  } else if (const ri::Param* Pw = given("Pw", 4)) {
    // Homogeneous points: bicubic patches stay rational, bilinear ones
    // take the projected points.
    weights.resize(nPoints);
    for (size_t i = 0; i < nPoints; ++i) {
      const float* p = &Pw->floats[i * 4];
      if (!(p[3] > 0)) {
        res.error = "\"Pw\" has a point with w <= 0";
        return res;
      }
      weights[i] = p[3];
      pts[i] = DVec3(p[0], p[1], p[2]) / double(p[3]);
    }
  } else if (const ri::Param* Pz = given("Pz", 1)) {
    // Height fields: x and y are the mesh's parameters.
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i)
        pts[size_t(j) * nu + i] = DVec3(double(i) / std::max(1, nu - 1), double(j) / std::max(1, nv - 1),
                                        Pz->floats[size_t(j) * nu + i]);
  } else {
    res.error = "needs \"P\", \"Pw\" or \"Pz\" with nu * nv = " + std::to_string(nPoints) + " points";
    return res;
  }
  for (const DVec3& p : pts)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      res.error = "a control point is not finite";
      return res;
    }
  const int nuVarying = uPeriodic ? nuPatches : nuPatches + 1;
  const int nvVarying = vPeriodic ? nvPatches : nvPatches + 1;
  // Every variable must have its class's count (RISpec 5.3): one error
  // rather than a patch reading past an array.
  for (const ri::Param& p : params) {
    if (p.name == "P" || p.name == "Pw" || p.name == "Pz" || p.floats.empty()) continue;
    size_t want = 0;
    switch (p.decl.storage) {
      case ri::StorageClass::Vertex: want = nPoints; break;
      case ri::StorageClass::Varying:
      case ri::StorageClass::FaceVarying:
      case ri::StorageClass::FaceVertex: want = size_t(nuVarying) * size_t(nvVarying); break;
      case ri::StorageClass::Uniform: want = size_t(nuPatches) * size_t(nvPatches); break;
      default: continue;
    }
    const size_t comps = size_t(p.decl.ValuesPerElement());
    if (p.floats.size() != want * comps) {
      res.error = "\"" + p.name + "\" has " + std::to_string(p.floats.size()) + " values, its class needs " +
                  std::to_string(want * comps);
      return res;
    }
  }
  auto point = [&](int i, int j) { return (i % nu) + (j % nv) * nu; };
  double cu[16], cv[16];
  BezierFromBasis(at.uBasis, cu);
  BezierFromBasis(at.vBasis, cv);
  // out[j*4+i] = sum_kl cu[i][k] cv[j][l] g(k, l), for values of comps floats.
  auto toBezier = [&](auto&& g, int comps, double* out) {
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i)
        for (int c = 0; c < comps; ++c) {
          double s = 0;
          for (int l = 0; l < 4; ++l)
            for (int k = 0; k < 4; ++k) s += cu[i * 4 + k] * cv[j * 4 + l] * g(k, l, c);
          out[(j * 4 + i) * comps + c] = s;
        }
  };
  for (int pv = 0; pv < nvPatches; ++pv)
    for (int pu = 0; pu < nuPatches; ++pu) {
      const int varying[4] = {(pu % nuVarying) + (pv % nvVarying) * nuVarying,
                              ((pu + 1) % nuVarying) + (pv % nvVarying) * nuVarying,
                              (pu % nuVarying) + ((pv + 1) % nvVarying) * nuVarying,
                              ((pu + 1) % nuVarying) + ((pv + 1) % nvVarying) * nuVarying};
      const int uniform = pv * nuPatches + pu;
      std::vector<PrimVar> vars = PrimVarsFromParams(params, varying, uniform, varying);
      std::unique_ptr<ParametricSurface> patch;
      if (!bicubic) {
        auto bl = std::make_unique<BilinearPatch>();
        const int corner[4] = {point(pu, pv), point(pu + 1, pv), point(pu, pv + 1), point(pu + 1, pv + 1)};
        for (int c = 0; c < 4; ++c) bl->corner[c] = pts[size_t(corner[c])];
        // Vertex variables sit on the control points, which are the corners.
        for (PrimVar& var : vars) {
          const ri::Param* p = params.Find(var.name);
          if (p && p->decl.storage == ri::StorageClass::Vertex) {
            var.values.clear();
            for (int c = 0; c < 4; ++c)
              for (int k = 0; k < var.comps; ++k) var.values.push_back(p->floats[size_t(corner[c] * var.comps + k)]);
          }
        }
        patch = std::move(bl);
      } else {
        auto bc = std::make_unique<BicubicPatch>();
        const int i0 = pu * uStep, j0 = pv * vStep;
        double net[64];
        toBezier(
            [&](int k, int l, int c) {
              const size_t i = size_t(point(i0 + k, j0 + l));
              const double w = weights.empty() ? 1.0 : weights[i];
              return c < 3 ? pts[i][c] * w : w;
            },
            4, net);
        // Without "Pw" w is 1 everywhere, not the basis applied to ones
        // (which is not 1 for bases whose geometry holds tangents).
        for (int k = 0; k < 16; ++k)
          bc->bezier[k] = glm::dvec4(net[k * 4], net[k * 4 + 1], net[k * 4 + 2], weights.empty() ? 1.0 : net[k * 4 + 3]);
        // Vertex variables follow the basis as P does.
        for (PrimVar& var : vars) {
          const ri::Param* p = params.Find(var.name);
          if (!p || p->decl.storage != ri::StorageClass::Vertex) continue;
          std::vector<double> b(size_t(16 * var.comps));
          toBezier([&](int k, int l, int c) { return double(p->floats[size_t(point(i0 + k, j0 + l) * var.comps + c)]); },
                   var.comps, b.data());
          var.values.assign(b.begin(), b.end());
          var.bezier = true;
        }
        patch = std::move(bc);
      }
      patch->vars = std::make_shared<const std::vector<PrimVar>>(std::move(vars));
      // u and v run over the whole mesh, each patch its share.
      patch->shownU0 = double(pu) / nuPatches, patch->shownU1 = double(pu + 1) / nuPatches;
      patch->shownV0 = double(pv) / nvPatches, patch->shownV1 = double(pv + 1) / nvPatches;
      res.patches.push_back(std::move(patch));
    }
  return res;
}

}  // namespace shl::reyes
