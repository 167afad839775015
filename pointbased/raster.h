// The small raster of one shading point's view of the disks: the six faces
// of a cube around the point, resolution x resolution pixels each, so it is
// the same for every normal (Christensen's point-based GI rasterises into
// such a cube). Disks and clusters arrive as circles on the sphere
// (direction, angular radius, colour), nearest first: each covers the part
// of each pixel it overlaps, until the pixel is full, so what lies behind a
// covered pixel is hidden. Within a pixel, coverage at about the same depth
// (one layer: within the thickness of the first disk of the layer) adds up,
// so the disks that tile a surface cover it once; layers further back
// cover only what the ones in front leave, as independent occluders do
// (two overlapping disks at different depths are not counted twice).
#pragma once

#include <vector>

#include "util/math.h"

namespace shl::pointbased {

class CubeRaster {
 public:
  explicit CubeRaster(int resolution);

  int resolution() const { return res_; }
  void Clear();
  // A circle of angular radius rho (radians) around the unit direction d,
  // at distance `depth` with a layer thickness `thickness` (its size).
  // Calls must come in increasing depth.
  void AddDisk(const Vec3& d, float rho, const Vec3& colour, float depth, float thickness);

  struct Coverage {
    float occlusion = 0;  // cosine-weighted covered fraction of the cone
    Vec3 colour{0};       // cosine-weighted colour, `background` where uncovered
  };
  // Over the cone of half-angle coneAngle (at most pi/2) around the unit
  // normal n, weighted by the cosine to n.
  Coverage Integrate(const Vec3& n, float coneAngle, const Vec3& background) const;

 private:
  void AddToPixel(size_t p, float overlap, const Vec3& colour, float depth, float thickness);
  int res_;
  float sigmaMax_;                // the largest pixel's angular radius
  std::vector<Vec3> dir_;         // pixel centres (unit)
  std::vector<float> solidAngle_, sigma_;  // per pixel; sigma: radius of the circle of its solid angle
  std::vector<float> coverage_;   // total, in [0, 1]
  std::vector<float> behind_;     // coverage of the layers before the current one
  std::vector<float> layerEnd_;   // depth where the current layer ends (0: no layer)
  int fullPixels_[6] = {};        // per face: pixels covered (nothing more shows there)
  std::vector<Vec3> colour_;      // premultiplied by coverage
};

}  // namespace shl::pointbased
