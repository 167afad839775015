// Curves "linear" and "cubic" (the v basis and step of the Basis
// attribute), "nonperiodic" or "periodic", as ribbons: u across the width,
// v along the curve (0..1 over each whole curve). A ribbon faces the camera
// (its side is across the view direction and the tangent) or, when "N" is
// given, its normal is N. Width: "width" (varying, one per segment end),
// "constantwidth", default 1, in the units of the current space. Each
// segment is one parametric surface over its part of the curve's v range,
// built in camera space.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/reyes/primitive.h"
#include "renderer/ri/target.h"

namespace shl::reyes {

// One curve in camera space, shared by its segments.
struct CurveShape {
  std::vector<DVec3> points;   // control points
  std::vector<double> widths;  // per varying value (segment ends), camera space
  std::vector<DVec3> normals;  // per varying value, or empty: facing the camera
  bool cubic = false, periodic = false, perspective = false;
  int step = 3;
  float basis[16] = {};  // RISpec's row-major basis matrix (cubic)
  int segments = 0;
};

class CurveRibbon : public ParametricSurface {
 public:
  std::shared_ptr<const CurveShape> shape;
  Xform objectFromCamera;
  int segment = 0;  // of the curve: v covers [segment, segment + 1] / segments

  DVec3 Eval(double u, double v) const override;
  std::unique_ptr<ParametricSurface> Clone() const override { return std::make_unique<CurveRibbon>(*this); }
};

// Appends a ribbon per segment of each curve to out (see the top of this
// file). vBasis/vStep: the Basis attribute's. Problems go to warnings.
void CurveRibbons(std::string_view type, ri::Ints nVertices, std::string_view wrap, const ri::ParamList& params,
                  const float vBasis[16], int vStep, const Xform& cameraFromObject, bool perspective,
                  std::vector<std::unique_ptr<ParametricSurface>>& out, std::vector<std::string>& warnings);

}  // namespace shl::reyes
