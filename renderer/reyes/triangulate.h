// Triangulation of a polygon face with holes (GeneralPolygon loops, or a
// non-convex Polygon face): ear clipping in the face's best-fit plane, the
// holes first bridged into the outer boundary. Robust to what RIB files
// contain: repeated points, collinear runs, holes touching the boundary and
// mildly self-intersecting loops give triangles or a clean failure, never a
// crash or an endless loop.
#pragma once

#include <array>
#include <vector>

#include "util/math.h"

namespace shl::reyes {

// pts: the points of every loop, loop after loop (loopSizes[0] points of the
// outer boundary, then each hole's). Appends to tris triangles as indices
// into pts, wound as the outer boundary is (holes may be wound either way).
// Returns false (appending nothing) when the face has no area or no
// triangle could be found: the caller skips it.
bool TriangulateLoops(const std::vector<DVec3>& pts, const std::vector<int>& loopSizes,
                      std::vector<std::array<int, 3>>& tris);

// True when the four points, in order, form a convex quadrilateral (in
// their best-fit plane), which one bilinear patch represents exactly when
// planar.
bool IsConvexQuad(const DVec3 q[4]);

}  // namespace shl::reyes
