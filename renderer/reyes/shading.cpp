#include "renderer/reyes/shading.h"

#include "renderer/reyes/arealight.h"
#include "renderer/reyes/cull.h"
#include "renderer/reyes/displacement.h"
#include "renderer/reyes/outputvars.h"
#include "renderer/reyes/pointocclusion.h"
#include "renderer/reyes/raytracing.h"
#include "renderer/reyes/traceshadeops.h"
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

Status Host::Gather(const sl::GatherQuery& q, uint8_t* hit) {
  if (!frame_.rays) return sl::ShadingHost::Gather(q, hit);
  if (!GatherShadesHits(q)) return TraceGather(*frame_.rays, grid_, q, hit, nullptr, frame_.warnings.get());
  std::vector<GatherHit> hits;
  if (Status s = TraceGather(*frame_.rays, grid_, q, hit, &hits, frame_.warnings.get()); !s.ok()) return s;
  return ShadeGatherHits(*frame_.rays, frame_, q, hits);
}

bool Host::CanGatherBatch(const sl::GatherQuery& q) { return frame_.rays && GatherBatches(q); }

// --- rendersh
const std::vector<int>* Host::Micropolygons() {
  return grid_ && !grid_->micropolygons.empty() ? &grid_->micropolygons : nullptr;
}

Status Host::GatherBatch(const sl::GatherQuery& q, int first, int count, sl::GatherSamples& out) {
  if (!frame_.rays) return sl::ShadingHost::GatherBatch(q, first, count, out);
  return TraceGatherBatch(*frame_.rays, grid_, q, first, count, out, frame_.warnings.get());
}

Status Host::Service(const std::string& function, int n, const uint8_t* mask, const std::vector<sl::NamedArg>& args,
                     std::vector<sl::NamedArg>& options, float* out) {
  if ((function == "occlusion" || function == "indirectdiffuse") && AsksPointBased(options))
    return PointBasedService(frame_, grid_, function, n, mask, args, options, out);  // pointocclusion.h
  if (function == "occlusion" && frame_.rays) {
    return TraceOcclusion(*frame_.rays, grid_, n, mask, args, options, out);
  }
  // --- trace: trace(), transmission(), shadow("raytrace"), indirectdiffuse() (traceshadeops.h)
  if (frame_.rays) {
    const TraceCall call{*frame_.rays, frame_, grid_, n, mask};
    if (function == "trace") return TraceColor(call, args, options, out);
    if (function == "transmission") return TraceTransmission(call, args, options, out);
    if (function == "shadow") return TraceShadow(call, args, options, out);
    if (function == "indirectdiffuse") return TraceIndirectDiffuse(call, args, options, out);
  }
  if (function == "shadow") {
    // "raytrace" named by a string computed at run time: no scene was built.
    if (frame_.warnings->First("shadow raytrace without scene"))
      Report(Severity::Warning, {}, "shadow(\"raytrace\"): the frame has no ray-tracing scene; unshadowed");
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) out[size_t(i) * 3 + k] = 0;
    return {};
  }
  return sl::ShadingHost::Service(function, n, mask, args, options, out);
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
    if (&out != &fallback) out = fallback;
    return;
  }
  out.resize(size_t(n) * 3);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) out[size_t(i) * 3 + k] = v[(varying ? size_t(i) * 3 : 0) + k];
}

}  // namespace

namespace {

// A shader of the grid with the host that answers it: its own shader space,
// the grid's attributes, the lights (surface and atmosphere) and plugins.
// The instance is the frame's pool's (reused, Reset by Prepare).
struct GridShader {
  ShaderPool::Lease lease;
  sl::Shader& sh;
  Host host;
  GridShader(std::shared_ptr<const sl::Program> program, const FrameShading& frame, const Xform& cameraFromShader,
             sl::LightList* lights)
      : lease(ShaderPool::Acquire(frame.shaderPool.get(), std::move(program))),
        sh(lease.shader()),
        host(frame, cameraFromShader, lights) {}
};

// Binds everything a shader of grid g sees: grid size, seed, host, plugins,
// the binding's parameters, the globals and the primitive variables named
// like its parameters.
Status Prepare(GridShader& gs, const ShaderBinding* binding, const Grid& g, const FrameShading& frame, uint64_t seed,
               bool flipNormals) {
  sl::Shader& sh = gs.sh;
  const int n = g.Size();
  sh.Reset(n, g.nu, g.nv);  // as a new instance: no parameter of an earlier grid stays bound
  sh.SetRandomSeed(seed);
  sh.SetFlipCalculatedNormals(flipNormals);
  gs.host.SetAttributes(g.attributes);
  gs.host.SetGrid(&g);
  sh.SetHost(&gs.host);
  if (frame.plugins && !gs.lease.pluginsBound()) {
    if (Status s = sh.SetPluginHost(frame.plugins); !s.ok()) return s;
    gs.lease.pluginsBound() = true;
  }
  if (binding)
    if (Status s = BindParams(sh, binding->params); !s.ok()) return s;
  if (Status s = SetGlobals(sh, g); !s.ok()) return s;
  for (const GridVar& v : g.vars) {
    const int r = sh.program().FindReg(v.name, sl::RegKind::Param);
    if (r < 0) continue;
    const bool paramVarying = sh.program().regs[size_t(r)].varying;
    if (paramVarying || !v.varying)
      if (Status s = sh.SetParameter(v.name, v.values.data(), v.varying ? n : 1); !s.ok()) return s;
  }
  return {};
}

// The name a shader is reported by.
std::string ShaderName(const ShaderBinding& b) { return b.program ? b.program->name : std::string("?"); }

}  // namespace

namespace {

// The grid's displacement shader, if it has one: moves P, recomputes N and
// Ng; the shader is kept for the surface's displacement() messages. sign
// is the grid's NormalSign.
Status RunDisplacement(Grid& g, const FrameShading& frame, float sign, std::unique_ptr<GridShader>& displacement) {
  const Attributes& at = *g.attributes;
  const int n = g.Size();
  const bool flip = sign < 0;
  if (at.displacement && at.displacement->program) {
    displacement = std::make_unique<GridShader>(at.displacement->program, frame, at.displacement->cameraFromShader, nullptr);
    if (Status s = Prepare(*displacement, at.displacement.get(), g, frame, SplitMix64{g.randomSeed ^ 0xd15}.Next(), flip);
        !s.ok())
      return s;
    if (Status s = displacement->sh.Run(); !s.ok()) return s;
    std::vector<float> P, N;
    Fetch(displacement->sh, "P", g.P, P, n);
    Fetch(displacement->sh, "N", g.N, N, n);
    const DVec3 moved = ApplyDisplacement(g, sign, P, N, frame.options.perspective);
    WarnBeyondBound(*frame.warnings, ShaderName(*at.displacement), moved,
                    DVec3(g.displacementPad[0], g.displacementPad[1], g.displacementPad[2]));
  }
  return {};
}

}  // namespace

Status DisplaceGrid(Grid& g, const FrameShading& frame) {
  std::unique_ptr<GridShader> displacement;
  return RunDisplacement(g, frame, NormalSign(g), displacement);
}

// --- layers: the grid's surface shader, or each layer of its shader group
// in turn: a layer starts from the Ci and Oi the one before it left, and
// its connected inputs take the outputs of earlier layers. `run` ends with
// the surface (the last layer), the one the caller reads Ci/Oi/AOVs from.
Status RunSurface(const Grid& g, const FrameShading& frame, bool flip, sl::LightList& lights,
                  const GridShader* displacement, std::vector<std::unique_ptr<GridShader>>& run) {
  static const ShaderBinding kNone;
  const Attributes& at = *g.attributes;
  const ShaderGroup* group = at.surfaceGroup.get();
  const size_t count = group ? group->layers.size() : 1;
  const int n = g.Size();
  for (size_t k = 0; k < count; ++k) {
    const ShaderBinding* b = group ? group->layers[k].get() : at.surface.get();
    run.push_back(std::make_unique<GridShader>(b ? b->program : frame.defaultSurface, frame,
                                               (b ? *b : kNone).cameraFromShader, &lights));
    GridShader& layer = *run.back();
    // The last layer keeps the seed a lone surface has, so a one-layer group
    // renders as its Surface does.
    const uint64_t seed = k + 1 == count ? g.randomSeed : SplitMix64{g.randomSeed ^ (0x5ade7 + k)}.Next();
    if (Status s = Prepare(layer, b, g, frame, seed, flip); !s.ok()) return s;
    if (displacement) layer.sh.SetMessageShader("displacement", &displacement->sh);
    if (k > 0) {
      std::vector<float> ci, oi;
      Fetch(run[k - 1]->sh, "Ci", g.Cs, ci, n);
      Fetch(run[k - 1]->sh, "Oi", g.Os, oi, n);
      if (Status s = layer.sh.SetGlobal("Ci", ci.data(), true); !s.ok()) return s;
      if (Status s = layer.sh.SetGlobal("Oi", oi.data(), true); !s.ok()) return s;
      for (const ShaderConnection& c : group->connections) {
        if (size_t(c.to) != k) continue;
        int comps = 0;
        bool varying = false;
        const float* v = run[size_t(c.from)]->sh.Value(c.output, &comps, &varying);
        if (!v) continue;
        const int r = layer.sh.program().FindReg(c.input, sl::RegKind::Param);
        if (r < 0) {  // a global (Cs, N, ...), if the layer reads it
          if (layer.sh.program().FindReg(c.input, sl::RegKind::Global) >= 0)
            if (Status s = layer.sh.SetGlobal(c.input, v, varying); !s.ok()) return s;
          continue;
        }
        // A uniform input takes the first point's value of a varying output;
        // a varying input, a uniform output's value at every point.
        std::vector<float> spread;
        const bool intoVarying = layer.sh.program().regs[size_t(r)].varying;
        if (intoVarying && !varying) {
          for (int i = 0; i < n; ++i) spread.insert(spread.end(), v, v + comps);
          v = spread.data();
        }
        if (Status s = layer.sh.SetParameter(c.input, v, intoVarying ? n : 1); !s.ok()) return s;
      }
    }
    if (Status s = layer.sh.Run(); !s.ok()) return s;
  }
  return {};
}

namespace {

// --- lights: whether grid g shaded for its Oi alone needs its lights: when
// its surface's Oi may depend on them, or a layered surface or an
// atmosphere (not looked into) may change it.
bool OpacityNeedsLights(const Attributes& at, const FrameShading& frame) {
  if (at.surfaceGroup || (at.atmosphere && at.atmosphere->program)) return true;
  const sl::Program* surface = at.surface && at.surface->program ? at.surface->program.get() : frame.defaultSurface.get();
  return surface && frame.opacityLightUse->NeedsLights(*surface);
}

}  // namespace

Status ShadeGrid(Grid& g, const FrameShading& frame, const AovLayout* outputs, bool opacityOnly) {
  const Attributes& at = *g.attributes;
  const int n = g.Size();
  // --- features: a one-sided grid wholly facing away is never sampled: not shaded either.
  if (CullBackfacingGrid(g)) {
    g.Ci.assign(size_t(n) * 3, 0.f), g.Oi.assign(size_t(n) * 3, 0.f);
    g.aov.assign(size_t(n) * size_t((outputs ? *outputs : frame.aovs).comps), 0.f);
    return {};
  }
  const float sign = NormalSign(g);
  const bool flip = sign < 0;

  // Displacement first: it moves P, and everything after sees the moved grid.
  std::unique_ptr<GridShader> displacement;
  if (Status s = RunDisplacement(g, frame, sign, displacement); !s.ok()) return s;

  // Lights: one shader instance per grid, each with its own shader space.
  std::vector<std::unique_ptr<GridShader>> lightShaders;
  std::vector<std::unique_ptr<GridAreaLight>> areaLights;  // --- area: where area lights' samples are
  sl::LightList lightList;
  const bool lit = !opacityOnly || OpacityNeedsLights(at, frame);
  for (int index : at.lights) {
    if (!lit) break;
    const Light& light = frame.lights[size_t(index)];
    if (!light.shader.program) continue;
    const AreaLightSurface* surface =
        size_t(index) < frame.areaLights.size() ? frame.areaLights[size_t(index)].get() : nullptr;
    if (light.area && !surface) continue;  // --- area: no surface, no light
    auto ls = std::make_unique<GridShader>(light.shader.program, frame, light.shader.cameraFromShader, nullptr);
    // Not the surface's random values.
    if (Status s = Prepare(*ls, &light.shader, g, frame, SplitMix64{g.randomSeed + uint64_t(index) + 1}.Next(), flip);
        !s.ok())
      return s;
    if (surface)
      areaLights.push_back(std::make_unique<GridAreaLight>(*surface, &g, frame.rays.get(), &frame, uint64_t(index) * 0x9e37 + 0xa4ea));
    lightList.Add(&ls->sh, surface ? areaLights.back().get() : nullptr);
    lightShaders.push_back(std::move(ls));
  }

  std::vector<std::unique_ptr<GridShader>> surfaceLayers;
  if (Status s = RunSurface(g, frame, flip, lightList, displacement.get(), surfaceLayers); !s.ok()) return s;
  GridShader& sf = *surfaceLayers.back();
  Fetch(sf.sh, "Ci", g.Cs, g.Ci, n);
  Fetch(sf.sh, "Oi", g.Os, g.Oi, n);
  StoreOutputVariables(sf.sh, outputs ? *outputs : frame.aovs, g);

  // Atmosphere: the volume between the eye and the surface changes Ci and Oi.
  if (at.atmosphere && at.atmosphere->program) {
    GridShader atm(at.atmosphere->program, frame, at.atmosphere->cameraFromShader, &lightList);
    if (Status s = Prepare(atm, at.atmosphere.get(), g, frame, SplitMix64{g.randomSeed ^ 0xa7}.Next(), flip); !s.ok())
      return s;
    if (Status s = atm.sh.SetGlobal("Ci", g.Ci.data(), true); !s.ok()) return s;
    if (Status s = atm.sh.SetGlobal("Oi", g.Oi.data(), true); !s.ok()) return s;
    atm.sh.SetMessageShader("surface", &sf.sh);
    if (displacement) atm.sh.SetMessageShader("displacement", &displacement->sh);
    if (Status s = atm.sh.Run(); !s.ok()) return s;
    // Where the shader has no Ci/Oi of its own the grid keeps the surface's.
    Fetch(atm.sh, "Ci", g.Ci, g.Ci, n);
    Fetch(atm.sh, "Oi", g.Oi, g.Oi, n);
  }
  return {};
}

}  // namespace shl::reyes
