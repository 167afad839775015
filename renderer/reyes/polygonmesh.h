// PointsPolygons and PointsGeneralPolygons as one primitive: a range of the
// mesh's face patches (polygon.h) that splits into two halves of its range
// until one patch is left, which becomes that face's BilinearPatch. So a
// million-triangle mesh is one object in the frame's primitive list, not a
// million, and its patches exist only while a bucket dices them.
//
// The camera-space bound of every range the splits can make is computed
// once per frame (at the first bound asked for) and kept in the shared mesh
// data, so the buckets that walk the split tree down to their faces look
// bounds up instead of recomputing them from the points.
//
// --- meshspeed: a range of at most gridsize faces that are all smaller than
// a micropolygon on screen dices as one grid of its faces, one micropolygon
// each (its patch corners: the mesh's own points, so neighbouring faces
// share their edges exactly and meet without cracks), instead of one grid
// per face: a million-triangle mesh then shades a few thousand grids of
// about gridsize faces rather than a million grids of two or three
// micropolygons. Each face is diced with one more row beyond its far edge
// (its bilinear extension) so that the shaders' forward differences (Du,
// Dv, calculatenormal, area, texture filter widths) stay within the face;
// after shading those rows are dropped and, where the cell between two
// faces would not be degenerate already (they share no suitable point),
// replaced by a row of copies of the neighbours' points, which makes the
// cells between them degenerate (no sample is in them). Not for moving meshes,
// uniform primitive variables other than Cs, Os, N, s, t and st, nor shaders
// that bake (bake3d would see the extra rows) or call plugins.
#pragma once

#include <memory>
#include <mutex>
#include <vector>

#include "renderer/reyes/aggregate.h"
#include "renderer/reyes/polygon.h"

namespace shl::reyes {

// What every range of one mesh shares.
struct PolygonMeshData {
  ri::ParamList params;      // of the request: "P" and the primitive variables
  std::vector<int> vertices;  // face-vertex indices into "P"
  std::vector<FacePatch> patches;

  // Camera-space bounds of the ranges [lo, hi) of two patches or more,
  // stored at index (lo + hi) / 2 (each range's split point, which no other
  // range shares), as floats rounded outwards. Built by the first bound.
  struct FloatBox {
    float lo[3], hi[3];
  };
  std::once_flag boundsOnce;
  std::vector<FloatBox> bounds;

  // --- meshspeed: whether small faces of this mesh may dice together (see
  // above), decided once from the variables and the shaders.
  std::once_flag groupOnce;
  bool groupable = false;

  // --- rendersh: in a frame of the null hider, such a grid of faces may be
  // a grid of the mesh's vertices, each shaded once (meshvertices.h).
  bool hiderNull = false;  // of the frame the mesh is in, set when it is made
  // --- relight: whether the lights on the mesh (set when it is made, from
  // LightsShadePointwise) let shaders with light loops shade vertices once.
  bool lightsPointwise = false;
  std::once_flag sharesOnce;
  bool sharesVertices = false;
};

// Ranges split in the middle of their patches and never dice (aggregate.h).
class PolygonMesh : public AggregatePrimitive {
 public:
  std::shared_ptr<PolygonMeshData> mesh;
  int lo = 0, hi = 0;  // the patches [lo, hi) of mesh->patches

  Box CameraBound() const override;
  void Split(bool alongU, std::vector<std::unique_ptr<Primitive>>& out) const override;

  // --- meshspeed: a range of small faces dices as one grid (see above);
  // SetDiceRate decides whether this range can.
  bool HasDiceRate() const override { return diceFaces_; }
  bool SetDiceRate(const Camera& camera, double microSide, int gridSize) override;
  bool DiceSize(int gridSize, int* nu, int* nv, bool* splitU) const override;
  void Dice(int nu, int nv, const Camera& camera, Grid& grid) const override;
  void Stitch(Grid& grid) const override;

 private:
  Box PatchBound(int i) const;
  Box BuildBounds(int lo, int hi) const;
  // --- meshspeed
  bool Groupable() const;
  bool diceFaces_ = false;
  // --- rendersh
  bool SharesVertices() const;
};

}  // namespace shl::reyes
