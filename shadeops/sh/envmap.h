// Equirectangular (lat-long) environment maps <-> RGB SH coefficients.
//
// Lat-long convention (the thesis' z-up spherical coordinates): a W x H map
// with W == 2H; texel (x, y) covers phi in [2pi x/W, 2pi (x+1)/W) (phi from +x
// towards +y) and theta in [pi y/H, pi (y+1)/H) (row 0 touches +z). Its
// solid angle is exactly (2pi/W)(cos theta0 - cos theta1), so projection is
// exact for a piecewise-constant map up to the per-texel centre evaluation.
// LatLongLayout::Blender reads maps made for Blender's world (z up too, but
// the centre column faces +x and phi decreases to the right: phi = pi - 2pi u),
// such as the studio lights of Debian's blender-data package.
// ProjectLatLong reads RGB (1-channel maps are grey; extra channels ignored),
// accumulates in double, and rejects maps that are not 2:1, hold NaN/Inf, or
// whose coefficients do not fit a float (values near the float maximum);
// ProjectLatLongFile also reports unreadable files. RenderLatLong is the
// inverse: it evaluates an RGB SH function (e.g. irradiance from
// ShIrradianceRgb) at every texel.
#pragma once

#include <string>
#include <vector>

#include "shadeops/sh/projection.h"
#include "util/error.h"
#include "util/imageio.h"
#include "util/math.h"

namespace shl {

enum class LatLongLayout { Thesis, Blender };
Expected<LatLongLayout> ParseLatLongLayout(const std::string& name);  // thesis, blender

struct ShRgb {
  int bands = 0;
  std::vector<Vec3> coefficients;  // ShIndex order, (r, g, b) each
};

// Direction at the centre of texel (x, y) of a width x height lat-long map.
DVec3 LatLongDirection(double x, double y, int width, int height,
                       LatLongLayout layout = LatLongLayout::Thesis);
// Solid angle of row y's texels.
double LatLongTexelSolidAngle(int y, int width, int height);

// `name` is used in error messages (e.g. the file name).
Expected<ShRgb> ProjectLatLong(const Image& map, int bands, ShWindow window = ShWindow::None,
                               const std::string& name = "environment map",
                               LatLongLayout layout = LatLongLayout::Thesis);
Expected<ShRgb> ProjectLatLongFile(const std::string& path, int bands,
                                   ShWindow window = ShWindow::None,
                                   LatLongLayout layout = LatLongLayout::Thesis);

// The irradiance environment of RGB lighting (ShConvolveIrradiance, done in
// double); fails, naming `name`, if a coefficient is beyond the float range.
Expected<ShRgb> ShIrradianceRgb(const ShRgb& lighting, const std::string& name);

// Renders sh into a width x (width/2) RGB lat-long image; width must be even
// and >= 2. Values are evaluated at texel centres; a texel beyond the float
// range is an error. `name` begins error messages.
Expected<Image> RenderLatLong(const ShRgb& sh, int width,
                              LatLongLayout layout = LatLongLayout::Thesis,
                              const std::string& name = "SH lat-long render");

}  // namespace shl
