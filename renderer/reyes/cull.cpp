#include "renderer/reyes/cull.h"

#include "renderer/reyes/attributes.h"

namespace shl::reyes {

bool CullBackfacingGrid(const Grid& g) {
  const Attributes& a = *g.attributes;
  // --- cracks: a solid's (CSG) back faces are its exits, never culled.
  if (!a.OneSided() || !a.cullBackfacing || (a.displacement && a.displacement->program) ||
      !g.motionTimes.empty())
    return false;
  if (g.Ng.size() != size_t(g.Size()) * 3 || g.I.size() != g.Ng.size()) return false;
  for (int i = 0; i < g.Size(); ++i)
    if (!FacesAway(g, i)) return false;
  return true;
}

}  // namespace shl::reyes
