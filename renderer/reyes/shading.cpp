#include "renderer/reyes/shading.h"

#include "renderer/reyes/outputvars.h"
#include "util/random.h"

namespace shl::reyes {

bool Host::SpaceToCurrent(const std::string& space, sl::Matrix16& m) {
  if (space == "current" || space == "camera" || space.empty()) {
    m = sl::Matrix16{};
    return true;
  }
  if (space == "shader" || space == "object") {
    m = cameraFromShader_.ToSl();
    return true;
  }
  if (space == "world") {
    m = frame_.cameraFromWorld.ToSl();
    return true;
  }
  auto it = frame_.spaces.find(space);
  if (it == frame_.spaces.end()) return false;
  m = it->second.ToSl();
  return true;
}

Status Host::Illuminance(const sl::IlluminanceQuery& q, std::vector<sl::LightSample>& lights) {
  if (!lights_) {
    lights.clear();
    return {};
  }
  return lights_->Illuminate(q, lights);
}

Status BindParams(sl::Shader& shader, const std::vector<BoundParam>& params) {
  for (const BoundParam& p : params) {
    Status s = p.strings.empty() ? shader.SetParameter(p.name, p.floats.data(), p.count)
                                 : shader.SetParameter(p.name, p.strings[0]);
    if (!s.ok()) return s;
  }
  return {};
}

namespace {

Status SetGlobals(sl::Shader& sh, const Grid& g) {
  struct G {
    const char* name;
    const std::vector<float>& v;
  };
  const G globals[] = {{"P", g.P},   {"N", g.N},       {"Ng", g.Ng},     {"I", g.I},   {"dPdu", g.dPdu},
                       {"dPdv", g.dPdv}, {"s", g.s}, {"t", g.t},   {"u", g.u},       {"v", g.v},
                       {"Cs", g.Cs}, {"Os", g.Os}, {"Oi", g.Os}};
  for (const G& x : globals)
    if (Status s = sh.SetGlobal(x.name, x.v.data(), true); !s.ok()) return s;
  const float zero[3] = {0, 0, 0};
  for (const char* name : {"du", "dv", "E", "Ci"}) {
    const float* v = zero;
    if (std::string(name) == "du") v = &g.du;
    if (std::string(name) == "dv") v = &g.dv;
    if (Status s = sh.SetGlobal(name, v, false); !s.ok()) return s;
  }
  return {};
}

// Copies a global or output of a run shader onto the grid (3 floats per point).
void Fetch(const sl::Shader& sh, const char* name, const std::vector<float>& fallback, std::vector<float>& out,
           int n) {
  int comps = 0;
  bool varying = false;
  const float* v = sh.Value(name, &comps, &varying);
  if (!v || comps != 3) {
    out = fallback;
    return;
  }
  out.resize(size_t(n) * 3);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) out[size_t(i) * 3 + k] = v[(varying ? size_t(i) * 3 : 0) + k];
}

}  // namespace

Status ShadeGrid(Grid& g, const FrameShading& frame) {
  const Attributes& at = *g.attributes;
  const int n = g.Size();
  const ShaderBinding* surface = at.surface.get();
  static const ShaderBinding kNone;
  sl::Shader sh(surface ? surface->program : frame.defaultSurface);
  sh.SetGrid(n, g.nu, g.nv);
  sh.SetRandomSeed(g.randomSeed);

  // Lights: one shader instance per grid, each with its own shader space.
  std::vector<std::unique_ptr<sl::Shader>> lightShaders;
  std::vector<std::unique_ptr<Host>> lightHosts;
  sl::LightList lightList;
  for (int index : at.lights) {
    const Light& light = frame.lights[size_t(index)];
    if (!light.shader.program) continue;
    auto ls = std::make_unique<sl::Shader>(light.shader.program);
    ls->SetGrid(n, g.nu, g.nv);
    ls->SetRandomSeed(SplitMix64{g.randomSeed + uint64_t(index) + 1}.Next());  // not the surface's values
    lightHosts.push_back(std::make_unique<Host>(frame, light.shader.cameraFromShader, nullptr));
    ls->SetHost(lightHosts.back().get());
    if (Status s = BindParams(*ls, light.shader.params); !s.ok()) return s;
    if (Status s = SetGlobals(*ls, g); !s.ok()) return s;
    lightList.Add(ls.get());
    lightShaders.push_back(std::move(ls));
  }
  Host host(frame, (surface ? *surface : kNone).cameraFromShader, &lightList);
  sh.SetHost(&host);
  if (surface)
    if (Status s = BindParams(sh, surface->params); !s.ok()) return s;
  if (Status s = SetGlobals(sh, g); !s.ok()) return s;
  // Primitive variables named like a shader parameter override it.
  for (const GridVar& v : g.vars) {
    const int r = sh.program().FindReg(v.name, sl::RegKind::Param);
    if (r < 0) continue;
    const bool paramVarying = sh.program().regs[size_t(r)].varying;
    if (paramVarying || !v.varying)
      if (Status s = sh.SetParameter(v.name, v.values.data(), v.varying ? n : 1); !s.ok()) return s;
  }
  if (Status s = sh.Run(); !s.ok()) return s;
  Fetch(sh, "Ci", g.Cs, g.Ci, n);
  Fetch(sh, "Oi", g.Os, g.Oi, n);
  StoreOutputVariables(sh, frame.aovs, g);
  return {};
}

}  // namespace shl::reyes
