// Depth of field in the hider: samples behind an opaque surface skip the
// exact test. A still micropolygon seen through a lens point has its
// corners at p_c + k_c * l (raster), and the hider gives a sample inside
// one of its triangles the depth l0 z_a + l1 z_b + l2 z_c from barycentric
// weights computed in float. Those weights are each at least 0 and sum to
// 1 within a bound set by the triangle's shape (the rounding of its edge
// functions against its area), so the depth is at least the least corner
// depth minus that bound. A sample whose nearest opaque depth is no
// farther than this floor keeps nothing from the micropolygon (Insert
// drops it), so it need not be tested: the image is the same, bit for bit.
#pragma once

namespace shl::reyes {

// The floor for the quad with raster corners p (lens point 0), shifts k
// per unit of lens point on each axis (|l| <= 1 on each), as the hider
// applies them, and depths z (the float camera depths it interpolates),
// split as the hider splits it into triangles (0, 1, 2) and (0, 2, 3).
// -infinity when no useful floor exists (a triangle so thin, or so
// deformed by the lens, that its weights may sum to much less than 1, or a
// corner at or before the eye).
float StillQuadDepthFloor(const double p[4][2], const double k[4][2], const float z[4]);

}  // namespace shl::reyes
