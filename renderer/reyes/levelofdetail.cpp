#include "renderer/reyes/levelofdetail.h"

#include <algorithm>
#include <limits>

namespace shl::reyes {

double DetailArea(const Options& options, const Xform& cameraFromCurrent, const ri::Bound& bound) {
  const Camera camera(options);
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (int k = 0; k < 8; ++k) {
    const DVec3 c =
        cameraFromCurrent.Point(DVec3(bound[(k & 1) ? 1 : 0], bound[(k & 2) ? 3 : 2], bound[(k & 4) ? 5 : 4]));
    if (camera.perspective && c.z <= 0) return std::numeric_limits<double>::infinity();
    const DVec3 r = camera.ToRaster(c);
    x0 = std::min(x0, r.x), x1 = std::max(x1, r.x), y0 = std::min(y0, r.y), y1 = std::max(y1, r.y);
  }
  return (x1 - x0) * (y1 - y0);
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
