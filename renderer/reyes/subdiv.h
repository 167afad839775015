// SubdivisionMesh "catmull-clark" (and "bilinear") through OpenSubdiv: the
// mesh, its tags (crease, corner, hole, interpolateboundary,
// facevaryinginterpolateboundary) and its face-varying values become a
// Far::TopologyRefiner, from which Bfr builds the exact limit surface of
// each base face. Every face (every quadrilateral sub-face of an n-sided
// face) is one parametric surface over [0,1]^2. Dicing rates are powers of
// two fixed once per mesh, per edge and per face (subdiv.cpp,
// SubdivDiceRate); a face diced finer than its neighbour moves its extra
// vertices on the shared edge onto the neighbour's polyline, so the grids
// meet without cracks.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/reyes/primitive.h"
#include "renderer/ri/target.h"

namespace shl::reyes {

struct SubdivMesh;     // the limit surfaces of the faces (subdiv.cpp)
struct SubdivDiceRate;  // the rate every face of one mesh dices at

class SubdivFace : public ParametricSurface {
 public:
  std::shared_ptr<const SubdivMesh> mesh;
  std::shared_ptr<SubdivDiceRate> rate;
  int face = 0;     // index into mesh's faces
  int subFace = 0;  // quadrilateral sub-face of an n-sided face (0 for quads)

  DVec3 Eval(double u, double v) const override;
  // --- texsub: the limit surface's own derivatives (OpenSubdiv gives them
  // with the point, at the cost of one evaluation) instead of the central
  // differences' four more evaluations per point, on faces where they are
  // exact (regular, or irregular only by creases: subdiv.cpp).
  void Derivatives(double u, double v, DVec3& dPdu, DVec3& dPdv) const override;
  void EvalLattice(double ua, double ub, int nu, double va, double vb, int nv, DVec3* P, DVec3* dPdu,
                   DVec3* dPdv) const override;
  std::unique_ptr<ParametricSurface> Clone() const override { return std::make_unique<SubdivFace>(*this); }
  // Limit patches stay close to their control hull; a quarter of a lattice
  // cell (8x8 over the face) covers what they bulge between lattice points.
  double BoundPad() const override { return 0.25; }
  // The mesh's rates (computed once, by the first face that asks).
  bool SetDiceRate(const Camera& camera, double microSide, int gridSize) override;
  const void* RateGroup() const override { return rate.get(); }
  // The surface's dice, edge vertices moved onto coarser neighbours'
  // polylines, then vertex, varying and face-varying variables evaluated
  // by OpenSubdiv instead of interpolated bilinearly.
  void Dice(int nu, int nv, const Camera& camera, Grid& grid) const override;

  // Face coordinates (OpenSubdiv's parameterization of the base face) of
  // (u, v) on this sub-face.
  void FaceCoord(double u, double v, double uv[2]) const;
};

// Appends the faces of the mesh (those with a limit surface: not holes, and
// not boundary faces unless interpolateboundary says so) to out; the caller
// sets attributes and transform. Problems go to warnings; a mesh OpenSubdiv
// cannot take (indices out of range, refused topology) adds nothing.
void SubdivisionFaces(std::string_view scheme, ri::Ints nVertices, ri::Ints vertices, ri::Strings tags,
                      ri::Ints nArgs, ri::Ints intArgs, ri::Floats floatArgs, const ri::ParamList& params,
                      std::vector<std::unique_ptr<ParametricSurface>>& out, std::vector<std::string>& warnings);

}  // namespace shl::reyes
