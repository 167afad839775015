// Polygon, GeneralPolygon, PointsPolygons and PointsGeneralPolygons as
// bilinear patches: a triangle is a patch whose last edge is collapsed onto
// its third vertex, a convex quadrilateral one patch, any other face
// (non-convex, more sides, holes) the triangles of triangulate.h.
#pragma once

#include <memory>
#include <vector>

#include "renderer/reyes/primitive.h"
#include "renderer/ri/target.h"

namespace shl::reyes {

// Appends the patches of the faces nVertices / vertices (indices into the
// "P" array of params) to out; the caller sets attributes and transform.
// Returns the number of faces skipped: bad indices, fewer than 3 vertices,
// no area or points that are not finite.
int PolygonPatches(const ri::ParamList& params, ri::Ints nVertices, ri::Ints vertices,
                   std::vector<std::unique_ptr<ParametricSurface>>& out);

// The same for faces of nLoops[f] loops each (the first the boundary, the
// others holes): nVertices has one count per loop.
int GeneralPolygonPatches(const ri::ParamList& params, ri::Ints nLoops, ri::Ints nVertices, ri::Ints vertices,
                          std::vector<std::unique_ptr<ParametricSurface>>& out);

}  // namespace shl::reyes
