#include "renderer/reyes/outputvars.h"

#include <map>

namespace shl::reyes {
namespace {

// The grid's own value of a global or primitive variable: per point
// (varying) or one for all; nullptr when it has none of that size.
const float* GridValue(const Grid& g, const std::string& name, int comps, bool* varying) {
  const std::map<std::string, const std::vector<float>*> arrays = {
      {"P", &g.P},   {"N", &g.N},   {"Ng", &g.Ng}, {"I", &g.I}, {"dPdu", &g.dPdu}, {"dPdv", &g.dPdv},
      {"Cs", &g.Cs}, {"Os", &g.Os}, {"Ci", &g.Ci}, {"Oi", &g.Oi}, {"s", &g.s},     {"t", &g.t},
      {"u", &g.u},   {"v", &g.v}};
  const size_t n = size_t(g.Size());
  if (auto it = arrays.find(name); it != arrays.end() && it->second->size() == n * size_t(comps)) {
    *varying = true;
    return it->second->data();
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
