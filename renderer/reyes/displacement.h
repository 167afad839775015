// Displacement: what a displacement shader changes on a grid (P moved, Ng
// and, unless the shader set it, N recomputed from the moved points) and how
// far its primitive's bound must grow (Attribute "displacementbound") so
// that displaced geometry is not culled before it is shaded.
#pragma once

#include <string>
#include <vector>

#include "renderer/reyes/grid.h"
#include "renderer/reyes/primitive.h"
#include "renderer/reyes/shading.h"

namespace shl::reyes {

// Half-extents, per camera axis, of the displacement bound's sphere: a
// sphere of radius r in a space with transform M to camera space is an
// ellipsoid whose box has half-extent r * |column k of M's linear part|.
DVec3 DisplacementPad(const Attributes& a, const Xform& cameraFromObject);

// The primitive's camera bound over its motion (motion.h) grown by its
// displacement bound: what the hider culls and sorts into buckets with.
Box DisplacedBound(const Primitive& p);

// +1 when the grid's geometric normals follow dPdu x dPdv of its points
// (forward differences, as calculatenormal()), -1 when they oppose it (the
// Orientation of the primitive's handedness).
float NormalSign(const Grid& g);

// Ng (unit) of every point from the grid's points by forward differences
// (calculatenormal()), times sign; points where the differences collapse (a
// sphere's pole) keep their old Ng.
void RecomputeNg(Grid& g, float sign);

// After a displacement shader: moves the grid to P, recomputes Ng and I
// and, where the shader left N as it was, sets N = Ng. sign is the
// undisplaced grid's NormalSign (its orientation, which the new Ng keeps).
// Returns the largest distance, per camera axis, any point moved.
DVec3 ApplyDisplacement(Grid& g, float sign, const std::vector<float>& newP, const std::vector<float>& newN,
                        bool perspective);

// One warning per shader name when a displacement went beyond the bound:
// parts of the primitive may have been culled.
void WarnBeyondBound(OnceWarnings& once, const std::string& shader, const DVec3& moved, const DVec3& pad);

}  // namespace shl::reyes
