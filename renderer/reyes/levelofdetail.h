// Level of detail (RISpec 4.1.5, Detail / DetailRange / RelativeDetail):
// which of an object's representations a frame draws, from the raster area
// of the bound Detail gave.
#pragma once

#include <optional>

#include "renderer/reyes/options.h"
#include "renderer/reyes/xform.h"
#include "renderer/ri/target.h"

namespace shl::reyes {

// The raster-space box around the eight corners of bound (in the space
// cameraFromCurrent maps to camera space), not clamped to the image; none
// when a corner lies at or behind a perspective eye.
struct RasterRect {
  double x0, x1, y0, y1;
};
std::optional<RasterRect> BoundRasterRect(const Options& options, const Xform& cameraFromCurrent,
                                          const ri::Bound& bound);

// The raster area of bound (in the space cameraFromCurrent maps to camera
// space): the box around its eight projected corners, not clamped to the
// image, as Aqsis measures it; infinite when a corner lies at or behind a
// perspective eye (the object is as near as it can be).
double DetailArea(const Options& options, const Xform& cameraFromCurrent, const ri::Bound& bound);

// Whether a representation with DetailRange range (minvisible,
// lowertransition, uppertransition, maxvisible) is drawn at detail area.
// Aqsis and PRMan dissolve between ranges sample by sample over a
// transition (importance from 0 to 1 across it); here the representation
// whose importance interval holds 1/2 is drawn, so ranges that meet draw
// exactly one of them at every detail, the switch in each transition's middle.
bool DetailRangeVisible(double area, const float range[4]);

}  // namespace shl::reyes
