// Polygon, GeneralPolygon, PointsPolygons and PointsGeneralPolygons as
// bilinear patches: a triangle is a patch whose last edge is collapsed onto
// its third vertex, a convex quadrilateral one patch, any other face
// (non-convex, more sides, holes) the triangles of triangulate.h.
#pragma once

#include <memory>
#include <vector>

#include "renderer/reyes/patch.h"
#include "renderer/reyes/primitive.h"
#include "renderer/ri/target.h"

namespace shl::reyes {

// One bilinear patch of a polygon face, before it is made: the face (its
// uniform index), the face's first face-vertex, and the patch's corners as
// positions within the face (u-major; a quad's 0,1,3,2, a triangle's a,b,c,c).
struct FacePatch {
  int face = 0;
  int base = 0;
  int local[4] = {0, 0, 0, 0};
};

// Whether a triangle is kept as a face: finite corners and an area not
// lost to rounding (|cross| above 1e-12 of its longer edge from a,
// squared). Meshes made here (Blobby's) drop what PointsPolygons would skip.
bool TriangleHasArea(const DVec3& a, const DVec3& b, const DVec3& c);

// The patches of the faces of nLoops[f] loops each (the first the boundary,
// the others holes; nVertices has one count per loop, vertices indexes the
// "P" array of params), appended to out in face order. Returns the number of
// faces skipped: bad counts or indices, fewer than 3 vertices, no area or
// points that are not finite.
int PolygonFacePatches(const ri::ParamList& params, ri::Ints nLoops, ri::Ints nVertices, ri::Ints vertices,
                       std::vector<FacePatch>& out);

// The patch fp describes, with its corners' primitive variables; the caller
// sets attributes and transform.
std::unique_ptr<BilinearPatch> MakeFacePatch(const ri::ParamList& params, ri::Ints vertices, const FacePatch& fp);
// The same into an existing patch: its corners and variables replaced, the
// rest (attributes, transform, parameter range) kept, so that dicing many
// faces one after another reuses one patch.
void SetFacePatch(const ri::ParamList& params, ri::Ints vertices, const FacePatch& fp, BilinearPatch& patch);

// Both steps at once: every patch of the faces appended to out.
int GeneralPolygonPatches(const ri::ParamList& params, ri::Ints nLoops, ri::Ints nVertices, ri::Ints vertices,
                          std::vector<std::unique_ptr<ParametricSurface>>& out);

}  // namespace shl::reyes
