// Motion blur: a primitive's positions at the times of a MotionBegin block.
// Transformation blocks give camera-space transforms from the primitive's
// shutter-open position (the first time); deformation blocks (the same
// primitive given once per time with other points) give the primitive of
// each time. Grids are diced and shaded at the first time, as Reyes does,
// and carry their points at every time; the hider moves micropolygons to
// each sample's time.
#pragma once

#include <memory>
#include <vector>

#include "renderer/reyes/primitive.h"

namespace shl::reyes {

struct MotionKeys {
  std::vector<float> times;  // increasing, in shutter time
  // Camera space at time k from camera space at time 0 (the first: identity).
  std::vector<Xform> moved;
  // Deformation: the whole surface at each time (empty: the primitive itself
  // at every time); evaluated at the parameters of the piece being diced.
  std::vector<std::shared_ptr<const ParametricSurface>> shapes;
};

// The camera-space bound of p over all its times.
Box MotionBound(const Primitive& p);

// Fills grid.motionP with the camera-space points of the grid at each time
// after the first (p was diced into grid with nu x nv vertices).
void DiceMotion(const Primitive& p, int nu, int nv, Grid& grid);

// The camera-space point of surface s at whole-surface parameters (u, v)
// at motion key k (0: s itself), rounded to float as a grid holds it: where
// DiceMotion puts a grid point diced there, before shading. Stitching
// (stitch.h) places the polyline ends a piece does not hold with it.
DVec3 MotionKeyPoint(const ParametricSurface& s, size_t k, double u, double v);

// After shading moved the points (displacement): the same offset at every time.
void MoveMotionWithShading(const std::vector<float>& dicedP, Grid& grid);

}  // namespace shl::reyes
