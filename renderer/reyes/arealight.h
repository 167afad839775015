// Area lights: the geometry declared after an AreaLightSource (until its
// AttributeEnd) is where the light's shader runs. Each surface point sees
// the light as `Attribute "light" "nsamples"` samples (default 16), each a
// point on the light's surface with the surface's normal there (the light
// shader's P and N), one sample of the illuminance loop each, its Cl
// divided by nsamples: the loop sums to the mean of Cl over the light's
// area (a light that emits per unit area multiplies by its area itself).
//
// Sample k of n at a surface point is the Hammersley point
// ((k + 1/2) / n, Phi_2(k)) of the unit square, shifted by the point's own
// random offset (Cranley-Patterson rotation: neighbouring points do not
// share samples, so penumbrae are noise that falls with n, not n hard
// shadow bands); its first coordinate picks a cell of the light's lattice
// in proportion to area and is reused inside the cell, so a single-cell
// light (a polygon) is stratified exactly. Inside a cell the point is
// bilinear, weighted by its area density, so the estimate is unbiased on
// any lattice.
//
// Shadows: with `Attribute "light" "string shadows" "on"` (BMRT's spelling)
// each sample is tested with an occlusion ray from the surface point to the
// sample point through the frame's ray scene, and Cl is 0 where it is
// blocked. A light shader may instead call transmission()/shadow() itself
// toward its P, which is the sample point. Each shadow ray has its own time
// in the shutter (radical inverse of k in base 3, shifted per point), so
// moving occluders blur their shadows (the shaded points stay where Reyes
// shades them, at shutter open).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/reyes/attributes.h"
#include "renderer/reyes/grid.h"
#include "renderer/sl/vm.h"
#include "util/math.h"

namespace shl::reyes {

class RayScene;
struct FrameShading;

inline constexpr int kDefaultAreaLightSamples = 16;
inline constexpr int kMaxAreaLightSamples = 4096;

// The light's samples and shadow settings: from the attributes of its
// geometry (`Attribute "light" "nsamples"`, `"shadows"`).
struct AreaLightSettings {
  int samples = kDefaultAreaLightSamples;
  bool shadows = false;
};
AreaLightSettings AreaLightSettingsOf(const Attributes& a);

// The camera-space surface of one area light, copied from its geometry
// before the hider frees it; read-only afterwards.
class AreaLightSurface {
 public:
  // Null when the light has no geometry with area (the light then shines
  // from nowhere: nothing).
  static std::shared_ptr<const AreaLightSurface> Build(const Light& light);

  // The point, unit normal (the side the surface's Ng points to) and
  // weight (area density relative to uniform) at (u1, u2) in [0, 1)^2.
  void Sample(float u1, float u2, Vec3& p, Vec3& n, float& weight) const;
  double Area() const { return area_; }
  AreaLightSettings settings;

 private:
  // A bilinear cell p(s, t) = a + s ab + t ac + s t e.
  struct Cell {
    Vec3 a, ab, ac, e;
    float area;
    bool flip;
  };
  std::vector<Cell> cells_;
  std::vector<double> cdf_;  // cumulative cell areas / total
  double area_ = 0;
};

// One grid's view of an area light: places its samples for the grid's
// points and shadows them through rays (may be null: no shadows).
class GridAreaLight : public sl::LightGeometry {
 public:
  // frame: what shading the hits of shadow rays through partly transparent
  // occluders needs (their shaders' Oi).
  GridAreaLight(const AreaLightSurface& surface, const Grid* grid, const RayScene* rays, const FrameShading* frame,
                uint64_t salt)
      : surface_(surface), grid_(grid), rays_(rays), frame_(frame), salt_(salt) {}
  int Samples() const override { return surface_.settings.samples; }
  void Place(const sl::IlluminanceQuery& q, int k, float* P, float* N) const override;
  Status Weigh(const sl::IlluminanceQuery& q, int k, const float* P, float* Cl) const override;

 private:
  const AreaLightSurface& surface_;
  const Grid* grid_;
  const RayScene* rays_;
  const FrameShading* frame_;
  uint64_t salt_;
  mutable std::vector<float> weights_, times_;  // of the last Place, per point
};

}  // namespace shl::reyes
