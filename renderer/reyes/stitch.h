// Dice rates per piece without cracks. Each piece of a split surface dices
// at a rate of its own (from its own raster extent), so neighbouring grids
// put different numbers of vertices on the line they share. Every such
// line gets one polyline that depends on the line alone: its parameter
// range halved while a half is long or bent on screen (EdgeSegments). Both
// sides dice so that the polyline's vertices are among their own (the
// counts are multiples of the polyline's, EdgeMultiple) and, after
// shading, move the vertices in between onto its straight segments
// (StitchEdges). The shared edge is then the same points joined the same
// way on both sides, before and after displacement, as long as the
// displacement at a point depends on the point's own values (P, N, s, t,
// u, v: bit-identical on both sides, as the polyline's parameters are exact
// binary fractions of the range), not on du, dv or derivatives.
//
// Lines on the outside of the range are shared only across a seam (a
// closed sweep: u = 0 and u = 1 of a full sphere are the same curve).
// Pieces cut off-centre (eye splits) start a range of their own, so the
// cut itself is not stitched.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "renderer/reyes/options.h"
#include "renderer/reyes/primitive.h"

namespace shl::reyes {

struct PieceRates {
  Camera camera;
  double microSide = 1;  // pixels
  double longSegment = 4;  // pixels: polyline segments longer than this on screen are halved
  // The range whose halvings place the edge polylines: the surface part
  // that fixed the rates (the whole surface, or an eye split's piece).
  double u0 = 0, u1 = 1, v0 = 0, v1 = 1;
  bool seamU = false, seamV = false;  // u0 meets u1 (v0 meets v1)
  // Pixels beyond the raster's border (and its filter margin) that still
  // count when a piece measures itself: what displacement can bring into
  // view from off screen.
  double offscreen = 0;
  // --- cracks: the surface's own borders (u or v at 0 or 1) are shared
  // with neighbouring surfaces: their polylines are walked on the border
  // curve (patchedges.h) so that both sides place the same one.
  bool stitchBorders = false;
  // The side and long-segment lengths border curves are halved by: those
  // of the ShadingRate alone, without the primitive's blur scale
  // (blurrate.h), which each patch takes from its own depth and travel, so
  // that neighbouring patches halve their shared border alike under depth
  // of field and motion blur too.
  double borderSide = 1, borderLongSegment = 4;

  PieceRates(const Camera& c) : camera(c) {}

  // --- perf21: each line's halvings, kept as they are decided: a line is
  // walked by the two pieces beside it, each when it fixes its dicing rate
  // and again when it stitches, and every walk evaluated and projected the
  // same midpoints (the split tree asks from several threads, so behind a
  // lock; the halvings do not depend on who asks first).
  struct WalkNode {
    double a, b;           // the parameter interval
    double pa[2], pb[2];   // its ends on screen
    int firstChild = -2;   // -2: not decided yet; -1: a segment of the polyline; else the halves
  };
  mutable std::mutex walkMutex;
  mutable std::map<std::pair<bool, double>, std::vector<WalkNode>> walks;  // by (alongU, at)
};

// The rates of surface s (its current range, its seams).
std::shared_ptr<const PieceRates> MakePieceRates(const ParametricSurface& s, const Camera& camera, double microSide,
                                                int gridSize);

// Whether the line along u at v (alongU) or along v at u is shared with a
// neighbour: inside the range, on a seam, or on a border of a surface that
// stitches its borders.
bool SharedLine(const PieceRates& r, bool alongU, double at);

// The polyline's segments (a, b) along the line that overlap (lo, hi),
// ascending.
void EdgeSegments(const ParametricSurface& s, const PieceRates& r, bool alongU, double at, double lo, double hi,
                  std::vector<std::pair<double, double>>& out);

// The number that the piece's micropolygon count along u (alongU) or v must
// be a multiple of, so that the polylines of its two shared sides across
// that direction fall on its vertices (1 without shared sides).
int EdgeMultiple(const ParametricSurface& s, const PieceRates& r, bool alongU);

// Moves the vertices of grid points P (nu x nv, 3 floats each) on the
// piece's shared sides onto the polylines' segments between the polyline
// vertices they hold. Corners never move. P holds the points of motion key
// `key` (0: shutter open, the grid's own P): a segment end that the piece
// does not hold is the surface's point at that key, so that a moving piece
// meets its neighbours at every time.
void StitchEdges(const ParametricSurface& s, const PieceRates& r, int nu, int nv, std::vector<float>& P,
                 size_t key = 0);

}  // namespace shl::reyes
