#include "renderer/reyes/patchorder.h"

#include <algorithm>
#include <cstdint>

#include "util/morton.h"

namespace shl::reyes {

void SortPatchesSpatially(const ri::ParamList& params, ri::Ints vertices, std::vector<FacePatch>& patches) {
  const ri::Param* P = params.Find("P");
  if (!P || patches.size() < 3) return;
  std::vector<Vec3> centres(patches.size());
  Vec3 lo(INFINITY), hi(-INFINITY);
  for (size_t i = 0; i < patches.size(); ++i) {
    Vec3 c(0);
    for (int k = 0; k < 4; ++k) {
      const float* p = &P->floats[size_t(vertices[size_t(patches[i].base + patches[i].local[k])]) * 3];
      c += Vec3(p[0], p[1], p[2]);
    }
    centres[i] = c * 0.25f;
    lo = glm::min(lo, centres[i]), hi = glm::max(hi, centres[i]);
  }
  // One scale for the three axes keeps the curve's cells cubes.
  const float extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  const float scale = extent > 0 ? float((1 << 21) - 1) / extent : 0.f;
  std::vector<std::pair<uint64_t, uint32_t>> keys(patches.size());
  for (size_t i = 0; i < patches.size(); ++i) {
    const Vec3 q = (centres[i] - lo) * scale;
    keys[i] = {morton::Encode(uint32_t(q.x), uint32_t(q.y), uint32_t(q.z)), uint32_t(i)};
  }
  std::sort(keys.begin(), keys.end());  // the index breaks ties: file order
  std::vector<FacePatch> sorted(patches.size());
  for (size_t i = 0; i < keys.size(); ++i) sorted[i] = patches[keys[i].second];
  patches = std::move(sorted);
}

}  // namespace shl::reyes
