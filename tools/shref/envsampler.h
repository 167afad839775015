// Importance sampling of a lat-long environment map for shref: texels are
// drawn in proportion to luminance times solid angle, then a direction
// uniformly over the texel's solid angle, so the pdf is piecewise constant
// and exact. Lookups are nearest-texel (piecewise constant, as
// ProjectLatLong integrates the map), with the layouts of shadeops/sh/envmap.h
// and shrelight's --map-up.
#pragma once

#include <string>
#include <vector>

#include "shadeops/sh/envmap.h"
#include "util/error.h"
#include "util/imageio.h"
#include "util/math.h"

namespace shl {

class EnvSampler {
 public:
  // mapUpY: the map's +z is the world's +y (shrelight --map-up y: world
  // (x, y, z) is map (x, -z, y)).
  static Expected<EnvSampler> Load(const std::string& path, LatLongLayout layout, bool mapUpY);

  // Radiance arriving from world direction w (unit).
  Vec3 Radiance(const DVec3& w) const;
  // A world direction for uniform numbers u1, u2, u3 in [0, 1), and its pdf
  // (per steradian).
  DVec3 Sample(double u1, double u2, double u3, double& pdf) const;
  double Pdf(const DVec3& w) const;

 private:
  int Texel(const DVec3& mapDir) const;
  DVec3 ToMap(const DVec3& w) const { return mapUpY_ ? DVec3(w.x, -w.z, w.y) : w; }
  DVec3 ToWorld(const DVec3& m) const { return mapUpY_ ? DVec3(m.x, m.z, -m.y) : m; }

  Image map_;
  LatLongLayout layout_ = LatLongLayout::Thesis;
  bool mapUpY_ = false;
  std::vector<double> cdf_;      // over texels, row-major, cdf_.back() == 1
  std::vector<double> density_;  // pdf per steradian of each texel
};

}  // namespace shl
