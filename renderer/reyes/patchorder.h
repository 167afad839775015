// A mesh's face patches in spatial order (a Morton curve of their centres),
// so that the halves a PolygonMesh range splits into (polygonmesh.h) are
// compact pieces of the surface, as the halves of a parametric patch are.
//
// In file order the halves of a big mesh are scattered over all of it
// (meshes refined by longest-edge splits append each new triangle at the
// end), so every piece down to a few faces spans every bucket the mesh
// touches: the frame's split tree (splittree.h) frees a piece after its
// last bucket, so such a tree stayed whole until the mesh was done. The
// 346k-triangle bunny's bake (Hider "null") peaked at 635 MB, 450 MB of it
// split nodes and pieces.
#pragma once

#include <vector>

#include "renderer/reyes/polygon.h"

namespace shl::reyes {

// Sorts patches by the Morton code of their corners' centre in the bound of
// all centres (ties keep their order: the result depends on nothing else).
void SortPatchesSpatially(const ri::ParamList& params, ri::Ints vertices, std::vector<FacePatch>& patches);

}  // namespace shl::reyes
