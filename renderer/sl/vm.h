// The grid VM: runs a compiled shader on a grid of n shading points, one
// instruction at a time over the whole grid. Uniform registers hold one value,
// varying ones n; varying control flow runs under a stack of run masks.
//
//   auto prog = sl::LoadSlx("plastic.slx");            // or sl::Compile...
//   sl::Shader sh(std::make_shared<sl::Program>(*prog));
//   sh.SetGrid(n, uSize, vSize);                        // n = uSize * vSize
//   sh.SetGlobal("P", pts, /*varying=*/true); ...       // n*3 floats
//   sh.SetParameter("Kd", &kd, 1);
//   sh.SetHost(&myRenderer);                            // lights, rays, spaces
//   Status s = sh.Run(runMask);                         // nullptr: all points
//   const float* ci = sh.Value("Ci");                   // n*3 floats
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/sl/program.h"
#include "util/error.h"

namespace shl::shadeop {
class PluginHost;
}

namespace shl::sl {

// Row-major 4x4 matrix with RenderMan's row-vector convention: p' = p * M.
struct Matrix16 {
  float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
};

class Shader;

// A shader parameter's value for message passing (lightsource(), surface()):
// n*Components(type) floats when varying, Components(type) when uniform;
// strings are uniform (one per array element).
struct ParamValue {
  std::string name;
  BaseType type = BaseType::Float;
  bool varying = false;
  int arrayLen = -1;  // -1: not an array
  std::vector<float> f;
  std::vector<std::string> s;
};

// One light's contribution to an illuminance loop, for every grid point:
// L points from the surface towards the light; valid says whether the light
// reaches the point at all (inside its illuminate cone).
struct LightSample {
  std::vector<float> L, Cl, Ol;  // n*3 each
  std::vector<uint8_t> valid;    // n
  std::string category;          // the light's __category (for filtering)
  // The light's parameters after it ran (inputs and outputs), read by
  // lightsource("name", var) inside illuminance.
  std::vector<ParamValue> params;
};

struct IlluminanceQuery {
  std::string category;  // "" when not given
  int n = 0;
  const float* P = nullptr;     // n*3 (stride 0 if uniform: then pointStride == 0)
  int pointStride = 3;
  // The light's Ns: the normal the surface lights, i.e. the axis of its
  // illuminance() or the normal it gives diffuse()/specular()/phong()
  // (faceforward(N, I) in the standard shaders, so a back-facing point's
  // lights see the side the eye sees, as under Aqsis); the surface's N when
  // the call names none. Null if there is none.
  const float* N = nullptr;
  int normalStride = 3;
  const uint8_t* mask = nullptr;  // active points
  // The shader asking (the surface); lights read its parameters with
  // surface("name", var). May be null.
  const Shader* shader = nullptr;
  // ambient(): run only the ambient lights (no illuminate() or solar()).
  // The others' Cl would be dropped, and a light's shadow lookups or rays
  // are its cost: matte's ambient() + diffuse() ran every light twice.
  bool ambientOnly = false;
};

// Optional parameter of gather/occlusion/bake3d/texture3d/...: a name and a value.
struct NamedArg {
  std::string name;
  BaseType type = BaseType::Float;
  bool varying = false;
  const float* f = nullptr;  // values (stride Components(type) when varying, else 0)
  const std::string* s = nullptr;
  float* out = nullptr;      // for outputs (gather "ray:direction", texture3d channels)
  int comps = 1;
  bool isOutput = false;
};

struct GatherQuery {
  std::string category;
  int n = 0;
  const float* P = nullptr;
  const float* dir = nullptr;
  int pStride = 3, dirStride = 3;
  float angle = 0;
  int samples = 1, sample = 0;  // which of `samples` rays this call traces
  const uint8_t* mask = nullptr;
  std::vector<NamedArg> options;  // inputs ("bias", "maxdist", ...) and outputs
};

// Samples first .. first + count - 1 of a gather loop, traced for every
// active point in one call (ShadingHost::GatherBatch): hit flags and the
// values of the loop's outputs, sample-major. For sample first + k, point i:
// hit[k * n + i], and output option j (q.options[j]) at
// outputs[j][(k * n + i) * comps]; outputs[j] is empty for inputs and
// outputs the host does not know. onMiss[j] says whether output j has a
// value on misses too (else the variable keeps its value where no ray hit).
struct GatherSamples {
  int first = 0, count = 0;
  std::vector<uint8_t> hit;
  std::vector<std::vector<float>> outputs;
  std::vector<uint8_t> onMiss;
};

// What the renderer implements for the VM. Every default says "not available".
class ShadingHost {
 public:
  virtual ~ShadingHost() = default;
  // Matrix taking points in `space` to "current" (camera) space.
  virtual bool SpaceToCurrent(const std::string& space, Matrix16& m) {
    if (space == "current" || space == "camera") {
      m = Matrix16{};
      return true;
    }
    return false;
  }
  virtual Status Illuminance(const IlluminanceQuery& q, std::vector<LightSample>& lights) {
    lights.clear();
    return {};
  }
  // Traces sample q.sample of q.samples for every active point; sets hit[i].
  virtual Status Gather(const GatherQuery& q, uint8_t* hit) {
    return MakeError("gather: ray tracing not available in this renderer");
  }
  // Whether GatherBatch can answer q's loop; when it can, the VM traces the
  // loop's samples in chunks through it instead of one Gather per sample
  // (the rays of one point together, the host's per-call work once per chunk).
  virtual bool CanGatherBatch(const GatherQuery& q) { return false; }
  // --- rendersh: when the points are not a lattice but a mesh's vertices,
  // four point indices per micropolygon (its corners, u-major) for bake3d's
  // "interpolate"; null otherwise.
  virtual const std::vector<int>* Micropolygons() { return nullptr; }
  // Samples first .. first + count - 1 of q for every active point (q.sample
  // unused); sizes and fills `out` (inactive points: no hit, outputs 0).
  virtual Status GatherBatch(const GatherQuery& q, int first, int count, GatherSamples& out) {
    return MakeError("gather: batches not available in this renderer");
  }
  // Generic entry for occlusion, trace, transmission, bake3d, texture3d,
  // texture, environment, shadow: `args` are the call's positional values,
  // `options` its named ones; outputs go to out (n*comps) and option outs.
  virtual Status Service(const std::string& function, int n, const uint8_t* mask,
                         const std::vector<NamedArg>& args, std::vector<NamedArg>& options,
                         float* out) {
    return MakeError(function + ": not available in this renderer");
  }
  // attribute(), option() and rendererinfo() ("attribute", "option",
  // "rendererinfo" in `function`): the named value as floats (1, 3, 16 or an
  // array's worth) or as strings. false when the name is unknown. The
  // default knows rendererinfo "renderer", "version" and "versionstring".
  virtual bool Query(const std::string& function, const std::string& name, std::vector<float>& f,
                     std::vector<std::string>& s);
};

class Shader {
 public:
  explicit Shader(std::shared_ptr<const Program> program);
  ~Shader();
  Shader(Shader&&) noexcept;
  Shader& operator=(Shader&&) noexcept;

  const Program& program() const;

  // Grid size and topology (uSize*vSize == n, or 0,0 when the points are not
  // a grid: then Du/Dv/area/calculatenormal return 0).
  void SetGrid(int n, int uSize = 0, int vSize = 0);
  // As a new Shader of the same program after SetGrid(n, uSize, vSize):
  // every parameter unbound and at its default, registers initialised,
  // message shaders cleared; the host, plugin host, seed, normal flip and
  // step limit stay as set. Storage is reused, so a renderer that keeps one
  // instance per program across grids allocates nothing per grid.
  void Reset(int n, int uSize = 0, int vSize = 0);
  // Seeds random(): its values are a hash of this seed, the point's index
  // and the point's count of earlier random() calls in the same Run, so a
  // grid shades identically on every run and thread. Renderers give each
  // grid its own seed (shrender: primitive index and split path). Default 0;
  // kept across SetGrid.
  void SetRandomSeed(uint64_t seed);
  void SetHost(ShadingHost* host);
  // calculatenormal() gives dPdu x dPdv, or its opposite when flip is set:
  // renderers set it where the primitive's Orientation makes Ng point the
  // other way, so calculatenormal(P) agrees with Ng. Kept across SetGrid.
  void SetFlipCalculatedNormals(bool flip);
  // Loads the shader's `plugin` directives and resolves every plugin call
  // against the host's plugins (the host must outlive the Shader). Fails
  // with the first plugin or prototype that cannot be found; without a
  // plugin host, plugin calls fail at run time with "no plugin host".
  Status SetPluginHost(shadeop::PluginHost* plugins);

  // Binds a parameter by name: count values of Components(type) floats
  // (count == n for a varying parameter, array length for arrays).
  Status SetParameter(const std::string& name, const float* values, int count);
  Status SetParameter(const std::string& name, const std::string& value);
  // Binds a global (P, N, Ng, I, E, s, t, u, v, du, dv, dPdu, dPdv, Cs, Os, L,
  // Cl, Ol, Ci, Oi, Ps, ...): n values, or one when varying is false.
  Status SetGlobal(const std::string& name, const float* values, bool varying = true);
  // Clears bound parameters (globals stay).
  void ResetParameters();

  // Message passing: surface("name", v), displacement(...), atmosphere(...)
  // in this shader read the parameters of `other` (kind "surface",
  // "displacement" or "atmosphere"; null clears). LightList sets "surface"
  // for the lights it runs. `other` must outlive the calls.
  void SetMessageShader(const std::string& kind, const Shader* other);
  // A parameter's current value (bound, default or as the last Run left it).
  // false when there is no such parameter.
  bool Parameter(const std::string& name, ParamValue& out) const;
  // Every parameter (declaration order), as Parameter() gives them.
  std::vector<ParamValue> Parameters() const;
  // The same into out, whose storage is reused (LightList, per grid and light).
  void Parameters(std::vector<ParamValue>& out) const;
  // Grid size set by SetGrid.
  int GridSize() const;

  // Bounds the instructions one Run may execute (a guard against endless
  // loops; the default allows 200 million).
  void SetStepLimit(size_t steps);

  // Runs the shader on the grid. runMask (n bytes) selects points; null = all.
  Status Run(const uint8_t* runMask = nullptr);

  // After Run: a global, parameter or output parameter by name (nullptr if
  // unknown). comps/varying describe the layout (n*comps floats if varying).
  const float* Value(const std::string& name, int* comps = nullptr,
                     bool* varying = nullptr) const;
  // For light shaders: the points an illuminate/solar statement reached.
  const std::vector<uint8_t>& LitMask() const;

  struct State;

 private:
  std::unique_ptr<State> st_;
};

// A ShadingHost helper for tests and simple renderers: runs the given light
// shaders (with Ps = the surface points) to answer illuminance queries.
//
// A light with geometry (an area light) runs once per sample: its P and N
// are points on its own surface, chosen by the LightGeometry for each
// surface point, and each run is one sample of the illuminance loop, its
// Cl weighted (and shadowed) by the geometry.
class LightGeometry {
 public:
  virtual ~LightGeometry() = default;
  virtual int Samples() const = 0;
  // Sample k's points P and normals N on the light (q.n * 3 each) for the
  // surface points of q.
  virtual void Place(const IlluminanceQuery& q, int k, float* P, float* N) const = 0;
  // After the light ran at sample k's points: scales Cl (q.n * 3) by the
  // sample's weight and its visibility from the surface points.
  virtual Status Weigh(const IlluminanceQuery& q, int k, const float* P, float* Cl) const = 0;
};

class LightList {
 public:
  void Add(Shader* light, const LightGeometry* geometry = nullptr);
  Status Illuminate(const IlluminanceQuery& q, std::vector<LightSample>& out);

 private:
  struct Entry {
    Shader* shader;
    const LightGeometry* geometry;  // null: P = Ps
    bool ambient;  // no illuminate() or solar(): Cl alone, no L
  };
  std::vector<Entry> lights_;
};

}  // namespace shl::sl
