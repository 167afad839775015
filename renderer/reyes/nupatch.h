// NuPatch: non-uniform rational B-spline surfaces of any order, one
// parametric piece per non-empty knot span pair, evaluated by de Boor's
// algorithm on the homogeneous control points ("Pw", or "P" with w = 1).
#pragma once

#include <memory>
#include <vector>

#include "renderer/reyes/bicubic.h"
#include "renderer/reyes/primitive.h"

namespace shl::reyes {

// The control net and knots every span of one NuPatch shares.
struct NurbsNet {
  int nu = 0, nv = 0, uOrder = 0, vOrder = 0;
  std::vector<double> uKnot, vKnot;
  std::vector<glm::dvec4> points;  // homogeneous (x w, y w, z w, w), u-major
};

class NuPatchSpan : public ParametricSurface {
 public:
  std::shared_ptr<const NurbsNet> net;
  int uSpan = 0, vSpan = 0;  // knot intervals [k[span], k[span+1]]
  double ua = 0, ub = 1, va = 0, vb = 1;  // the knot range (0,1) of this piece maps to

  DVec3 Eval(double u, double v) const override;
  std::unique_ptr<ParametricSurface> Clone() const override { return std::make_unique<NuPatchSpan>(*this); }
  // With positive weights the span lies in the hull of its
  // uOrder x vOrder projected control points.
  Box CameraBound() const override;
  // The homogeneous point at knot parameters (U, V).
  glm::dvec4 EvalHomogeneous(double U, double V) const;
};

// The spans of a NuPatch with their primitive variables (RISpec: varying
// per segment corner, (nu - uorder + 2) x (nv - vorder + 2); uniform per
// segment; vertex ones are taken at each span's corners), or an error for
// counts or knots that do not fit.
PatchMeshResult MakeNuPatch(int nu, int uOrder, ri::Floats uKnot, float uMin, float uMax, int nv, int vOrder,
                            ri::Floats vKnot, float vMin, float vMax, const ri::ParamList& params);

}  // namespace shl::reyes
