// The one interface every geometric primitive implements: a camera-space
// bound, splitting into smaller primitives, and dicing into a Grid.
// ParametricSurface implements it for everything defined by a map
// (u, v) -> P over [0,1]^2 with bilinearly interpolated primitive variables:
// the quadrics (quadric.h) and bilinear patches (patch.h), which polygons
// become (polygon.h).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "renderer/reyes/attributes.h"
#include "renderer/reyes/grid.h"
#include "renderer/reyes/options.h"
#include "renderer/reyes/xform.h"
#include "renderer/ri/params.h"

namespace shl::reyes {

struct Box {
  DVec3 lo{1e300}, hi{-1e300};
  void Add(const DVec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  bool Empty() const { return lo.x > hi.x; }
};

// A primitive variable over a parametric surface: constant/uniform ones hold
// one element, varying/vertex/facevarying ones the four corners' values
// (u-major: (0,0), (1,0), (0,1), (1,1)), interpolated bilinearly.
struct PrimVar {
  std::string name;
  ri::ParamType type = ri::ParamType::Float;
  bool perCorner = false;
  int comps = 1;
  std::vector<float> values;  // comps or 4 * comps (16 * comps when bezier)
  // Vertex variables of bicubic patches: the 16 Bezier control values
  // (u-major) of the patch, interpolated bicubically.
  bool bezier = false;
};

// The value of a per-corner variable at (u, v): bilinear, or bicubic for
// bezier ones.
void InterpolatePrimVar(const PrimVar& pv, double u, double v, float* out);

class Primitive {
 public:
  virtual ~Primitive() = default;
  std::shared_ptr<const Attributes> attributes;
  Xform cameraFromObject;
  int eyeSplits = 0;  // how often this primitive's ancestors were split at the eye plane
  int frameIndex = 0;  // of the root primitive in its frame (seeds random() with the split path)
  // --- hider: motion keys (motion.h); null for a primitive that does not move. Shared by split pieces.
  std::shared_ptr<const struct MotionKeys> motion;
  // --- visinst: the ObjectInstance that made this primitive (rayinstances.h),
  // the outermost one when instances nest; null outside instances.
  std::shared_ptr<const struct RayInstance> rayInstance;
  // --- mblur2: what the ShadingRate is multiplied by for this primitive's
  // blur (blurrate.h: GeometricApproximation "motionfactor"/"focusfactor");
  // set per frame primitive before its dicing rate, inherited by its splits.
  float shadingRateScale = 1;

  virtual Box CameraBound() const = 0;
  // --- mesh: true for a collection of primitives (a mesh's range of faces,
  // polygonmesh.h) whose splits only partition it: the hider counts them
  // neither as eye splits nor against its per-bucket limit on pieces.
  virtual bool Aggregate() const { return false; }
  // --- mblur2: what primitives that fix one dicing rate together share
  // (a subdivision mesh's faces: its rate table); null for the others.
  virtual const void* RateGroup() const { return nullptr; }
  // Lengths along u and v: in raster pixels when raster is true (all points
  // in front of the eye), else in camera space. Each is the longest lattice
  // step times the steps per side, i.e. the length at the densest place.
  virtual void Extents(const Camera& camera, bool raster, double* lenU, double* lenV) const = 0;
  virtual void Split(bool alongU, std::vector<std::unique_ptr<Primitive>>& out) const = 0;
  // Splits a piece that crosses the eye plane where its camera depth
  // crosses z (a small depth in front of the eye), along the parameter
  // in which depth changes most: the part in front is then wholly in front
  // (planar pieces) or nearly so, however close to the eye the piece
  // starts. Splits at the midpoint when depth does not cross z inside.
  virtual void SplitAtDepth(const Camera& camera, double z, std::vector<std::unique_ptr<Primitive>>& out) const = 0;
  // The dicing rate, fixed once per primitive (at its first piece wholly in
  // front of the eye) and inherited by the pieces of its splits, so that
  // neighbouring pieces put their edge vertices at the same parameters and
  // grids meet without cracks. microSide: the micropolygon side in pixels.
  // Returns false (and fixes nothing) when one rate would waste too much
  // where the primitive is small on screen (a floor from the eye to the
  // horizon): its pieces are then split and try again.
  virtual bool HasDiceRate() const = 0;
  virtual bool SetDiceRate(const Camera& camera, double microSide, int gridSize) = 0;
  // True with the micropolygons per side to dice into; false when the
  // piece must be split first (along u if *splitU).
  virtual bool DiceSize(int gridSize, int* nu, int* nv, bool* splitU) const = 0;
  // Fills grid with nu x nv vertices (nu, nv >= 2).
  virtual void Dice(int nu, int nv, const Camera& camera, Grid& grid) const = 0;
  // --- dicerate: after shading (displacement included), moves the grid's
  // edge vertices onto the polylines its neighbours share (stitch.h), in P
  // and in every motion key. Nothing for primitives whose pieces all dice
  // at one rate.
  virtual void Stitch(Grid&) const {}
};

class ParametricSurface : public Primitive {
 public:
  // Object-space point at parameters (u, v) of the whole surface.
  virtual DVec3 Eval(double u, double v) const = 0;
  virtual std::unique_ptr<ParametricSurface> Clone() const = 0;
  // Object-space dPdu and dPdv at (u, v): central differences unless the
  // surface knows them exactly.
  virtual void Derivatives(double u, double v, DVec3& dPdu, DVec3& dPdv) const;
  // --- quadric: object-space points (and dPdu, dPdv unless null) of the nu
  // x nv lattice u_i = ua + (ub - ua) * i / (nu - 1), v_j likewise, u-major,
  // as Eval and Derivatives give them (nu, nv >= 2). Surfaces that can
  // share work between the points of a row or column override it.
  virtual void EvalLattice(double ua, double ub, int nu, double va, double vb, int nv, DVec3* P, DVec3* dPdu,
                           DVec3* dPdv) const;
  // How far the surface may bulge beyond the box of its lattice points, as
  // a fraction of the largest lattice cell diagonal (0 for surfaces inside
  // the hull of their corners, such as bilinear patches).
  virtual double BoundPad() const { return 0.25; }

  std::shared_ptr<const std::vector<PrimVar>> vars;  // shared by the pieces of a split
  double u0 = 0, u1 = 1, v0 = 0, v1 = 1;  // the part of [0,1]^2 this piece covers
  // The u and v the shaders see at this surface's parameters 0 and 1: a
  // patch of a mesh shows its part of the mesh's [0,1], a NuPatch span its
  // knot interval.
  double shownU0 = 0, shownU1 = 1, shownV0 = 0, shownV1 = 1;
  // Micropolygons per unit of u and v (0: not fixed yet). Chosen so that
  // every piece of a split (whose widths are the first piece's / 2^k) gets
  // a whole number of them.
  double rateU = 0, rateV = 0;
  // --- dicerate: surfaces whose pieces each dice at a rate of their own
  // (from the piece's raster extent) and meet their neighbours on shared
  // edge polylines (stitch.h); the others (points, curves, subdivision
  // faces, NURBS spans) keep one rate per primitive. pieceRates is set by
  // SetDiceRate and shared by the pieces of a split.
  virtual bool RatePerPiece() const { return false; }
  std::shared_ptr<const struct PieceRates> pieceRates;
  // --- cracks: the whole surface's border at v = at (alongU) or u = at
  // (at 0 or 1) as a Bezier curve (patchedges.h), canonical, when its
  // borders may be shared with neighbouring surfaces and are to be
  // stitched to them; false (the default) for surfaces without neighbours.
  virtual bool BoundaryCurve(bool alongU, double at, struct EdgeCurve& out) const { return false; }

  Box CameraBound() const override;
  void Extents(const Camera& camera, bool raster, double* lenU, double* lenV) const override;
  void Split(bool alongU, std::vector<std::unique_ptr<Primitive>>& out) const override;
  void SplitAtDepth(const Camera& camera, double z, std::vector<std::unique_ptr<Primitive>>& out) const override;
  bool HasDiceRate() const override { return rateU > 0 || pieceRates; }
  bool SetDiceRate(const Camera& camera, double microSide, int gridSize) override;
  bool DiceSize(int gridSize, int* nu, int* nv, bool* splitU) const override;
  void Dice(int nu, int nv, const Camera& camera, Grid& grid) const override;
  void Stitch(Grid& grid) const override;

 private:
  // Camera-space points of a 9 x 9 lattice (8 cells a side) over this
  // piece, in a fixed array: bounds and sizes are asked for in every bucket
  // a piece reaches, and a heap block per call cost more than the points.
  using LatticePoints = std::array<DVec3, 81>;
  void Lattice(LatticePoints& pts) const;
  // Raster lengths along u and v (the longest lattice step times the steps
  // per side) and projected area of the piece, its points clamped to the
  // raster (Camera::ToClampedRaster; `offscreen` more pixels beyond it).
  void ClampedRasterExtents(const Camera& camera, double offscreen, double* lenU, double* lenV, double* area) const;
  // Micropolygons across a piece with rates of its own.
  void PieceCounts(double* cu, double* cv) const;
  // Two pieces cut at fraction t of the u (alongU) or v range.
  void SplitAt(bool alongU, double t, std::vector<std::unique_ptr<Primitive>>& out) const;
};

// Turns a RIB parameter list into PrimVars for a parametric surface whose
// per-corner values are the varying/vertex elements `corners` (4 indices
// into the list's arrays; uniform elements index `uniformIndex`). P, Pw and
// Pz are left to the caller. Unsupported types are skipped.
std::vector<PrimVar> PrimVarsFromParams(const ri::ParamList& params, const int corners[4], int uniformIndex,
                                        const int faceVaryingCorners[4]);

}  // namespace shl::reyes
