// NuPatch: non-uniform rational B-spline surfaces of any order, one
// parametric piece per non-empty knot span pair, evaluated by de Boor's
// algorithm on the homogeneous control points ("Pw", or "P" with w = 1).
#pragma once

#include <memory>
#include <string>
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

// TrimCurve loops as closed polylines in the (u, v) of NuPatches: the
// surface is kept where a point lies inside an odd number of loops (as
// Aqsis does for the default sense "inside").
struct TrimLoops {
  std::vector<std::vector<glm::dvec2>> loops;
  bool Kept(double u, double v) const;
  // True when an edge of a loop meets the rectangle [u0,u1]x[v0,v1].
  bool Crosses(double u0, double u1, double v0, double v1) const;
};

// The loops of a TrimCurve request, each curve sampled along its knot spans
// between its min and max, or an error for counts that do not fit.
std::shared_ptr<const TrimLoops> MakeTrimLoops(ri::Ints nCurves, ri::Ints order, ri::Floats knot, ri::Floats min,
                                               ri::Floats max, ri::Ints n, ri::Floats u, ri::Floats v, ri::Floats w,
                                               std::string* error);

class NuPatchSpan : public ParametricSurface {
 public:
  std::shared_ptr<const NurbsNet> net;
  int uSpan = 0, vSpan = 0;  // knot intervals [k[span], k[span+1]]
  double ua = 0, ub = 1, va = 0, vb = 1;  // the knot range (0,1) of this piece maps to

  DVec3 Eval(double u, double v) const override;
  std::unique_ptr<ParametricSurface> Clone() const override { return std::make_unique<NuPatchSpan>(*this); }
  std::shared_ptr<const TrimLoops> trim;  // null: untrimmed

  // With positive weights the span lies in the hull of its
  // uOrder x vOrder projected control points. Pieces wholly trimmed away,
  // and pieces of one micropolygon whose centre is, have an empty bound
  // (culled).
  Box CameraBound() const override;
  // Pieces that a trim loop crosses are split down to single micropolygons.
  bool DiceSize(int gridSize, int* nu, int* nv, bool* splitU) const override;
  // The homogeneous point at knot parameters (U, V).
  glm::dvec4 EvalHomogeneous(double U, double V) const;

 private:
  // This piece in knot parameters.
  void KnotRect(double& a, double& b, double& c, double& d) const {
    a = ua + (ub - ua) * u0, b = ua + (ub - ua) * u1, c = va + (vb - va) * v0, d = va + (vb - va) * v1;
  }
  bool OneMicropolygon() const { return HasDiceRate() && rateU * (u1 - u0) <= 1.5 && rateV * (v1 - v0) <= 1.5; }
};

// The spans of a NuPatch with their primitive variables (RISpec: varying
// per segment corner, (nu - uorder + 2) x (nv - vorder + 2); uniform per
// segment; vertex ones are taken at each span's corners), or an error for
// counts or knots that do not fit.
PatchMeshResult MakeNuPatch(int nu, int uOrder, ri::Floats uKnot, float uMin, float uMax, int nv, int vOrder,
                            ri::Floats vKnot, float vMin, float vMax, const ri::ParamList& params,
                            std::shared_ptr<const TrimLoops> trim = nullptr);

}  // namespace shl::reyes
