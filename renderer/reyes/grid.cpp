#include "renderer/reyes/grid.h"

namespace shl::reyes {

void Grid::Resize(int nuIn, int nvIn) {
  nu = nuIn, nv = nvIn;
  const size_t n = size_t(nu) * size_t(nv);
  for (auto* a : {&P, &N, &Ng, &I, &dPdu, &dPdv, &Cs, &Os, &Ci, &Oi}) a->assign(3 * n, 0.f);
  for (auto* a : {&s, &t, &u, &v}) a->assign(n, 0.f);
  vars.clear();
}

const GridVar* Grid::Var(const std::string& name) const {
  for (const GridVar& g : vars)
    if (g.name == name) return &g;
  return nullptr;
}

}  // namespace shl::reyes
