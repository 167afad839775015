#include "pointbased/gridshading.h"

#include <algorithm>
#include <vector>

namespace shl::pointbased {

namespace {

// Looks up the listed points of the grid together (neighbours share their
// far field in ShadeMany) and marks them known.
void LookUp(PointBasedShader& shader, const SurfelTree& tree, const Vec3* P, const Vec3* N,
            const std::vector<uint32_t>& which, PointBasedResult* out, std::vector<uint8_t>& known) {
  if (which.empty()) return;
  std::vector<Vec3> ps, ns;
  ps.reserve(which.size()), ns.reserve(which.size());
  for (const uint32_t k : which) ps.push_back(P[k]), ns.push_back(N[k]);
  std::vector<PointBasedResult> results(which.size());
  shader.ShadeMany(tree, ps.data(), ns.data(), which.size(), results.data());
  for (size_t m = 0; m < which.size(); ++m) out[which[m]] = results[m], known[which[m]] = 1;
}

// Vertex i of a row of `count` is looked up in the first pass: every other
// one and the last, so each vertex between has one on either side.
bool OnLattice(int i, int count) { return i % 2 == 0 || i == count - 1; }

}  // namespace

size_t ShadeGrid(PointBasedShader& shader, const SurfelTree& tree, const Vec3* P, const Vec3* N,
                 const uint8_t* active, int nu, int nv, float maxVariation, PointBasedResult* out) {
  const size_t n = size_t(std::max(nu, 0)) * size_t(std::max(nv, 0));
  auto isActive = [&](size_t k) { return !active || active[k]; };
  std::vector<uint8_t> known(n, 0);
  std::vector<uint32_t> todo;
  const bool interpolate = maxVariation > 0;  // false for NaN too
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const size_t k = size_t(j) * size_t(nu) + size_t(i);
      if (isActive(k) && (!interpolate || (OnLattice(i, nu) && OnLattice(j, nv)))) todo.push_back(uint32_t(k));
    }
  size_t lookedUp = todo.size();
  LookUp(shader, tree, P, N, todo, out, known);
  if (!interpolate) return lookedUp;
  todo.clear();
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const size_t k = size_t(j) * size_t(nu) + size_t(i);
      if (!isActive(k) || known[k]) continue;
      // The lattice vertices around it: itself along a lattice row or column.
      const int i0 = OnLattice(i, nu) ? i : i - 1, i1 = OnLattice(i, nu) ? i : i + 1;
      const int j0 = OnLattice(j, nv) ? j : j - 1, j1 = OnLattice(j, nv) ? j : j + 1;
      const size_t corners[4] = {size_t(j0) * size_t(nu) + size_t(i0), size_t(j0) * size_t(nu) + size_t(i1),
                                 size_t(j1) * size_t(nu) + size_t(i0), size_t(j1) * size_t(nu) + size_t(i1)};
      bool agree = true;
      float lo[4], hi[4];
      for (int c = 0; c < 4 && agree; ++c) {
        if (!(agree = known[corners[c]] != 0)) break;
        const PointBasedResult& r = out[corners[c]];
        const float v[4] = {r.occlusion, r.indirect.x, r.indirect.y, r.indirect.z};
        for (int m = 0; m < 4; ++m) {
          lo[m] = c == 0 ? v[m] : std::min(lo[m], v[m]);
          hi[m] = c == 0 ? v[m] : std::max(hi[m], v[m]);
        }
      }
      for (int m = 0; m < 4 && agree; ++m) agree = hi[m] - lo[m] <= maxVariation;
      if (!agree) {
        todo.push_back(uint32_t(k));
        continue;
      }
      PointBasedResult mean;
      for (const size_t c : corners) mean.occlusion += 0.25f * out[c].occlusion, mean.indirect += 0.25f * out[c].indirect;
      out[k] = mean;
    }
  lookedUp += todo.size();
  LookUp(shader, tree, P, N, todo, out, known);
  return lookedUp;
}

}  // namespace shl::pointbased
