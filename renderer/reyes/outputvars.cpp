#include "renderer/reyes/outputvars.h"

namespace shl::reyes {
namespace {

// The grid's own value of a global or primitive variable: per point
// (varying) or one for all; nullptr when it has none of that size.
const float* GridValue(const Grid& g, const std::string& name, int comps, bool* varying) {
  // A fixed table, searched in place (this runs per grid and variable).
  static constexpr struct {
    const char* name;
    std::vector<float> Grid::*array;
  } kArrays[] = {{"P", &Grid::P},   {"N", &Grid::N},   {"Ng", &Grid::Ng}, {"I", &Grid::I}, {"dPdu", &Grid::dPdu},
                 {"dPdv", &Grid::dPdv}, {"Cs", &Grid::Cs}, {"Os", &Grid::Os}, {"Ci", &Grid::Ci}, {"Oi", &Grid::Oi},
                 {"s", &Grid::s},   {"t", &Grid::t},   {"u", &Grid::u},   {"v", &Grid::v}};
  const size_t n = size_t(g.Size());
  for (const auto& a : kArrays) {
    if (name != a.name) continue;
    const std::vector<float>& values = g.*a.array;
    if (values.size() != n * size_t(comps)) break;
    *varying = true;
    return values.data();
  }
  if (comps == 1 && (name == "du" || name == "dv")) {
    *varying = false;
    return name == "du" ? &g.du : &g.dv;
  }
  if (const GridVar* v = g.Var(name); v && v->comps == comps) {
    *varying = v->varying;
    return v->values.data();
  }
  return nullptr;
}

}  // namespace

void StoreOutputVariables(const sl::Shader& sh, const AovLayout& layout, Grid& g) {
  const int n = g.Size(), stride = layout.comps;
  g.aov.assign(size_t(n) * size_t(stride), 0.f);
  for (size_t k = 0; k < layout.vars.size(); ++k) {
    const ChannelDecl& var = layout.vars[k];
    int comps = 0;
    bool varying = false;
    const float* v = sh.Value(var.name, &comps, &varying);
    if (!v || comps != var.comps) v = GridValue(g, var.name, var.comps, &varying);
    if (!v) continue;  // this shader and primitive do not have it: 0
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < var.comps; ++c)
        g.aov[size_t(i) * stride + layout.offsets[k] + c] = v[(varying ? size_t(i) * var.comps : 0) + c];
  }
}

}  // namespace shl::reyes
