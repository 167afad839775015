// Polygon and PointsPolygons as bilinear patches: a quadrilateral face is
// one patch, any other face a fan of triangles, each a patch whose last
// edge is collapsed onto its third vertex. Faces are assumed convex.
#pragma once

#include <memory>
#include <vector>

#include "renderer/reyes/primitive.h"
#include "renderer/ri/target.h"

namespace shl::reyes {

// Appends the patches of the faces nVertices / vertices (indices into the
// "P" array of params) to out; the caller sets attributes and transform.
// Returns the number of faces skipped for referring to missing points.
int PolygonPatches(const ri::ParamList& params, ri::Ints nVertices, ri::Ints vertices,
                   std::vector<std::unique_ptr<ParametricSurface>>& out);

}  // namespace shl::reyes
