#include "renderer/reyes/patchedges.h"

#include <algorithm>

namespace shl::reyes {
namespace {

// -1, 0, 1 as a is lexicographically below, equal to or above b.
int Compare(const glm::dvec4& a, const glm::dvec4& b) {
  for (int k = 0; k < 4; ++k)
    if (a[k] != b[k]) return a[k] < b[k] ? -1 : 1;
  return 0;
}

}  // namespace

void EdgeCurve::Canonicalize() {
  reversed = false;
  for (int i = 0, j = count - 1; i < j; ++i, --j) {
    const int c = Compare(points[size_t(i)], points[size_t(j)]);
    if (c == 0) continue;  // a closed or symmetric start: the next pair decides
    if (c > 0) {
      std::reverse(points.begin(), points.begin() + count);
      reversed = true;
    }
    return;
  }
}

DVec3 EdgeCurve::Eval(double t) const {
  std::array<glm::dvec4, 4> p = points;
  for (int level = count - 1; level > 0; --level)
    for (int i = 0; i < level; ++i) p[size_t(i)] = (1 - t) * p[size_t(i)] + t * p[size_t(i) + 1];
  return DVec3(p[0]) / p[0].w;
}

}  // namespace shl::reyes
