// The boundary curves of patches, for stitching the edges that neighbouring
// patches share (the patches of a PatchMesh, of the teapot, two Patch
// requests over the same control points). stitch.h places a polyline on
// every line inside one surface from the line alone; a patch's own border
// is the same curve as its neighbour's border, but the neighbour runs it
// in its own parameter (reversed, or along the other direction). So the
// polyline of a border is walked on the curve itself, from its control
// points in an order that depends on the points alone (Canonicalize): two
// patches that hold the same border points walk it the same way, to the
// bit, and put their vertices on the same polyline.
#pragma once

#include <array>

#include "renderer/reyes/xform.h"

namespace shl::reyes {

struct EdgeCurve {
  // Homogeneous (x w, y w, z w, w) object-space Bezier control points of
  // the border: 2 (a line) or 4 (a cubic).
  std::array<glm::dvec4, 4> points{};
  int count = 0;
  // After Canonicalize: the points run from the surface's parameter 1 to
  // 0, so curve parameter t is the surface's 1 - t.
  bool reversed = false;

  // Puts the points in an order fixed by their values (the smaller end
  // first, lexicographically).
  void Canonicalize();
  // The object-space point at curve parameter t (de Casteljau).
  DVec3 Eval(double t) const;
  // The curve parameter of surface parameter t and back (the same map).
  double FromSurface(double t) const { return reversed ? 1 - t : t; }
};

}  // namespace shl::reyes
