// Helpers of the geometry tests (subdivision meshes, points, curves): an
// orthographic 128x128 view of [-2,2]^2, the area its alpha covers, and a
// render that counts a warning as a failure.
#pragma once

#include <string>

#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/sl/services_testutil.h"

namespace shl::reyes {

// One pixel is 1/32 x 1/32 units.
inline std::string Ortho128() {
  return "Format 128 128 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
         "PixelSamples 4 4\nPixelFilter \"box\" 1 1\n";
}

// Covered area in units^2 of an Ortho128 image.
inline double CoveredArea(const Image& img) {
  double s = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) s += img.At(x, y)[3];
  return s / (32.0 * 32.0);
}

// Renders rib; the first warning, if any, becomes the error.
inline Rendered RenderQuietly(const std::string& rib) {
  sl::testing::Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered r = RenderRib(rib);
  if (r.error.empty() && !rec.messages.empty()) r.error = "warned: " + rec.messages[0];
  return r;
}

}  // namespace shl::reyes
