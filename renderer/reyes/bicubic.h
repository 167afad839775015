// Patch "bicubic" and PatchMesh: bicubic patches in any RiBasis, held as
// their 16 Bezier control points (the basis converted once), which gives
// exact points and derivatives and a tight bound (a Bezier patch lies in
// the convex hull of its control points); bilinear patch meshes become
// BilinearPatch pieces (patch.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/reyes/attributes.h"
#include "renderer/reyes/patchedges.h"
#include "renderer/reyes/primitive.h"
#include "renderer/ri/target.h"

namespace shl::reyes {

// The cubic Bernstein polynomials at t, and optionally their derivatives.
inline void Bernstein3(double t, double b[4], double* db = nullptr) {
  const double s = 1 - t;
  b[0] = s * s * s, b[1] = 3 * t * s * s, b[2] = 3 * t * t * s, b[3] = t * t * t;
  if (db) db[0] = -3 * s * s, db[1] = 3 * s * s - 6 * t * s, db[2] = 6 * t * s - 3 * t * t, db[3] = 3 * t * t;
}

// The matrix C with bezier[r] = sum_c C[r*4+c] * control[c] for a cubic
// segment of the given (row-major RISpec) basis: any basis converts, as the
// Bezier basis is invertible.
void BezierFromBasis(const ri::Matrix& basis, double c[16]);

class BicubicPatch : public ParametricSurface {
 public:
  // Homogeneous (x w, y w, z w, w) Bezier control points, u-major:
  // bezier[j * 4 + i], i along u; w is 1 unless the patch came with "Pw".
  glm::dvec4 bezier[16];

  DVec3 Eval(double u, double v) const override;
  void Derivatives(double u, double v, DVec3& dPdu, DVec3& dPdv) const override;
  std::unique_ptr<ParametricSurface> Clone() const override { return std::make_unique<BicubicPatch>(*this); }
  // The control net of this piece (the patch restricted to [u0,u1]x[v0,v1])
  // bounds it exactly (projected, when the weights are positive).
  Box CameraBound() const override;
  double BoundPad() const override { return 0; }
  bool RatePerPiece() const override { return true; }  // --- dicerate
  // --- cracks: its rows v = 0, 1 and columns u = 0, 1 of Bezier points.
  bool BoundaryCurve(bool alongU, double at, EdgeCurve& out) const override;
};

// What a patch request made, or why it made nothing.
struct PatchMeshResult {
  std::vector<std::unique_ptr<ParametricSurface>> patches;
  std::string error;  // non-empty: nothing was made
};

// Patch "bilinear"/"bicubic" (nu = nv = 2 or 4, nonperiodic) and PatchMesh:
// the patches of the mesh with their primitive variables (RISpec 5.3:
// varying per patch corner, uniform per patch, vertex per control point).
PatchMeshResult MakePatchMesh(std::string_view type, int nu, std::string_view uWrap, int nv, std::string_view vWrap,
                              const ri::ParamList& params, const Attributes& attributes);

}  // namespace shl::reyes
