// Grids of a polygon mesh's own vertices, each shaded once, for frames
// that shade only for the shaders' side effects (Hider "null": a RenderSH
// bake). A range of faces smaller than a micropolygon (polygonmesh.h's grids
// of faces) otherwise shades four corners per face, so a vertex of a
// triangle mesh, shared by about six faces, runs the shader (256 gather rays
// in shBake) some twenty times; here it runs once and each face keeps the
// indices of its four patch corners (Grid::micropolygons), which bake3d's
// "interpolate" reads as that face's micropolygon. The grid is no lattice
// (nu vertices by one row), so it is used only where nothing needs one:
// nothing is sampled (the null hider), no displacement, and shaders whose
// every call works point by point (pure built-ins, bake3d, plugins) and
// that run light loops only over lights that are pointwise too (a light
// shader runs on the surface's grid: one taking derivatives or filtering a
// shadow map would read neighbours a grid of vertices does not have).
#pragma once

#include "renderer/reyes/polygonmesh.h"

namespace shl::reyes {

struct Camera;
struct Grid;

// Whether every light of on (indices into the frame's lights) shades point
// by point: no area light, and each call and statement of its shader
// pointwise, as for the surface (a BakeSHLighting pass' pointlight is; a
// spotlight filtering a shadow map is not).
bool LightsShadePointwise(const std::vector<Light>& lights, const std::vector<int>& on);

// Whether the faces of mesh, drawn with attributes a, may shade their shared
// vertices once (only under a null hider, mesh.hiderNull; light loops only
// when mesh.lightsPointwise).
bool MeshSharesVertices(const PolygonMeshData& mesh, const Attributes& a);

// The distinct mesh points of patches [lo, hi) as a grid of nu points by one
// row, in the order the faces first use them; each point's values are those
// of one face corner on it (the same P, N and vertex variables on any);
// g.micropolygons gets four grid indices per face (its patch corners,
// u-major).
void DiceMeshVertices(const PolygonMeshData& mesh, int lo, int hi, const Primitive& range, const Camera& camera,
                      Grid& g);

}  // namespace shl::reyes
