#include "renderer/reyes/polygonmesh.h"

#include <cmath>

namespace shl::reyes {
namespace {

PolygonMeshData::FloatBox ToFloat(const Box& b) {
  PolygonMeshData::FloatBox f;
  for (int k = 0; k < 3; ++k) {
    if (b.Empty()) {
      f.lo[k] = INFINITY, f.hi[k] = -INFINITY;
      continue;
    }
    // Rounded outwards: a range's bound holds its patches' whatever the rounding.
    f.lo[k] = std::nextafter(float(b.lo[k]), -INFINITY);
    f.hi[k] = std::nextafter(float(b.hi[k]), INFINITY);
  }
  return f;
}

Box FromFloat(const PolygonMeshData::FloatBox& f) {
  Box b;
  if (f.lo[0] > f.hi[0]) return b;
  b.lo = DVec3(f.lo[0], f.lo[1], f.lo[2]), b.hi = DVec3(f.hi[0], f.hi[1], f.hi[2]);
  return b;
}

}  // namespace

// The box of the patch's camera-space corners, which holds the patch (a
// bilinear patch lies in the hull of its corners).
Box PolygonMesh::PatchBound(int i) const {
  const FacePatch& fp = mesh->patches[size_t(i)];
  const std::vector<float>& P = mesh->params.Find("P")->floats;
  Box b;
  for (int c = 0; c < 4; ++c) {
    const float* p = &P[size_t(mesh->vertices[size_t(fp.base + fp.local[c])]) * 3];
    b.Add(cameraFromObject.Point(DVec3(p[0], p[1], p[2])));
  }
  return b;
}

Box PolygonMesh::BuildBounds(int a, int b) const {
  if (b - a == 1) return PatchBound(a);
  const int mid = a + (b - a) / 2;
  Box box = BuildBounds(a, mid);
  const Box right = BuildBounds(mid, b);
  if (!right.Empty()) box.Add(right.lo), box.Add(right.hi);
  mesh->bounds[size_t(mid)] = ToFloat(box);
  return box;
}

Box PolygonMesh::CameraBound() const {
  if (hi - lo < 1) return Box{};
  // Every range of a mesh has its root's transform: the first bound of the
  // frame builds the table for all of them.
  std::call_once(mesh->boundsOnce, [&] {
    mesh->bounds.resize(mesh->patches.size());
    if (!mesh->patches.empty()) BuildBounds(0, int(mesh->patches.size()));
  });
  if (hi - lo == 1) return PatchBound(lo);
  return FromFloat(mesh->bounds[size_t(lo + (hi - lo) / 2)]);
}

void PolygonMesh::Split(bool, std::vector<std::unique_ptr<Primitive>>& out) const {
  auto inherit = [&](Primitive& child) {
    child.attributes = attributes;
    child.cameraFromObject = cameraFromObject;
    child.eyeSplits = eyeSplits;
    child.frameIndex = frameIndex;
    child.motion = motion;
  };
  if (hi - lo == 1) {
    std::unique_ptr<BilinearPatch> patch = MakeFacePatch(mesh->params, mesh->vertices, mesh->patches[size_t(lo)]);
    inherit(*patch);
    out.push_back(std::move(patch));
    return;
  }
  const int mid = lo + (hi - lo) / 2;
  for (int half = 0; half < 2; ++half) {
    auto range = std::make_unique<PolygonMesh>();
    inherit(*range);
    range->mesh = mesh;
    range->lo = half ? mid : lo;
    range->hi = half ? hi : mid;
    out.push_back(std::move(range));
  }
}

}  // namespace shl::reyes
