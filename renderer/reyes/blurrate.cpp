#include "renderer/reyes/blurrate.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include "renderer/reyes/bucketing.h"
#include "renderer/reyes/motion.h"
#include "renderer/reyes/renderer.h"

namespace shl::reyes {
namespace {

constexpr double kShadingRatePerTravel = 0.0833;  // per pixel of travel over the shutter
constexpr double kShadingRatePerCoc = 0.025;      // per square pixel of the circle of confusion's radius

DVec3 BoxCorner(const Box& b, int c) {
  return DVec3((c & 1) ? b.hi.x : b.lo.x, (c & 2) ? b.hi.y : b.lo.y, (c & 4) ? b.hi.z : b.lo.z);
}

// The pixels the slowest corner of p's bound moves over the shutter, at the
// speed of its slowest motion segment over the part of the shutter its
// keys span; 0 when a corner is behind the eye.
double LeastTravel(const Options& o, const Camera& cam, const Primitive& p) {
  const MotionKeys& m = *p.motion;
  const Box still = p.CameraBound();
  if (still.Empty() || m.times.size() < 2) return 0;
  // The bound's corners at key k: the key's own shape (deformation) or the
  // first key's bound, moved by the key's transformation.
  const auto* surface = dynamic_cast<const ParametricSurface*>(&p);
  const auto cornersAt = [&](size_t k, DVec3 out[8]) {
    Box b = still;
    if (surface && k > 0 && k < m.shapes.size() && m.shapes[k]) b = m.shapes[k]->CameraBound();
    for (int c = 0; c < 8; ++c) {
      const DVec3 P = k > 0 ? m.moved[k].Point(BoxCorner(b, c)) : BoxCorner(b, c);
      if (cam.perspective && P.z <= kEyePlane) return false;
      out[c] = cam.ToRaster(P);
    }
    return true;
  };
  DVec3 before[8], after[8];
  if (!cornersAt(0, before)) return 0;
  double speed = 1e300;
  for (size_t k = 1; k < m.times.size(); ++k) {
    if (!cornersAt(k, after)) return 0;
    double least = 1e300;
    for (int c = 0; c < 8; ++c) least = std::min(least, std::hypot(after[c].x - before[c].x, after[c].y - before[c].y));
    const double dt = double(m.times[k]) - double(m.times[k - 1]);
    if (dt > 0) speed = std::min(speed, least / dt);
    std::copy(after, after + 8, before);
  }
  // It moves only while the shutter overlaps its keys' times (before the
  // first key and after the last it holds still).
  const double moving = std::min(double(o.shutter[1]), double(m.times.back())) -
                        std::max(double(o.shutter[0]), double(m.times.front()));
  return speed < 1e300 ? speed * std::max(moving, 0.0) : 0;
}

// The least radius in pixels of the circle of confusion over the bound's depth.
double LeastCircleOfConfusion(const Options& o, const Camera& cam, const Box& b) {
  const double focus = o.focalDistance;
  if (b.lo.z <= kEyePlane || (b.lo.z - focus) * (b.hi.z - focus) <= 0) return 0;
  const double blur = std::min(std::abs(1 / b.lo.z - 1 / focus), std::abs(1 / b.hi.z - 1 / focus));
  const double perUnit = std::min(cam.xRes / std::abs(cam.screen[1] - cam.screen[0]),
                                  cam.yRes / std::abs(cam.screen[3] - cam.screen[2]));
  return DofScale(o, cam) * blur * perUnit;
}

}  // namespace

float BlurShadingRateScale(const Options& o, const Camera& cam, const Primitive& p, const Box& bound) {
  const Attributes& a = *p.attributes;
  double scale = 1;
  if (a.motionFactor > 0 && p.motion && o.shutter[1] > o.shutter[0])
    scale *= std::max(1.0, kShadingRatePerTravel * a.motionFactor * LeastTravel(o, cam, p));
  if (a.focusFactor > 0 && DofScale(o, cam) > 0) {
    const double coc = LeastCircleOfConfusion(o, cam, bound);
    scale *= std::max(1.0, kShadingRatePerCoc * a.focusFactor * coc * coc);
  }
  return float(std::min(scale, 1e6));
}

void UnifyRateGroupScales(std::span<const std::unique_ptr<Primitive>> prims) {
  std::unordered_map<const void*, float> least;
  for (const auto& p : prims)
    if (const void* g = p ? p->RateGroup() : nullptr) {
      auto [it, fresh] = least.try_emplace(g, p->shadingRateScale);
      if (!fresh) it->second = std::min(it->second, p->shadingRateScale);
    }
  if (least.empty()) return;
  for (const auto& p : prims)
    if (const void* g = p ? p->RateGroup() : nullptr) p->shadingRateScale = least[g];
}

// The request (renderer.h): the factors are attributes, as in PRMan.
void Renderer::GeometricApproximation(std::string_view type, float value) {
  if (type == "motionfactor" || type == "focusfactor") {
    if (!(value >= 0)) {
      Warn("GeometricApproximation \"" + std::string(type) + "\" " + std::to_string(value) +
           ": a factor is at least 0, ignored");
      return;
    }
    (type == "motionfactor" ? MutableAttributes().motionFactor : MutableAttributes().focusFactor) = value;
  } else if (type != "flatness") {
    Warn("GeometricApproximation \"" + std::string(type) + "\": unknown type, ignored");
  }
}

}  // namespace shl::reyes
