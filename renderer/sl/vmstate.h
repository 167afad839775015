// Internal: the VM's run-time state, shared by vm.cpp and builtins.cpp.
#pragma once

#include <string>
#include <vector>

#include <map>

#include "renderer/sl/builtins.h"
#include "renderer/sl/gatherwide.h"
#include "renderer/sl/vm.h"
#include "shadeops/host/shadeophost.h"

namespace shl::sl {

struct RegData {
  BaseType type = BaseType::Float;
  int comps = 1;
  bool varying = false;
  int len = -1;                    // current array length (-1: not an array)
  // Point-major: point p's element e starts at p * PointStride() + e * comps,
  // so a point's array is contiguous, as shadeop plugins take arrays (an SH
  // array handed to shProject per gather sample needs no copy in or out).
  std::vector<float> f;
  std::vector<std::string> s;      // strings: one per element (uniform)
  int Points(int n) const { return varying ? n : 1; }
  size_t ElemStride() const { return size_t(comps); }
  size_t PointStride() const { return size_t(comps) * size_t(len < 0 ? 1 : len); }
  // Floats of point p's element e (p is ignored for a uniform register).
  float* At(int p, int e) { return f.data() + (varying ? size_t(p) * PointStride() : 0) + size_t(e) * comps; }
  const float* At(int p, int e) const {
    return f.data() + (varying ? size_t(p) * PointStride() : 0) + size_t(e) * comps;
  }
  void Resize(int n, int newLen) {
    len = newLen;
    int elems = newLen < 0 ? 1 : newLen;
    if (type == BaseType::String) s.assign(size_t(elems), std::string());
    else f.assign(size_t(elems) * Points(n) * comps, 0.f);
  }
};

struct Shader::State {
  std::shared_ptr<const Program> prog;
  int n = 1, uSize = 0, vSize = 0;
  ShadingHost defaultHost;
  ShadingHost* host = &defaultHost;
  std::vector<RegData> regs;
  std::vector<uint8_t> bound;            // per register: parameter bound by the host
  std::vector<const Builtin*> calls;     // resolved Program::calls (null for plugins)
  std::vector<uint8_t> lit;              // light shaders: points reached by illuminate/solar
  size_t stepLimit = 200'000'000;
  shadeop::PluginHost* plugins = nullptr;
  std::map<size_t, shadeop::Resolved> pluginCalls;  // by instruction index
  // Lights fetched by ambient()/diffuse()/specular()/phong() during one Run,
  // reused while P, the normal asked about and the run mask are unchanged.
  struct LightCache {
    bool valid = false;
    std::vector<float> P;
    std::vector<float> N;  // the lights' Ns (empty: the surface's N)
    std::vector<uint8_t> mask;
    bool ambientOnly = false;  // holds the ambient lights alone (ambient())
    std::vector<LightSample> lights;
  } lightCache;
  std::string sizeError;                 // set by SetGrid when the registers would be too large
  const Shader* self = nullptr;          // the Shader running (set by Run)
  // Message passing: the light of the innermost illuminance iteration
  // (lightsource()), and the shaders surface()/displacement()/atmosphere() read.
  const LightSample* currentLight = nullptr;
  std::map<std::string, const Shader*> messageShaders;
  // random(): the grid's seed and, for this Run, the calls made at each
  // point (and for uniform results), which pick a point's next value.
  uint64_t randomSeed = 0;
  bool flipCalculatedNormals = false;  // SetFlipCalculatedNormals
  std::vector<uint32_t> randomCalls;
  uint32_t uniformRandomCalls = 0;
  // --- gather5: gather bodies with samples as lanes (gatherwide.h), the
  // plan of each loop by its GatherNext instruction.
  std::map<size_t, WideGatherPlan> widePlans;
  // --- lights: run masks and illuminance loops' light samples of earlier
  // runs, reused (vm.cpp's Exec), so a light or surface run per grid
  // allocates none once the shader instance has run.
  std::vector<std::vector<uint8_t>> spareMasks;
  std::vector<std::vector<LightSample>> spareLights;

  // Matrix from `space` to "current"; "shader"/"object"/named spaces ask the host.
  bool SpaceMatrix(const std::string& space, Matrix16& toCurrent) {
    if (space == "current" || space.empty()) {
      toCurrent = Matrix16{};
      return true;
    }
    return host->SpaceToCurrent(space, toCurrent);
  }
  RegData* Global(const char* name) {
    int r = prog->FindReg(name, RegKind::Global);
    return r < 0 ? nullptr : &regs[size_t(r)];
  }
};

}  // namespace shl::sl
