#include "renderer/reyes/points.h"

#include <cmath>

namespace shl::reyes {

double WidthScale(const Xform& cameraFromObject) { return std::cbrt(std::abs(cameraFromObject.Det3())); }

void AxesFacingTheEye(const DVec3& p, bool perspective, DVec3* a, DVec3* b) {
  DVec3 d = perspective && glm::length(p) > 0 ? glm::normalize(p) : DVec3(0, 0, 1);
  // Any vector across d, then the one completing a x b = -d (toward the eye).
  const DVec3 helper = std::abs(d.y) < 0.9 ? DVec3(0, 1, 0) : DVec3(1, 0, 0);
  *a = glm::normalize(glm::cross(helper, d));
  *b = glm::cross(*a, d);
}

DVec3 PointDisc::Eval(double u, double v) const {
  const double theta = 2 * kPi * u, r = radius * (1 - v);
  return objectFromCamera.Point(centre + r * (std::cos(theta) * axisU + std::sin(theta) * axisV));
}

Widths ReadWidths(const ri::ParamList& params, size_t count) {
  Widths w;
  const ri::Param* width = params.Find("width");
  const bool constantClass = width && width->decl.storage == ri::StorageClass::Constant;
  if (width && !constantClass) {
    if (width->floats.size() == count) w.perElement = width;
    else w.badCount = true, w.given = width->floats.size();
  }
  const ri::Param* constantWidth = params.Find("constantwidth");
  if (constantWidth && !constantWidth->floats.empty()) w.constant = constantWidth->floats[0];
  else if (constantClass && !width->floats.empty()) w.constant = width->floats[0];
  return w;
}

void PointDiscs(const ri::ParamList& params, const Xform& cameraFromObject, bool perspective,
                std::vector<std::unique_ptr<ParametricSurface>>& out, std::vector<std::string>& warnings) {
  const ri::Param* P = params.Find("P");
  if (!P || P->floats.size() < 3 || P->floats.size() % 3 != 0) {
    warnings.push_back("Points: needs \"P\" points, skipped");
    return;
  }
  const size_t n = P->floats.size() / 3;
  const Widths widths = ReadWidths(params, n);
  if (widths.badCount)
    warnings.push_back("Points: \"width\" has " + std::to_string(widths.given) + " values for " + std::to_string(n) +
                       " points, ignored");
  const ri::Param* width = widths.perElement;
  const double constant = widths.constant;
  const bool perPoint = width != nullptr;
  const double scale = WidthScale(cameraFromObject);
  const Xform objectFromCamera = cameraFromObject.Inverse();
  // Variables of one value per point need a list per disc; without them
  // all discs share one.
  bool perPointVars = false;
  for (const ri::Param& p : params)
    perPointVars |= p.name != "P" && p.decl.storage != ri::StorageClass::Constant && p.decl.storage != ri::StorageClass::Uniform;
  const int first[4] = {0, 0, 0, 0};
  const auto shared = std::make_shared<const std::vector<PrimVar>>(PrimVarsFromParams(params, first, 0, first));
  size_t skipped = 0;
  for (size_t i = 0; i < n; ++i) {
    const double w = perPoint ? width->floats[i] : constant;
    if (!(w > 0)) {
      ++skipped;
      continue;
    }
    auto disc = std::make_unique<PointDisc>();
    disc->centre = cameraFromObject.Point(DVec3(P->floats[i * 3], P->floats[i * 3 + 1], P->floats[i * 3 + 2]));
    disc->radius = 0.5 * w * scale;
    AxesFacingTheEye(disc->centre, perspective, &disc->axisU, &disc->axisV);
    disc->objectFromCamera = objectFromCamera;
    const int corners[4] = {int(i), int(i), int(i), int(i)};
    disc->vars = perPointVars ? std::make_shared<const std::vector<PrimVar>>(PrimVarsFromParams(params, corners, 0, corners))
                              : shared;
    out.push_back(std::move(disc));
  }
  if (skipped) warnings.push_back("Points: " + std::to_string(skipped) + " point(s) of width <= 0 skipped");
}

}  // namespace shl::reyes
