// Points: each point a disc facing the camera, of diameter "width" (one per
// point, varying or vertex) or "constantwidth" (default 1), in the units of
// the current space. Each disc is a parametric surface over u (the angle)
// and v (from the rim to the centre) built in camera space, so that it
// faces the eye (perspective) or the view direction (orthographic).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/reyes/primitive.h"
#include "renderer/ri/target.h"

namespace shl::reyes {

class PointDisc : public ParametricSurface {
 public:
  DVec3 centre{0};          // camera space
  DVec3 axisU{1, 0, 0}, axisV{0, 1, 0};  // camera space, across the view; axisU x axisV faces the eye
  double radius = 0.5;      // camera space
  Xform objectFromCamera;   // the inverse of the primitive's cameraFromObject

  DVec3 Eval(double u, double v) const override;
  std::unique_ptr<ParametricSurface> Clone() const override { return std::make_unique<PointDisc>(*this); }
  // The rim bulges beyond its 8-step chords by 1 - cos(pi/8) of the radius,
  // well inside a quarter of a lattice cell.
  double BoundPad() const override { return 0.25; }
};

// Appends one disc per point of params' "P" to out; cameraFromObject is
// the transformation the primitives get, perspective the projection.
// Problems (no P, wrong counts, non-positive widths) go to warnings.
void PointDiscs(const ri::ParamList& params, const Xform& cameraFromObject, bool perspective,
                std::vector<std::unique_ptr<ParametricSurface>>& out, std::vector<std::string>& warnings);

// "width" and "constantwidth" of Points and Curves: a per-element "width"
// (not constant class) needs `count` values, else it is dropped (badCount,
// its count in given); the constant is "constantwidth", else a constant
// "width", else 1.
struct Widths {
  const ri::Param* perElement = nullptr;
  double constant = 1;
  bool badCount = false;
  size_t given = 0;
};
Widths ReadWidths(const ri::ParamList& params, size_t count);

// The scale of lengths from object to camera space (the cube root of the
// transformation's volume change), for widths given in object space.
double WidthScale(const Xform& cameraFromObject);

// Two unit vectors across the view at camera-space point p (perpendicular
// to the ray from the eye, or to z when orthographic) with a x b toward
// the eye.
void AxesFacingTheEye(const DVec3& p, bool perspective, DVec3* a, DVec3* b);

}  // namespace shl::reyes
