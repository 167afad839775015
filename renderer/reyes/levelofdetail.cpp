#include "renderer/reyes/levelofdetail.h"

#include <algorithm>
#include <limits>

namespace shl::reyes {

std::optional<RasterRect> BoundRasterRect(const Options& options, const Xform& cameraFromCurrent,
                                          const ri::Bound& bound) {
  const Camera camera(options);
  RasterRect r{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
               std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (int k = 0; k < 8; ++k) {
    const DVec3 c =
        cameraFromCurrent.Point(DVec3(bound[(k & 1) ? 1 : 0], bound[(k & 2) ? 3 : 2], bound[(k & 4) ? 5 : 4]));
    if (camera.perspective && c.z <= 0) return std::nullopt;
    const DVec3 p = camera.ToRaster(c);
    r.x0 = std::min(r.x0, p.x), r.x1 = std::max(r.x1, p.x), r.y0 = std::min(r.y0, p.y), r.y1 = std::max(r.y1, p.y);
  }
  return r;
}

double DetailArea(const Options& options, const Xform& cameraFromCurrent, const ri::Bound& bound) {
  const auto r = BoundRasterRect(options, cameraFromCurrent, bound);
  return r ? (r->x1 - r->x0) * (r->y1 - r->y0) : std::numeric_limits<double>::infinity();
}

bool DetailRangeVisible(double area, const float range[4]) {
  // Importance rises from 0 to 1 over [minvisible, lowertransition] and
  // falls back over [uppertransition, maxvisible]; the representation is
  // drawn where it is above 1/2 on both sides.
  const double minVisible = range[0], lower = range[1], upper = range[2], maxVisible = range[3];
  const bool aboveLow = lower > minVisible ? area >= 0.5 * (minVisible + lower) : area >= lower;
  // RIB writes "no upper limit" as 1e38 (a float: compared as one).
  const bool belowHigh = range[2] >= 1e38f || (maxVisible > upper ? area < 0.5 * (upper + maxVisible) : area < upper);
  return aboveLow && belowHigh;
}

}  // namespace shl::reyes
