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
};

// Ranges split in the middle of their patches and never dice (aggregate.h).
class PolygonMesh : public AggregatePrimitive {
 public:
  std::shared_ptr<PolygonMeshData> mesh;
  int lo = 0, hi = 0;  // the patches [lo, hi) of mesh->patches

  Box CameraBound() const override;
  void Split(bool alongU, std::vector<std::unique_ptr<Primitive>>& out) const override;

 private:
  Box PatchBound(int i) const;
  Box BuildBounds(int lo, int hi) const;
};

}  // namespace shl::reyes
