#include "renderer/reyes/curves.h"

#include <algorithm>
#include <cmath>

#include "renderer/reyes/points.h"

namespace shl::reyes {
namespace {

// Weights of the four control points at t (and of their derivative) for
// RISpec's row-major basis M: P(t) = [t^3 t^2 t 1] M [P0 P1 P2 P3]^T.
void BasisWeights(const float m[16], double t, double w[4], double dw[4]) {
  const double T[4] = {t * t * t, t * t, t, 1}, dT[4] = {3 * t * t, 2 * t, 1, 0};
  for (int j = 0; j < 4; ++j) {
    w[j] = dw[j] = 0;
    for (int k = 0; k < 4; ++k) w[j] += T[k] * m[k * 4 + j], dw[j] += dT[k] * m[k * 4 + j];
  }
}

// Segments and varying values of one curve of n vertices, or false.
bool CurveCounts(int n, bool cubic, bool periodic, int step, int* segments, int* varying) {
  if (!cubic) {
    *segments = periodic ? n : n - 1;
  } else if (periodic) {
    if (n % step != 0) return false;
    *segments = n / step;
  } else {
    if (n < 4 || (n - 4) % step != 0) return false;
    *segments = (n - 4) / step + 1;
  }
  *varying = periodic ? *segments : *segments + 1;
  return *segments >= 1;
}

// Position and tangent of the curve at segment seg, parameter t.
void CurvePoint(const CurveShape& c, int seg, double t, DVec3* p, DVec3* tangent) {
  const int n = int(c.points.size());
  if (!c.cubic) {
    const DVec3& a = c.points[size_t(seg)];
    const DVec3& b = c.points[size_t((seg + 1) % n)];
    *p = a + t * (b - a), *tangent = b - a;
    return;
  }
  double w[4], dw[4];
  BasisWeights(c.basis, t, w, dw);
  *p = DVec3(0), *tangent = DVec3(0);
  for (int k = 0; k < 4; ++k) {
    const DVec3& q = c.points[size_t((seg * c.step + k) % n)];
    *p += w[k] * q, *tangent += dw[k] * q;
  }
}

}  // namespace

DVec3 CurveRibbon::Eval(double u, double v) const {
  const CurveShape& c = *shape;
  // This ribbon's own segment, also at its ends (where v names the
  // neighbour's end too, whose tangent differs at a corner), extended a
  // little beyond them for the derivatives' differences.
  const int seg = segment;
  const double t = v * c.segments - seg;
  DVec3 p, tangent;
  CurvePoint(c, seg, t, &p, &tangent);
  if (glm::length(tangent) < 1e-12) {  // a cusp (repeated control points): the direction just beside it
    DVec3 q;
    CurvePoint(c, seg, t < 0.5 ? t + 1e-3 : t - 1e-3, &q, &tangent);
  }
  const int nv = int(c.widths.size());
  const int a = seg, b = (seg + 1) % nv;
  const double width = c.widths[size_t(a)] + t * (c.widths[size_t(b)] - c.widths[size_t(a)]);
  // The side: across the tangent and the view direction (normal toward the
  // eye), or across the tangent and the given normal.
  DVec3 side;
  if (!c.normals.empty()) {
    const DVec3 n = c.normals.size() == 1 ? c.normals[0] : c.normals[size_t(a)] + t * (c.normals[size_t(b)] - c.normals[size_t(a)]);
    side = glm::cross(tangent, n);
  } else {
    const DVec3 d = c.perspective && glm::length(p) > 0 ? glm::normalize(p) : DVec3(0, 0, 1);
    side = glm::cross(d, tangent);
  }
  if (glm::length(side) < 1e-12 * (glm::length(tangent) + 1e-300)) {
    DVec3 e1, e2;  // seen end-on: any direction across the tangent
    AxesFacingTheEye(tangent, true, &e1, &e2);
    side = e1;
  }
  side = glm::normalize(side);
  return objectFromCamera.Point(p + (u - 0.5) * width * side);
}

void CurveRibbons(std::string_view type, ri::Ints nVertices, std::string_view wrap, const ri::ParamList& params,
                  const float vBasis[16], int vStep, const Xform& cameraFromObject, bool perspective,
                  std::vector<std::unique_ptr<ParametricSurface>>& out, std::vector<std::string>& warnings) {
  auto warn = [&](const std::string& m) { warnings.push_back("Curves \"" + std::string(type) + "\": " + m); };
  const bool cubic = type == "cubic", periodic = wrap == "periodic";
  if (!cubic && type != "linear") return warn("the type must be \"linear\" or \"cubic\", skipped");
  const int step = cubic ? std::max(1, vStep) : 1;
  const ri::Param* P = params.Find("P");
  if (!P || P->floats.empty() || P->floats.size() % 3 != 0) return warn("needs \"P\" points, skipped");
  const size_t nPoints = P->floats.size() / 3;
  // Counts per curve; the front end checks them against the parameters, a
  // C API caller may not have.
  size_t vertexTotal = 0, varyingTotal = 0;
  std::vector<int> segments(nVertices.size()), varying(nVertices.size());
  for (size_t c = 0; c < nVertices.size(); ++c) {
    if (!CurveCounts(nVertices[c], cubic, periodic, step, &segments[c], &varying[c]))
      return warn("curve " + std::to_string(c) + " has " + std::to_string(nVertices[c]) +
                  " vertices, which make no whole segments of this basis step, skipped");
    vertexTotal += size_t(nVertices[c]), varyingTotal += size_t(varying[c]);
  }
  if (vertexTotal != nPoints) return warn("the curves have " + std::to_string(vertexTotal) + " vertices but \"P\" has " + std::to_string(nPoints) + ", skipped");

  const double scale = WidthScale(cameraFromObject);
  const Widths widths = ReadWidths(params, varyingTotal);
  if (widths.badCount)
    warn("\"width\" has " + std::to_string(widths.given) + " values, not one per varying value (" +
         std::to_string(varyingTotal) + "), ignored");
  const ri::Param* width = widths.perElement;
  const double constant = widths.constant;
  const bool varyingWidth = width != nullptr;
  const ri::Param* N = params.Find("N");
  if (N && N->floats.size() != 3 && N->floats.size() != 3 * varyingTotal) {
    warn("\"N\" needs one normal, or one per varying value, ignored");
    N = nullptr;
  }
  const Xform objectFromCamera = cameraFromObject.Inverse();
  size_t vertexBase = 0, varyingBase = 0;
  for (size_t c = 0; c < nVertices.size(); ++c) {
    auto shape = std::make_shared<CurveShape>();
    shape->cubic = cubic, shape->periodic = periodic, shape->perspective = perspective, shape->step = step;
    std::copy(vBasis, vBasis + 16, shape->basis);
    shape->segments = segments[c];
    for (int k = 0; k < nVertices[c]; ++k) {
      const float* p = &P->floats[(vertexBase + size_t(k)) * 3];
      shape->points.push_back(cameraFromObject.Point(DVec3(p[0], p[1], p[2])));
    }
    for (int k = 0; k < varying[c]; ++k) {
      shape->widths.push_back(scale * (varyingWidth ? width->floats[varyingBase + size_t(k)] : constant));
      if (N) {
        const size_t i = N->floats.size() == 3 ? 0 : (varyingBase + size_t(k)) * 3;
        DVec3 n = Xform::Normal(objectFromCamera, DVec3(N->floats[i], N->floats[i + 1], N->floats[i + 2]));
        shape->normals.push_back(n);
      }
    }
    for (int s = 0; s < segments[c]; ++s) {
      auto ribbon = std::make_unique<CurveRibbon>();
      ribbon->shape = shape;
      ribbon->objectFromCamera = objectFromCamera;
      ribbon->segment = s;
      ribbon->v0 = double(s) / segments[c], ribbon->v1 = double(s + 1) / segments[c];
      // Variables: varying ones at the segment's two ends (u-major corners:
      // both u at v0, then both at v1); vertex ones of linear curves the
      // same (their counts agree); of cubic curves their basis values at the
      // segment's ends, linear between (exact where the curve interpolates
      // its points).
      const int a = int(varyingBase) + s, b = int(varyingBase) + (s + 1) % varying[c];
      const int corners[4] = {a, a, b, b};
      std::vector<PrimVar> vars = PrimVarsFromParams(params, corners, int(c), corners);
      if (cubic) {
        for (PrimVar& pv : vars) {
          const ri::Param* p = params.Find(pv.name);
          if (!p || p->decl.storage != ri::StorageClass::Vertex) continue;
          pv.values.assign(size_t(4 * pv.comps), 0.f);
          for (int end = 0; end < 2; ++end) {
            double w[4], dw[4];
            BasisWeights(shape->basis, end, w, dw);
            for (int k = 0; k < 4; ++k) {
              const size_t src = (vertexBase + size_t((s * step + k) % nVertices[c])) * size_t(pv.comps);
              for (int q = 0; q < pv.comps && src + size_t(q) < p->floats.size(); ++q) {
                pv.values[size_t((2 * end) * pv.comps + q)] += float(w[k] * p->floats[src + size_t(q)]);
              }
            }
            std::copy_n(pv.values.begin() + 2 * end * pv.comps, pv.comps, pv.values.begin() + (2 * end + 1) * pv.comps);
          }
        }
      }
      ribbon->vars = std::make_shared<const std::vector<PrimVar>>(std::move(vars));
      out.push_back(std::move(ribbon));
    }
    vertexBase += size_t(nVertices[c]), varyingBase += size_t(varying[c]);
  }
}

}  // namespace shl::reyes
