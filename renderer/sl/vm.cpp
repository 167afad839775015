// The grid VM. Every instruction runs over the whole grid under the current
// run mask; uniform destinations are computed once. Varying control flow
// keeps a stack of mask levels: if/else push one, loops push one and record
// which points broke or continued, functions push one for `return`.
#include "renderer/sl/vm.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include "renderer/sl/builtins.h"
#include "renderer/sl/gatherlanes.h"
#include "renderer/sl/plugintypes.h"
#include "renderer/sl/rxhost.h"
#include "renderer/sl/vmstate.h"

namespace shl::sl {

const char* OpName(Op op) {
  static const char* const kNames[] = {
#define SHL_SL_NAME(name) #name,
      SHL_SL_OPS(SHL_SL_NAME)
#undef SHL_SL_NAME
  };
  return kNames[int(op)];
}

bool OpFromName(const std::string& s, Op& op) {
  for (int i = 0; i <= int(Op::PluginCall); ++i)
    if (s == OpName(Op(i))) {
      op = Op(i);
      return true;
    }
  return false;
}

namespace {

using Mask = std::vector<uint8_t>;

// "plugin:name(types)result" -> "name"
std::string PluginName(const std::string& key) {
  size_t a = key.find(':'), b = key.find('(');
  return key.substr(a + 1, b == std::string::npos ? std::string::npos : b - a - 1);
}


struct Level {
  Mask m, elseM;
  bool full = false;  // every grid point active (mask checks can be skipped)
};

struct LoopRec {
  enum Kind { Loop, Illum, Gather } kind = Loop;
  size_t level = 0;
  Mask continued;
  Mask entry;  // Illum/Gather: points that entered the loop (minus broken ones)
  std::vector<LightSample> lights;
  int index = -1, count = 0;
  int32_t args = 0, argc = 0;
  const LightSample* outerLight = nullptr;  // Illum: lightsource() target outside this loop
  // Gather traced in batches (ShadingHost::GatherBatch): the query, whose
  // inputs point into `inputs`/`strings` (copied when the loop started, so
  // a body assigning P, the direction or an option changes no later chunk,
  // as it changes no ray of the chunk already traced), and the chunk of
  // samples the host traced last.
  bool batched = false;
  GatherQuery query;
  std::vector<std::vector<float>> inputs;
  std::vector<std::vector<std::string>> strings;
  GatherSamples batch;
  // Its wide plan (WidePlan), found at its first sample: what decides it
  // (the registers the loop fills, their kinds) is fixed for the loop.
  bool widePlanned = false;
  const WideGatherPlan* widePlan = nullptr;
};

// --- lights: masks (and light loops' samples) a shader keeps between runs.
constexpr size_t kKeptMasks = 64;

// Rays per chunk of a batched gather loop (its hit flags and outputs are held
// until the loop body has run over them).
constexpr int64_t kGatherBatchRays = int64_t(1) << 14;
// The most floats a gather body run over its samples may hold in lanes
// (64 MB); a larger one runs sample by sample.
constexpr size_t kWideGatherFloats = size_t(1) << 24;

bool Any(const Mask& m) {
  for (uint8_t b : m)
    if (b) return true;
  return false;
}
bool All(const Mask& m) {
  for (uint8_t b : m)
    if (!b) return false;
  return true;
}

}  // namespace

Shader::Shader(std::shared_ptr<const Program> program) : st_(std::make_unique<State>()) {
  st_->prog = std::move(program);
  for (const std::string& key : st_->prog->calls) st_->calls.push_back(FindBuiltin(key));
  SetGrid(1);
}
Shader::~Shader() = default;
Shader::Shader(Shader&&) noexcept = default;
Shader& Shader::operator=(Shader&&) noexcept = default;

const Program& Shader::program() const { return *st_->prog; }
void Shader::SetFlipCalculatedNormals(bool flip) { st_->flipCalculatedNormals = flip; }
Status Shader::SetPluginHost(shadeop::PluginHost* plugins) {
  State& s = *st_;
  s.plugins = plugins;
  s.pluginCalls.clear();
  if (!plugins) return {};
  const Program& p = *s.prog;
  std::vector<shadeop::Plugin*> loaded;
  for (const std::string& name : p.plugins) {
    auto pl = plugins->LoadPlugin(name, SourceLocation{p.sourceFile, 0, 0});
    if (!pl) return Status(Error{pl.message()});
    loaded.push_back(*pl);
  }
  for (size_t pc = 0; pc < p.code.size(); ++pc) {
    const Instr& in = p.code[pc];
    if (in.op != Op::PluginCall) continue;
    std::vector<shadeop::ArgType> types;
    for (int k = 1; k < in.d; ++k) {
      const Reg& r = p.regs[size_t(p.args[size_t(in.c + k)])];
      shadeop::ArgType t;
      ToValueType(r.type, t.type);
      t.isArray = r.arrayLen >= 0;
      t.arrayLength = std::max(r.arrayLen, 0);
      t.varying = r.varying;
      t.writeable = r.kind != RegKind::Temp && r.kind != RegKind::Const;
      types.push_back(t);
    }
    shadeop::ValueType rt = shadeop::ValueType::Void;
    int32_t res = p.args[size_t(in.c)];
    if (res >= 0) ToValueType(p.regs[size_t(res)].type, rt);
    SourceLocation where{p.sourceFile, in.line, in.column};
    auto f = plugins->Resolve(PluginName(p.calls[size_t(in.b)]), types, loaded, where, rt);
    if (!f) return Status(Error{f.message()});
    s.pluginCalls[pc] = *f;
  }
  return {};
}

void Shader::SetRandomSeed(uint64_t seed) { st_->randomSeed = seed; }
void Shader::SetHost(ShadingHost* host) { st_->host = host ? host : &st_->defaultHost; }
const std::vector<uint8_t>& Shader::LitMask() const { return st_->lit; }

void Shader::Reset(int n, int uSize, int vSize) {
  State& s = *st_;
  std::fill(s.bound.begin(), s.bound.end(), uint8_t(0));
  s.messageShaders.clear();
  s.n = 0;  // not a size SetGrid keeps: every register is initialised again
  SetGrid(n, uSize, vSize);
}

void Shader::SetGrid(int n, int uSize, int vSize) {
  State& s = *st_;
  n = std::max(n, 1);
  if (uSize * vSize != n) uSize = vSize = 0;
  bool same = !s.regs.empty() && s.n == n;
  s.uSize = uSize, s.vSize = vSize;
  if (same) return;
  // Refuse grids whose registers would not fit a sane budget (1 GiB).
  size_t total = 0;
  for (const Reg& info : s.prog->regs)
    total += size_t(std::max(info.arrayLen, 1)) * size_t(std::max(Components(info.type), 1)) *
             (info.varying ? size_t(n) : 1);
  s.sizeError.clear();
  if (total > (size_t(1) << 28)) {
    s.sizeError = "shader '" + s.prog->name + "' needs " + std::to_string(total / (1 << 18)) +
                  " MiB of registers for a grid of " + std::to_string(n) + " points";
    n = 1;
  }
  // Registers are reinitialised in place: their storage is reused (a
  // renderer's Reset per grid allocates nothing once it has seen the size).
  s.n = n;
  s.regs.resize(s.prog->regs.size());
  if (s.bound.size() != s.regs.size()) s.bound.assign(s.regs.size(), 0);
  for (size_t r = 0; r < s.regs.size(); ++r) {
    const Reg& info = s.prog->regs[r];
    RegData& d = s.regs[r];
    // Uniform parameters bound by the host survive a change of grid size.
    if (s.bound[r] && !info.varying) continue;
    d.type = info.type;
    d.comps = std::max(Components(info.type), 1);
    d.varying = info.varying;
    s.bound[r] = 0;
    d.Resize(n, info.arrayLen < 0 ? -1 : info.arrayLen);
    if (!info.init.empty() && d.type != BaseType::String) {
      // Constant data is stored for one point; varying registers replicate it.
      size_t per = size_t(d.comps), elems = d.len < 0 ? 1 : size_t(d.len);
      for (size_t e = 0; e < elems; ++e)
        for (int p = 0; p < d.Points(n); ++p)
          for (size_t k = 0; k < per; ++k) {
            size_t src = e * per + k;
            if (src < info.init.size()) d.At(p, int(e))[k] = info.init[src];
          }
    }
    if (!info.sinit.empty() && d.type == BaseType::String)
      for (size_t e = 0; e < d.s.size() && e < info.sinit.size(); ++e) d.s[e] = info.sinit[e];
  }
}

Status Shader::SetParameter(const std::string& name, const float* values, int count) {
  State& s = *st_;
  int r = s.prog->FindReg(name, RegKind::Param);
  if (r < 0) return MakeError("shader '" + s.prog->name + "' has no parameter '" + name + "'");
  const Reg& info = s.prog->regs[size_t(r)];
  RegData& d = s.regs[size_t(r)];
  if (info.type == BaseType::String)
    return MakeError("parameter '" + name + "' is a string");
  int comps = d.comps;
  if (info.arrayLen >= 0) {
    if (info.arrayLen > 0 && count != info.arrayLen)
      return MakeError("parameter '" + name + "' is an array of " + std::to_string(info.arrayLen) +
                       " values, got " + std::to_string(count));
    if (d.varying) return MakeError("varying array parameters are not supported ('" + name + "')");
    d.Resize(s.n, count);
    std::copy(values, values + size_t(count) * comps, d.f.begin());
  } else if (d.varying) {
    if (count != s.n && count != 1)
      return MakeError("varying parameter '" + name + "' needs " + std::to_string(s.n) +
                       " values, got " + std::to_string(count));
    for (int i = 0; i < s.n; ++i)
      std::copy(values + size_t(count == 1 ? 0 : i) * comps,
                values + size_t(count == 1 ? 0 : i) * comps + comps, d.f.begin() + size_t(i) * comps);
  } else {
    if (count != 1)
      return MakeError("uniform parameter '" + name + "' takes one value, got " +
                       std::to_string(count));
    std::copy(values, values + comps, d.f.begin());
  }
  s.bound[size_t(r)] = 1;
  return {};
}

Status Shader::SetParameter(const std::string& name, const std::string& value) {
  State& s = *st_;
  int r = s.prog->FindReg(name, RegKind::Param);
  if (r < 0) return MakeError("shader '" + s.prog->name + "' has no parameter '" + name + "'");
  if (s.prog->regs[size_t(r)].type != BaseType::String)
    return MakeError("parameter '" + name + "' is not a string");
  s.regs[size_t(r)].s.assign(1, value);
  s.bound[size_t(r)] = 1;
  return {};
}

void Shader::SetMessageShader(const std::string& kind, const Shader* other) {
  if (other) st_->messageShaders[kind] = other;
  else st_->messageShaders.erase(kind);
}

int Shader::GridSize() const { return st_->n; }

namespace {
// A parameter register's value as a ParamValue (v's storage reused).
void CopyParamValue(const std::string& name, const RegData& d, ParamValue& v) {
  v.name = name;
  v.type = d.type;
  v.varying = d.varying;
  v.arrayLen = d.len;
  v.f.assign(d.f.begin(), d.f.end());
  v.s.assign(d.s.begin(), d.s.end());
}
}  // namespace

bool Shader::Parameter(const std::string& name, ParamValue& out) const {
  const State& s = *st_;
  int r = s.prog->FindReg(name, RegKind::Param);
  if (r < 0) return false;
  CopyParamValue(name, s.regs[size_t(r)], out);
  return true;
}

std::vector<ParamValue> Shader::Parameters() const {
  std::vector<ParamValue> all;
  Parameters(all);
  return all;
}

void Shader::Parameters(std::vector<ParamValue>& out) const {
  const State& s = *st_;
  out.resize(s.prog->params.size());
  for (size_t k = 0; k < s.prog->params.size(); ++k) {
    const size_t r = size_t(s.prog->params[k]);
    CopyParamValue(s.prog->regs[r].name, s.regs[r], out[k]);
  }
}

bool ShadingHost::Query(const std::string& function, const std::string& name, std::vector<float>& f,
                        std::vector<std::string>& s) {
  f.clear(), s.clear();
  if (function != "rendererinfo") return false;
  if (name == "renderer") s = {"shlight"};
  else if (name == "version") f = {0, 1, 0, 0};
  else if (name == "versionstring") s = {"0.1.0"};
  else return false;
  return true;
}

void Shader::ResetParameters() {
  for (size_t r = 0; r < st_->bound.size(); ++r)
    if (st_->prog->regs[r].kind == RegKind::Param) st_->bound[r] = 0;
}

Status Shader::SetGlobal(const std::string& name, const float* values, bool varying) {
  State& s = *st_;
  int r = s.prog->FindReg(name, RegKind::Global);
  if (r < 0) return {};  // the shader does not use it
  RegData& d = s.regs[size_t(r)];
  int comps = d.comps;
  if (!d.varying) {
    std::copy(values, values + comps, d.f.begin());
    return {};
  }
  // A varying value is the points' values back to back: one copy (a copy
  // per point cost the grid's shading setup more than the shader's run).
  if (varying) {
    std::copy(values, values + size_t(s.n) * comps, d.f.begin());
    return {};
  }
  for (int i = 0; i < s.n; ++i) std::copy(values, values + comps, d.f.begin() + size_t(i) * comps);
  return {};
}

const float* Shader::Value(const std::string& name, int* comps, bool* varying) const {
  const State& s = *st_;
  int r = s.prog->FindReg(name, RegKind::Global);
  if (r < 0) r = s.prog->FindReg(name, RegKind::Param);
  if (r < 0 || s.regs[size_t(r)].type == BaseType::String) return nullptr;
  if (comps) *comps = s.regs[size_t(r)].comps;
  if (varying) *varying = s.regs[size_t(r)].varying;
  return s.regs[size_t(r)].f.data();
}

namespace {

// The interpreter proper.
class Exec {
 public:
  explicit Exec(Shader::State& s) : s_(s), n_(s.n), prog_(*s.prog) { spare_.swap(s.spareMasks); }
  // --- gather5: an Exec of `lanes` lanes over the same state, for a gather
  // body run with samples as lanes (GatherWide), starting with mask `top`.
  Exec(Shader::State& s, int lanes, Mask top) : s_(s), n_(lanes), prog_(*s.prog) {
    spare_.swap(s.spareMasks);
    PushLevel(std::move(top));
  }
  // --- lights: the masks go back to the state for its next Run (a light
  // runs once per grid and light; its masks were fresh each time).
  ~Exec() {
    for (Level& l : levels_)
      if (l.m.capacity()) spare_.push_back(std::move(l.m));
    for (Mask& m : spare_)
      if (s_.spareMasks.size() < kKeptMasks) s_.spareMasks.push_back(std::move(m));
  }

  Status Run(const uint8_t* runMask) {
    Level top;
    top.m = TakeMask();
    std::fill(top.m.begin(), top.m.end(), uint8_t(1));
    if (runMask)
      for (int i = 0; i < n_; ++i) top.m[size_t(i)] = runMask[i] ? 1 : 0;
    top.full = All(top.m);
    levels_.push_back(std::move(top));
    s_.lit.assign(size_t(n_), 0);
    const auto& code = prog_.code;
    size_t pc = 0;
    size_t steps = 0;
    while (pc < code.size()) {
      const Instr& in = code[pc];
      if (++steps > s_.stepLimit) return Fail(in, "shader ran too long (endless loop?)");
      size_t next = pc + 1;
      pc_ = pc;
      if (!Step(in, next)) {
        const Instr& at = failedAt_ ? *failedAt_ : in;  // an instruction of a wide gather body
        return at.op == Op::PluginCall ? Status(MakeError(error_)) : Fail(at, error_);
      }
      pc = next;
    }
    return {};
  }

 private:
  Status Fail(const Instr& in, const std::string& what) {
    SourceLocation loc{prog_.sourceFile, in.line, in.column};
    return MakeError(loc, what);
  }
  bool Error(std::string msg) {
    error_ = std::move(msg);
    return false;
  }
  RegData& R(int32_t r) { return s_.regs[size_t(r)]; }
  Level& Top() { return levels_.back(); }
  const uint8_t* MaskPtr() { return Top().full ? nullptr : Top().m.data(); }
  void PushLevel(Mask m) {
    Level l;
    l.full = All(m);
    l.m = std::move(m);
    levels_.push_back(std::move(l));
  }
  void PopLevel() {
    if (levels_.size() <= 1) return;
    // Its masks go back to the pool: an if inside a gather loop runs once
    // per sample, and two fresh masks each time were a visible cost.
    Level& l = levels_.back();
    if (l.m.capacity()) spare_.push_back(std::move(l.m));
    if (l.elseM.capacity()) spare_.push_back(std::move(l.elseM));
    levels_.pop_back();
  }
  // A mask of n_ points from the pool (contents unspecified).
  Mask TakeMask() {
    if (spare_.empty()) return Mask(size_t(n_));
    Mask m = std::move(spare_.back());
    spare_.pop_back();
    m.resize(size_t(n_));
    return m;
  }
  // Clears the currently active points from levels [from, top].
  void ClearActive(size_t from, Mask* extra, bool leave = true) {
    Mask cur = Top().m;
    for (size_t l = from; l < levels_.size(); ++l) {
      Level& lv = levels_[l];
      for (int i = 0; i < n_; ++i)
        if (cur[size_t(i)]) {
          lv.m[size_t(i)] = 0;
          if (!lv.elseM.empty()) lv.elseM[size_t(i)] = 0;
        }
      lv.full = false;
    }
    for (LoopRec& rec : loops_)
      if (leave && rec.level >= from && !rec.entry.empty())
        for (int i = 0; i < n_; ++i)
          if (cur[size_t(i)]) rec.entry[size_t(i)] = 0;
    if (extra)
      for (int i = 0; i < n_; ++i)
        if (cur[size_t(i)]) (*extra)[size_t(i)] = 1;
  }

  // Element-wise kernels: f(dst, x, y) over comps floats of each point.
  template <typename F>
  void Map2(const Instr& in, int comps, F f) {
    RegData& d = R(in.a);
    const RegData& x = R(in.b);
    const RegData& y = R(in.c);
    float* D = d.f.data();
    const float* X = x.f.data();
    const float* Y = y.f.data();
    if (!d.varying) {
      f(D, X, Y);
      return;
    }
    const size_t xs = x.varying ? size_t(x.comps) : 0, ys = y.varying ? size_t(y.comps) : 0;
    const size_t ds = size_t(comps);
    const uint8_t* m = MaskPtr();
    if (!m) {
      for (int i = 0; i < n_; ++i) f(D + i * ds, X + i * xs, Y + i * ys);
    } else {
      for (int i = 0; i < n_; ++i)
        if (m[i]) f(D + i * ds, X + i * xs, Y + i * ys);
    }
  }
  template <typename F>
  void Map1(const Instr& in, int comps, F f) {
    RegData& d = R(in.a);
    const RegData& x = R(in.b);
    float* D = d.f.data();
    const float* X = x.f.data();
    if (!d.varying) {
      f(D, X);
      return;
    }
    const size_t xs = x.varying ? size_t(x.comps) : 0, ds = size_t(comps);
    const uint8_t* m = MaskPtr();
    for (int i = 0; i < n_; ++i)
      if (!m || m[i]) f(D + i * ds, X + i * xs);
  }

  bool Move(const Instr& in) {
    RegData& d = R(in.a);
    const RegData& x = R(in.b);
    if (d.type == BaseType::String) {
      if (x.len != d.len && d.len >= 0) {
        if (x.len < 0 || prog_.regs[size_t(in.a)].arrayLen > 0)
          return Error("array length mismatch in assignment");
      }
      d.s = x.s;
      d.len = x.len;
      return true;
    }
    if (d.len != x.len) {
      if (prog_.regs[size_t(in.a)].arrayLen != 0 || x.len < 0)
        return Error("cannot assign an array of " + std::to_string(std::max(x.len, 0)) +
                     " values to an array of " + std::to_string(std::max(d.len, 0)));
      d.Resize(n_, x.len);  // a run-time sized array takes the source's length
    }
    // A point's value (all its elements) is contiguous in both registers.
    const size_t per = d.PointStride();
    const float* X = x.f.data();
    float* D = d.f.data();
    if (!d.varying) {
      std::copy(X, X + per, D);
      return true;
    }
    const uint8_t* m = MaskPtr();
    if (!m && x.varying) {
      std::copy(X, X + size_t(n_) * per, D);
      return true;
    }
    const size_t xs = x.varying ? per : 0;
    for (int i = 0; i < n_; ++i)
      if (!m || m[i]) std::copy(X + size_t(i) * xs, X + size_t(i) * xs + per, D + size_t(i) * per);
    return true;
  }

  // Index value of point i (uniform or varying register).
  int IndexAt(const RegData& idx, int i) const {
    float v = idx.f[idx.varying ? size_t(i) : 0];
    return std::isfinite(v) ? int(std::floor(v + 1e-4f)) : -1;
  }

  bool ArrayGet(const Instr& in) {
    RegData& d = R(in.a);
    const RegData& arr = R(in.b);
    const RegData& idx = R(in.c);
    const int comps = d.comps;
    const uint8_t* m = d.varying ? MaskPtr() : nullptr;
    int count = d.varying ? n_ : 1;
    for (int i = 0; i < count; ++i) {
      if (m && !m[i]) continue;
      int e = IndexAt(idx, i);
      if (e < 0 || e >= arr.len)
        return Error("array index " + std::to_string(e) + " out of range [0, " +
                     std::to_string(std::max(arr.len, 0)) + ")");
      if (d.type == BaseType::String) {
        d.s[0] = arr.s[size_t(e)];
        continue;
      }
      const float* src = arr.At(i, e);
      std::copy(src, src + comps, d.f.data() + size_t(i) * comps);
    }
    return true;
  }

  bool ArraySet(const Instr& in) {
    RegData& arr = R(in.a);
    const RegData& idx = R(in.b);
    const RegData& v = R(in.c);
    const int comps = arr.comps;
    const uint8_t* m = MaskPtr();
    int count = arr.varying ? n_ : 1;
    for (int i = 0; i < count; ++i) {
      if (arr.varying && m && !m[i]) continue;
      int e = IndexAt(idx, i);
      if (e < 0 || e >= arr.len)
        return Error("array index " + std::to_string(e) + " out of range [0, " +
                     std::to_string(std::max(arr.len, 0)) + ")");
      if (arr.type == BaseType::String) {
        arr.s[size_t(e)] = v.s[0];
        continue;
      }
      const float* src = v.f.data() + (v.varying ? size_t(i) * comps : 0);
      std::copy(src, src + comps, arr.At(i, e));
    }
    return true;
  }

  bool CompGet(const Instr& in, bool set) {
    // get: a = b[c]; set: a[b] = c
    RegData& t = set ? R(in.a) : R(in.b);
    const RegData& idx = set ? R(in.b) : R(in.c);
    RegData& f = set ? R(in.c) : R(in.a);
    const uint8_t* m = MaskPtr();
    int count = (set ? t.varying : f.varying) ? n_ : 1;
    for (int i = 0; i < count; ++i) {
      if (count > 1 && m && !m[i]) continue;
      int k = IndexAt(idx, i);
      if (k < 0 || k > 2) return Error("component index " + std::to_string(k) + " out of range [0, 3)");
      float* tp = t.f.data() + (t.varying ? size_t(i) * 3 : 0) + k;
      float* fp = f.f.data() + (f.varying ? size_t(i) : 0);
      if (set) *tp = *fp;
      else *fp = *tp;
    }
    return true;
  }

  bool Call(const Instr& in) {
    const Builtin* b = s_.calls[size_t(in.b)];
    if (!b) return Error("unknown built-in '" + prog_.calls[size_t(in.b)] + "'");
    args_.clear();
    bool anyVarying = false;
    for (int k = 0; k < in.d; ++k) {
      int32_t r = prog_.args[size_t(in.c + k)];
      ArgRef a;
      if (r >= 0) {
        RegData& d = R(r);
        a.type = d.type;
        a.varying = d.varying;
        a.len = d.len;
        a.elemStride = d.ElemStride();
        if (d.type == BaseType::String) a.s = d.s.data();
        else a.f = d.f.data(), a.stride = d.varying ? int(d.PointStride()) : 0;
        if (k > 0) anyVarying = anyVarying || d.varying;
      }
      args_.push_back(a);
    }
    if (args_[0].f == nullptr && args_[0].s == nullptr) {
      args_[0].varying = anyVarying;  // void function: run per point if any input varies
      args_[0].type = BaseType::Void;
    }
    CallContext c;
    c.n = n_;
    c.mask = MaskPtr();
    c.uSize = s_.uSize, c.vSize = s_.vSize;
    c.state = &s_;
    c.host = s_.host;
    b->fn(c, args_.data(), int(args_.size()));
    if (!c.error.empty()) return Error(b->name + ": " + c.error);
    return true;
  }

  bool Cone(const Vec3& L, const RegData* axis, const RegData* angle, int i) {
    if (!axis) return true;
    const float* a = axis->f.data() + (axis->varying ? size_t(i) * 3 : 0);
    Vec3 A(a[0], a[1], a[2]);
    float ang = angle ? angle->f[angle->varying ? size_t(i) : 0] : float(kPi);
    float ll = glm::length(L), al = glm::length(A);
    if (ll <= 0 || al <= 0) return true;
    return glm::dot(L, A) / (ll * al) >= std::cos(std::min(ang, float(kPi))) - 1e-6f;
  }
  const RegData* OptReg(int32_t r) { return r >= 0 ? &R(r) : nullptr; }

  bool IllumNext(const Instr& in, size_t& next) {
    LoopRec& rec = loops_.back();
    RegData* L = s_.Global("L");
    RegData* Cl = s_.Global("Cl");
    RegData* Ol = s_.Global("Ol");
    const RegData* axis = OptReg(prog_.args[size_t(rec.args + 2)]);
    const RegData* angle = OptReg(prog_.args[size_t(rec.args + 3)]);
    const std::string* cat = prog_.args[size_t(rec.args)] >= 0
                                 ? &R(prog_.args[size_t(rec.args)]).s[0] : nullptr;
    for (;;) {
      if (++rec.index >= int(rec.lights.size())) {
        s_.currentLight = rec.outerLight;
        next = size_t(in.a);
        return true;
      }
      const LightSample& ls = rec.lights[size_t(rec.index)];
      if (ls.L.empty()) continue;  // ambient lights do not take part
      if (cat && !cat->empty() && !CategoryMatches(*cat, ls.category)) continue;
      Mask m = TakeMask();
      std::fill(m.begin(), m.end(), uint8_t(0));
      bool any = false;
      for (int i = 0; i < n_; ++i) {
        if (!rec.entry[size_t(i)] || (!ls.valid.empty() && !ls.valid[size_t(i)])) continue;
        Vec3 l(ls.L[size_t(i) * 3], ls.L[size_t(i) * 3 + 1], ls.L[size_t(i) * 3 + 2]);
        if (!Cone(l, axis, angle, i)) continue;
        m[size_t(i)] = 1;
        any = true;
        for (int k = 0; k < 3; ++k) {
          if (L) L->f[(L->varying ? size_t(i) * 3 : 0) + k] = ls.L[size_t(i) * 3 + k];
          if (Cl) Cl->f[(Cl->varying ? size_t(i) * 3 : 0) + k] = ls.Cl[size_t(i) * 3 + k];
          if (Ol && !ls.Ol.empty()) Ol->f[(Ol->varying ? size_t(i) * 3 : 0) + k] = ls.Ol[size_t(i) * 3 + k];
        }
      }
      if (!any) {
        spare_.push_back(std::move(m));
        continue;
      }
      s_.currentLight = &ls;
      Level& lv = Top();
      std::swap(lv.m, m);
      spare_.push_back(std::move(m));
      lv.full = All(lv.m);
      return true;
    }
  }
  static bool CategoryMatches(const std::string& want, const std::string& have) {
    // "name" matches lights whose comma-separated __category lists it;
    // "-name" matches lights that do not.
    bool negate = !want.empty() && want[0] == '-';
    std::string w = negate ? want.substr(1) : want;
    bool found = false;
    size_t p = 0;
    while (p <= have.size()) {
      size_t q = have.find(',', p);
      if (q == std::string::npos) q = have.size();
      if (have.substr(p, q - p) == w) found = true;
      p = q + 1;
    }
    return negate ? !found : found;
  }

  bool LightStatement(const Instr& in, size_t& next, bool solar) {
    // illuminate(from [, axis, angle]) / solar([axis, angle]) in a light shader.
    RegData* L = s_.Global("L");
    const RegData* Ps = s_.Global("Ps");
    const RegData* N = s_.Global("N");
    int32_t base = in.a;
    const RegData* from = solar ? nullptr : OptReg(prog_.args[size_t(base)]);
    const RegData* axis = OptReg(prog_.args[size_t(base + 1)]);
    const RegData* angle = OptReg(prog_.args[size_t(base + 2)]);
    Mask m = TakeMask();
    std::copy(Top().m.begin(), Top().m.end(), m.begin());
    for (int i = 0; i < n_; ++i) {
      if (!m[size_t(i)]) continue;
      Vec3 l(0);
      if (solar) {
        if (axis) {
          const float* a = axis->f.data() + (axis->varying ? size_t(i) * 3 : 0);
          l = Vec3(a[0], a[1], a[2]);
        } else if (N) {
          const float* a = N->f.data() + (N->varying ? size_t(i) * 3 : 0);
          l = -Vec3(a[0], a[1], a[2]);
        }
      } else {
        const float* p = Ps ? Ps->f.data() + (Ps->varying ? size_t(i) * 3 : 0) : nullptr;
        const float* f = from->f.data() + (from->varying ? size_t(i) * 3 : 0);
        if (p) l = Vec3(p[0] - f[0], p[1] - f[1], p[2] - f[2]);
        if (!Cone(l, axis, angle, i)) {
          m[size_t(i)] = 0;
          continue;
        }
      }
      if (L) for (int k = 0; k < 3; ++k) L->f[(L->varying ? size_t(i) * 3 : 0) + k] = l[k];
      s_.lit[size_t(i)] = 1;
    }
    bool any = Any(m);
    PushLevel(std::move(m));
    if (!any) next = size_t(in.b);
    return true;
  }

  // The query of a gather loop from its registers. With `keep` its inputs
  // are copies held by rec (for batches, which outlive the registers' values).
  GatherQuery GatherQueryOf(LoopRec& rec, bool keep) {
    GatherQuery q;
    const auto& A = prog_.args;
    auto floats = [&](const RegData& v) -> const float* {
      if (!keep) return v.f.data();
      rec.inputs.push_back(v.f);
      return rec.inputs.back().data();
    };
    rec.inputs.reserve(size_t(rec.argc));
    rec.strings.reserve(size_t(rec.argc));
    q.category = R(A[size_t(rec.args)]).s[0];
    q.n = n_;
    const RegData& P = R(A[size_t(rec.args + 1)]);
    const RegData& D = R(A[size_t(rec.args + 2)]);
    q.P = floats(P), q.pStride = P.varying ? 3 : 0;
    q.dir = floats(D), q.dirStride = D.varying ? 3 : 0;
    q.angle = R(A[size_t(rec.args + 3)]).f[0];
    q.samples = rec.count;
    q.sample = rec.index;
    q.mask = keep ? rec.entry.data() : Top().m.data();
    for (int k = 5; k + 1 < rec.argc; k += 2) {
      RegData& v = R(A[size_t(rec.args + k + 1)]);
      NamedArg o;
      o.name = R(A[size_t(rec.args + k)]).s[0];
      o.type = v.type;
      o.varying = v.varying;
      o.comps = v.comps;
      o.isOutput = o.name.find(':') != std::string::npos;
      if (v.type == BaseType::String) {
        if (keep) rec.strings.push_back(v.s);
        o.s = keep ? rec.strings.back().data() : v.s.data();
      } else {
        // A batch's outputs come back in GatherSamples: no pointer into the
        // register is kept.
        if (o.isOutput) o.f = o.out = keep ? nullptr : v.f.data();
        else o.f = floats(v), o.out = keep ? nullptr : v.f.data();
      }
      q.options.push_back(o);
    }
    return q;
  }

  // Sample rec.index of a batched loop: the hit flags and outputs the host
  // traced, tracing the next chunk of samples first when it is used up.
  bool GatherFromBatch(LoopRec& rec, const Instr& in) {
    if (!FetchChunk(rec)) return false;
    GatherSamples& b = rec.batch;
    const size_t k = size_t(rec.index - b.first), n = size_t(n_);
    const Mask& m = Top().m;
    RegData& hit = R(in.b);
    for (size_t i = 0; i < n; ++i) hit.f[i] = b.hit[k * n + i] ? 1.f : 0.f;
    const auto& A = prog_.args;
    for (size_t j = 0; j < b.outputs.size() && j < rec.query.options.size(); ++j) {
      const std::vector<float>& slab = b.outputs[j];
      if (slab.empty()) continue;
      RegData& v = R(A[size_t(rec.args + 5 + 2 * int(j) + 1)]);
      const size_t comps = size_t(v.comps);
      if (slab.size() < size_t(b.count) * n * comps) return Error("gather: the host traced too few outputs");
      const float* src = slab.data() + k * n * comps;
      const bool onMiss = j < b.onMiss.size() && b.onMiss[j];
      float* dst = v.f.data();
      const size_t dstStride = v.varying ? comps : 0;
      for (size_t i = 0; i < n; ++i) {
        if (!m[i] || (!onMiss && !b.hit[k * n + i])) continue;
        if (comps == 3) {  // ray:direction and the other triples: no memmove call per point
          dst[i * dstStride] = src[i * 3], dst[i * dstStride + 1] = src[i * 3 + 1], dst[i * dstStride + 2] = src[i * 3 + 2];
        } else {
          std::copy_n(src + i * comps, comps, dst + i * dstStride);
        }
      }
    }
    return true;
  }

  // Makes rec.batch hold sample rec.index: the host traces the next chunk
  // of samples when the last one is used up.
  bool FetchChunk(LoopRec& rec) {
    GatherSamples& b = rec.batch;
    if (rec.index >= b.first + b.count) {
      // The host's buffers hold a value per grid point and sample (active or
      // not), so the chunk is sized by the grid, not by the active points.
      const int chunk = int(std::clamp<int64_t>(kGatherBatchRays / std::max<int64_t>(n_, 1), 1, rec.count));
      rec.query.mask = rec.entry.data();  // the points still in the loop (break leaves it)
      Status s = s_.host->GatherBatch(rec.query, rec.index, std::min(chunk, rec.count - rec.index), b);
      if (!s.ok()) return Error(s.message());
      if (b.first != rec.index || b.count < 1 || b.hit.size() < size_t(b.count) * size_t(n_))
        return Error("gather: the host traced no samples");
    }
    return true;
  }

  bool GatherNext(const Instr& in, size_t& next) {
    LoopRec& rec = loops_.back();
    if (++rec.index >= rec.count) {
      next = size_t(in.a);
      return true;
    }
    Level& lv = Top();
    lv.m = rec.entry;
    lv.full = All(lv.m);
    if (!Any(lv.m)) {
      next = size_t(in.a);
      return true;
    }
    if (rec.index == 0) {
      GatherQuery q = GatherQueryOf(rec, false);
      if (s_.host->CanGatherBatch(q)) {
        rec.batched = true;
        rec.query = GatherQueryOf(rec, true);
      }
    }
    if (rec.batched) {
      if (!rec.widePlanned) rec.widePlan = WidePlan(rec, in), rec.widePlanned = true;
      if (rec.widePlan) return GatherWide(*rec.widePlan, rec, in, next);
      return GatherFromBatch(rec, in);
    }
    GatherQuery q = GatherQueryOf(rec, false);
    std::vector<uint8_t> h(size_t(n_), 0);
    Status s = s_.host->Gather(q, h.data());
    if (!s.ok()) return Error(s.message());
    // Looked up after the host ran: shading the hits may run shaders, and
    // nothing held across that call may point into containers they can change.
    RegData& hit = R(in.b);
    for (int i = 0; i < n_; ++i) hit.f[size_t(i)] = h[size_t(i)] ? 1.f : 0.f;
    return true;
  }

  // --- gather5: gather bodies with samples as lanes (gatherwide.h).
  // The plan of this batched loop, or null when its body runs sample by
  // sample: a uniform, array or string output variable takes one value per
  // sample, not a lane.
  const WideGatherPlan* WidePlan(const LoopRec& rec, const Instr& in) {
    if (!WideGatherEnabled() || !R(in.b).varying) return nullptr;
    std::vector<int32_t> filled{in.b};
    for (size_t j = 0; j < rec.query.options.size(); ++j) {
      if (!rec.query.options[j].isOutput) continue;
      const int32_t r = prog_.args[size_t(rec.args + 5 + 2 * int(j) + 1)];
      const RegData& v = R(r);
      if (!v.varying || v.len >= 0 || v.type == BaseType::String) return nullptr;
      filled.push_back(r);
    }
    auto it = s_.widePlans.find(pc_);
    if (it == s_.widePlans.end() || it->second.filled != filled)
      it = s_.widePlans
               .insert_or_assign(pc_, PlanWideGather(prog_, pc_, filled,
                                                     [this](size_t pc, int k) {
                                                       auto f = s_.pluginCalls.find(pc);
                                                       if (f == s_.pluginCalls.end()) return true;
                                                       const auto& params = f->second.prototype->params;
                                                       return size_t(k - 1) >= params.size() ||
                                                              params[size_t(k - 1)].isOutput;
                                                     }))
               .first;
    return it->second.ok ? &it->second : nullptr;
  }

  // Lanes of a gather-written register for samples k0 .. k0 + K - 1 of the
  // chunk: the hit flags, or the output's value where the host gave one
  // (every traced ray, or only hits) and else the value the one-sample loop
  // would still hold (the point's last one before).
  bool FillWide(const LoopRec& rec, const Instr& in, int32_t reg, int k0, int K, const Mask& entry, RegData& lanes) {
    const GatherSamples& b = rec.batch;
    const size_t n = size_t(n_);
    if (reg == in.b) {
      HitLanes(b.hit.data() + size_t(k0) * n, size_t(K) * n, lanes.f.data());
      return true;
    }
    const RegData& x = R(reg);
    const size_t comps = size_t(x.comps);
    std::vector<size_t> from;  // the options writing reg, in the order the one-sample loop writes them
    for (size_t j = 0; j < b.outputs.size() && j < rec.query.options.size(); ++j) {
      if (b.outputs[j].empty() || prog_.args[size_t(rec.args + 5 + 2 * int(j) + 1)] != reg) continue;
      if (b.outputs[j].size() < size_t(b.count) * n * comps) return Error("gather: the host traced too few outputs");
      from.push_back(j);
    }
    if (!from.empty() && from.back() < b.onMiss.size() && b.onMiss[from.back()]) {
      // Given on every ray (ray:direction): the chunk's values as they are,
      // already sample-major (inactive points' lanes are never read).
      const float* src = b.outputs[from.back()].data() + size_t(k0) * n * comps;
      std::copy_n(src, size_t(K) * n * comps, lanes.f.data());
      return true;
    }
    for (size_t i = 0; i < n; ++i) {
      if (!entry[i]) continue;
      const float* cur = x.f.data() + i * comps;
      for (size_t k = 0; k < size_t(K); ++k) {
        const size_t slot = (size_t(k0) + k) * n + i;
        for (size_t j : from)
          if ((j < b.onMiss.size() && b.onMiss[j]) || b.hit[slot]) cur = b.outputs[j].data() + slot * comps;
        std::copy_n(cur, comps, lanes.f.data() + (k * n + i) * comps);
      }
    }
    return true;
  }

  // The rest of the current chunk's samples, from rec.index, through the
  // body at once: the plan's registers swapped for lanes of every sample,
  // the body run by an Exec of that many lanes (its sliced instructions
  // sample by sample here, on the narrow carried registers), the lanes of
  // the last sample kept where the loop's value outlives it.
  bool GatherWide(const WideGatherPlan& plan, LoopRec& rec, const Instr& in, size_t& next) {
    if (!FetchChunk(rec)) return false;
    const GatherSamples& b = rec.batch;
    const int k0 = rec.index - b.first, K = b.first + b.count - rec.index;
    const size_t n = size_t(n_), lanes = size_t(K) * n;
    size_t floats = 0;
    for (const WideGatherPlan::Wide& w : plan.wide) floats += lanes * R(w.reg).PointStride();
    if (K < 2 || floats > kWideGatherFloats) return GatherFromBatch(rec, in);
    const size_t gatherPc = pc_;
    const Mask entry = Top().m;
    wide_.resize(plan.wide.size());
    for (size_t j = 0; j < plan.wide.size(); ++j) {
      const RegData& x = R(plan.wide[j].reg);
      RegData& d = wide_[j];
      d.type = x.type, d.comps = x.comps, d.varying = true, d.len = x.len;
      const size_t per = n * x.PointStride();
      d.f.resize(size_t(K) * per);
      if (plan.wide[j].kind == WideGatherPlan::Kind::Invariant)
        for (size_t k = 0; k < size_t(K); ++k) std::copy_n(x.f.data(), per, d.f.data() + k * per);
      if (plan.wide[j].kind == WideGatherPlan::Kind::Filled && !FillWide(rec, in, plan.wide[j].reg, k0, K, entry, d))
        return false;
    }
    for (size_t j = 0; j < plan.wide.size(); ++j) std::swap(R(plan.wide[j].reg), wide_[j]);
    Mask top(lanes);
    for (size_t k = 0; k < size_t(K); ++k) std::copy(entry.begin(), entry.end(), top.begin() + k * n);
    Exec wide(s_, int(lanes), std::move(top));
    bool ok = true;
    for (size_t pc = plan.begin; ok && pc < plan.end;) {
      const Instr& body = prog_.code[pc];
      size_t after = pc + 1;
      if (plan.sliced[pc - plan.begin]) {
        ok = StepSliced(wide, plan, body, pc, K);
      } else {
        wide.pc_ = pc;
        ok = wide.Step(body, after);
        if (!ok) error_ = wide.error_;
      }
      if (!ok) failedAt_ = &body;
      pc = after;
    }
    for (size_t j = 0; j < plan.wide.size(); ++j) std::swap(R(plan.wide[j].reg), wide_[j]);
    pc_ = gatherPc;
    if (!ok) return false;
    for (size_t j = 0; j < plan.wide.size(); ++j) {
      const WideGatherPlan::Kind kind = plan.wide[j].kind;
      if (kind != WideGatherPlan::Kind::Filled && kind != WideGatherPlan::Kind::Live) continue;
      RegData& x = R(plan.wide[j].reg);
      const size_t per = x.PointStride();
      const float* last = wide_[j].f.data() + size_t(K - 1) * n * per;
      for (size_t i = 0; i < n; ++i)
        if (entry[i]) std::copy_n(last + i * per, per, x.f.data() + i * per);
    }
    rec.index += K - 1;
    next = gatherPc;  // GatherNext again: the next chunk, or the loop's end
    return true;
  }

  // A body instruction that touches a carried register, run once per sample
  // in order over the grid's points: its wide operands are swapped for the
  // sample's slice of their lanes (and written back where it writes them).
  bool StepSliced(Exec& wide, const WideGatherPlan& plan, const Instr& in, size_t pc, int K) {
    const size_t n = size_t(n_);
    const uint8_t* laneMask = wide.Top().m.data();
    // A carried sum r += y: the samples' terms added in their order, as the
    // one-sample loop adds them (the same float operations).
    if ((in.op == Op::AddF || in.op == Op::AddT) && (in.a == in.b) != (in.a == in.c)) {
      RegData& r = R(in.a);
      const RegData& y = R(in.a == in.b ? in.c : in.b);
      const size_t comps = in.op == Op::AddF ? 1 : 3;
      if (comps == 1 && r.varying && r.len < 0 && y.len < 0 && (!y.varying || y.f.size() >= size_t(K) * n)) {
        AddCarried(r.f.data(), y.f.data(), y.varying, laneMask, n, size_t(K));  // --- gather6: in SIMD
        return true;
      }
      if (r.varying && r.len < 0 && y.len < 0 && (!y.varying || y.f.size() >= size_t(K) * n * comps)) {
        const size_t ys = y.varying ? comps : 0;
        for (size_t k = 0; k < size_t(K); ++k)
          for (size_t i = 0; i < n; ++i) {
            if (!laneMask[k * n + i]) continue;
            for (size_t c = 0; c < comps; ++c) r.f[i * comps + c] += y.f[(k * n + i) * ys + c];
          }
        return true;
      }
    }
    // An accumulating shadeop (shProject): one call over every sample's
    // lanes into zeroed terms, then each point's terms added in order.
    if (const int32_t acc = AccumulatedArgument(in, pc, plan); acc >= 0) {
      RegData& terms = accumulated_;
      {
        const RegData& narrow = R(acc);
        terms.type = narrow.type, terms.comps = narrow.comps, terms.varying = true, terms.len = narrow.len;
        terms.f.assign(size_t(K) * n * narrow.PointStride(), 0.f);
      }
      std::swap(R(acc), terms);  // the register is the zeroed lanes, `terms` its values
      wide.pc_ = pc;
      size_t after = pc + 1;
      const bool ok = wide.Step(in, after);
      if (!ok) error_ = wide.error_;
      std::swap(R(acc), terms);
      if (!ok) return false;
      RegData& r = R(acc);
      const size_t per = r.PointStride();
      if (terms.len != r.len) return Error("an array changes length in a gather body run over its samples");
      // Point by point, its terms in sample order (gatherlanes.h).
      AddTerms(r.f.data(), terms.f.data(), laneMask, n, size_t(K), per);
      return true;
    }
    const auto& ops = plan.sliceOperands[pc - plan.begin];
    slices_.resize(ops.size());
    for (size_t k = 0; k < size_t(K); ++k) {
      const uint8_t* active = wide.Top().m.data() + k * n;
      if (std::none_of(active, active + n, [](uint8_t a) { return a != 0; })) continue;
      Mask m = TakeMask();
      std::copy(active, active + n, m.begin());
      for (size_t j = 0; j < ops.size(); ++j) {
        RegData& lanes = R(ops[j].reg);
        RegData& slice = slices_[j];
        slice.type = lanes.type, slice.comps = lanes.comps, slice.varying = true, slice.len = lanes.len;
        const size_t per = n * lanes.PointStride();
        slice.f.assign(lanes.f.begin() + ptrdiff_t(k * per), lanes.f.begin() + ptrdiff_t((k + 1) * per));
        std::swap(lanes, slice);
      }
      PushLevel(std::move(m));
      size_t after = pc + 1;
      pc_ = pc;
      const bool ok = Step(in, after);
      PopLevel();
      for (size_t j = 0; j < ops.size(); ++j) {
        RegData& slice = R(ops[j].reg);
        RegData& lanes = slices_[j];
        const size_t per = n * lanes.PointStride();
        if (ok && slice.len != lanes.len) return Error("an array changes length in a gather body run over its samples");
        if (ops[j].write) std::copy_n(slice.f.data(), per, lanes.f.data() + k * per);
        std::swap(slice, lanes);
      }
      if (!ok) return false;
    }
    return true;
  }

  // The register a sliced plugin call accumulates into, or -1: the call's
  // function is an accumulating shadeop (shadeophost.h) whose one output
  // argument is a carried float register named once in the call.
  int32_t AccumulatedArgument(const Instr& in, size_t pc, const WideGatherPlan& plan) {
    if (in.op != Op::PluginCall) return -1;
    auto it = s_.pluginCalls.find(pc);
    if (it == s_.pluginCalls.end() || !it->second.accumulates) return -1;
    const auto& params = it->second.prototype->params;
    int32_t out = -1;
    for (int k = 1; k < in.d; ++k) {
      if (size_t(k - 1) >= params.size()) return -1;
      if (!params[size_t(k - 1)].isOutput) continue;
      if (out >= 0) return -1;
      out = prog_.args[size_t(in.c + k)];
    }
    if (out < 0 || R(out).type != BaseType::Float || !R(out).varying) return -1;
    for (const WideGatherPlan::Wide& w : plan.wide)
      if (w.reg == out) return -1;
    int named = 0;
    for (int k = 0; k < in.d; ++k) named += prog_.args[size_t(in.c + k)] == out;
    return named == 1 ? out : -1;
  }

  bool PluginCall(const Instr& in, size_t pc) {
    auto it = s_.pluginCalls.find(pc);
    if (!s_.plugins || it == s_.pluginCalls.end())
      return Error("no plugin host: cannot call shadeop '" + PluginName(prog_.calls[size_t(in.b)]) + "'");
    const shadeop::Resolved& f = it->second;
    const shadeop::Prototype& proto = *f.prototype;
    // Buffers kept across calls (members): a plugin call per gather sample
    // (shBake.sl's shProject) made their allocations a visible cost.
    std::vector<shadeop::GridArg>& args = plugin_.args;
    std::vector<std::vector<float>>& scratch = plugin_.scratch;
    std::vector<std::vector<const char*>>& strs = plugin_.strs;
    std::vector<std::pair<int, int>>& broadcast = plugin_.broadcast;  // (arg, reg): float result widened to a triple
    std::vector<int>& stringOuts = plugin_.stringOuts;  // writeable string arguments (and a string result)
    args.clear(), broadcast.clear(), stringOuts.clear();
    if (scratch.size() < size_t(in.d)) scratch.resize(size_t(in.d)), strs.resize(size_t(in.d));
    for (int k = 0; k < in.d; ++k) strs[size_t(k)].clear();
    for (int k = 0; k < in.d; ++k) {
      int32_t r = prog_.args[size_t(in.c + k)];
      const shadeop::ParamType& pt = k == 0 ? proto.result : proto.params[size_t(k - 1)];
      shadeop::GridArg g;
      g.type = pt.type;
      if (r < 0 || pt.type == shadeop::ValueType::Void) {
        g.type = shadeop::ValueType::Void;
        args.push_back(g);
        continue;
      }
      RegData& d = R(r);
      g.varying = d.varying;
      g.isArray = d.len >= 0;
      g.arrayLength = std::max(d.len, 0);
      // Constants are never handed out writeable (a plugin writing to one would
      // change the literal for the rest of the shader): they go as copies.
      const RegKind kind = prog_.regs[size_t(r)].kind;
      g.writeable = k == 0 || (kind != RegKind::Temp && kind != RegKind::Const);
      if (d.type == BaseType::String) {
        for (const std::string& x : d.s) strs[size_t(k)].push_back(x.c_str());
        g.data = strs[size_t(k)].data();
        if (g.writeable) stringOuts.push_back(k);
        g.pointStride = 1, g.elementStride = 1, g.componentStride = 1;
        args.push_back(g);
        continue;
      }
      int want = shadeop::ComponentCount(pt.type);
      if (want == d.comps && kind == RegKind::Const) {
        scratch[size_t(k)] = d.f;
        g.data = scratch[size_t(k)].data();
      } else if (want == d.comps) {
        g.data = d.f.data();
      } else if (d.comps == 1 && want == 3 && !g.isArray) {
        // float argument for a triple parameter (or a float result read into a triple)
        auto& buf = scratch[size_t(k)];
        int pts = d.Points(n_);
        buf.resize(size_t(pts) * 3);
        for (int p = 0; p < pts; ++p) buf[size_t(p) * 3] = buf[size_t(p) * 3 + 1] = buf[size_t(p) * 3 + 2] = d.f[size_t(p)];
        g.data = buf.data();
        g.writeable = false;
      } else if (d.comps == 3 && want == 1 && k == 0) {
        auto& buf = scratch[size_t(k)];
        buf.resize(size_t(d.Points(n_)));
        g.data = buf.data();
        broadcast.emplace_back(k, r);
      } else {
        return Error("shadeop '" + proto.name + "': argument " + std::to_string(k) + " is a " +
                     BaseTypeName(d.type) + ", the plugin expects " + std::string(shadeop::ValueTypeName(pt.type)));
      }
      int comps = want;
      g.componentStride = 1;
      // The register's own layout (point-major): a plugin takes it as it is.
      g.pointStride = comps * (g.isArray ? std::max(g.arrayLength, 1) : 1);
      g.elementStride = comps;
      args.push_back(g);
    }
    shadeop::GridContext grid;
    grid.gridSize = n_;
    grid.runFlags = MaskPtr();
    SourceLocation where{prog_.sourceFile, in.line, in.column};
    RxCallScope rx(s_);  // RxAttribute, RxTransform ... answer for this shader
    Status s = s_.plugins->Call(f, grid, args, where);
    if (!s.ok()) {
      error_ = s.message();
      return false;
    }
    // String results and outputs point at the host's storage: copy them.
    for (int k : stringOuts) {
      RegData& d = R(prog_.args[size_t(in.c + k)]);
      for (size_t e = 0; e < d.s.size() && e < strs[size_t(k)].size(); ++e)
        d.s[e] = strs[size_t(k)][e] ? strs[size_t(k)][e] : "";
    }
    for (auto [k, r] : broadcast) {
      RegData& d = R(r);
      for (int p = 0; p < d.Points(n_); ++p)
        for (int c = 0; c < 3; ++c) d.f[size_t(p) * 3 + c] = scratch[size_t(k)][size_t(p)];
    }
    return true;
  }

  bool Step(const Instr& in, size_t& next) {
    switch (in.op) {
      case Op::Nop: return true;
      case Op::Move: return Move(in);
      case Op::FloatToTriple:
        Map1(in, 3, [](float* d, const float* x) { d[0] = d[1] = d[2] = x[0]; });
        return true;
      case Op::FloatToMatrix:
        Map1(in, 16, [](float* d, const float* x) {
          for (int k = 0; k < 16; ++k) d[k] = k % 5 == 0 ? x[0] : 0.f;
        });
        return true;
#define SHL_F2(OP, EXPR) \
  case Op::OP: Map2(in, 1, [](float* d, const float* x, const float* y) { d[0] = (EXPR); }); return true;
      SHL_F2(AddF, x[0] + y[0])
      SHL_F2(SubF, x[0] - y[0])
      SHL_F2(MulF, x[0] * y[0])
      SHL_F2(DivF, y[0] != 0 ? x[0] / y[0] : 0.f)
      SHL_F2(LtF, x[0] < y[0] ? 1.f : 0.f)
      SHL_F2(LeF, x[0] <= y[0] ? 1.f : 0.f)
      SHL_F2(GtF, x[0] > y[0] ? 1.f : 0.f)
      SHL_F2(GeF, x[0] >= y[0] ? 1.f : 0.f)
      SHL_F2(EqF, x[0] == y[0] ? 1.f : 0.f)
      SHL_F2(NeF, x[0] != y[0] ? 1.f : 0.f)
      SHL_F2(And, x[0] != 0 && y[0] != 0 ? 1.f : 0.f)
      SHL_F2(Or, x[0] != 0 || y[0] != 0 ? 1.f : 0.f)
      SHL_F2(EqT, x[0] == y[0] && x[1] == y[1] && x[2] == y[2] ? 1.f : 0.f)
      SHL_F2(NeT, x[0] != y[0] || x[1] != y[1] || x[2] != y[2] ? 1.f : 0.f)
      SHL_F2(Dot, x[0] * y[0] + x[1] * y[1] + x[2] * y[2])
#undef SHL_F2
#define SHL_T2(OP, E0, E1, E2)                                                  \
  case Op::OP:                                                                  \
    Map2(in, 3, [](float* d, const float* x, const float* y) {                  \
      float r0 = (E0), r1 = (E1), r2 = (E2); d[0] = r0, d[1] = r1, d[2] = r2;   \
    });                                                                         \
    return true;
      SHL_T2(AddT, x[0] + y[0], x[1] + y[1], x[2] + y[2])
      SHL_T2(SubT, x[0] - y[0], x[1] - y[1], x[2] - y[2])
      SHL_T2(MulT, x[0] * y[0], x[1] * y[1], x[2] * y[2])
      SHL_T2(DivT, y[0] != 0 ? x[0] / y[0] : 0.f, y[1] != 0 ? x[1] / y[1] : 0.f,
             y[2] != 0 ? x[2] / y[2] : 0.f)
      SHL_T2(MulFT, x[0] * y[0], x[0] * y[1], x[0] * y[2])
      SHL_T2(DivTF, y[0] != 0 ? x[0] / y[0] : 0.f, y[0] != 0 ? x[1] / y[0] : 0.f,
             y[0] != 0 ? x[2] / y[0] : 0.f)
      SHL_T2(Cross, x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0])
#undef SHL_T2
      case Op::NegF: Map1(in, 1, [](float* d, const float* x) { d[0] = -x[0]; }); return true;
      case Op::Not: Map1(in, 1, [](float* d, const float* x) { d[0] = x[0] == 0 ? 1.f : 0.f; }); return true;
      case Op::NegT:
        Map1(in, 3, [](float* d, const float* x) { d[0] = -x[0], d[1] = -x[1], d[2] = -x[2]; });
        return true;
      case Op::NegM:
        Map1(in, 16, [](float* d, const float* x) { for (int k = 0; k < 16; ++k) d[k] = -x[k]; });
        return true;
      case Op::AddM:
        Map2(in, 16, [](float* d, const float* x, const float* y) { for (int k = 0; k < 16; ++k) d[k] = x[k] + y[k]; });
        return true;
      case Op::SubM:
        Map2(in, 16, [](float* d, const float* x, const float* y) { for (int k = 0; k < 16; ++k) d[k] = x[k] - y[k]; });
        return true;
      case Op::MulFM:
        Map2(in, 16, [](float* d, const float* x, const float* y) { for (int k = 0; k < 16; ++k) d[k] = x[0] * y[k]; });
        return true;
      case Op::MulM:
      case Op::DivM: {
        bool div = in.op == Op::DivM;
        bool singular = false;
        Map2(in, 16, [&](float* d, const float* x, const float* y) {
          Matrix16 a, b, r;
          std::copy(x, x + 16, a.m);
          std::copy(y, y + 16, b.m);
          if (div && !MatInverse(b, b)) singular = true;
          r = MatMul(a, b);
          std::copy(r.m, r.m + 16, d);
        });
        if (singular) return Error("division by a singular matrix");
        return true;
      }
      case Op::EqM:
      case Op::NeM: {
        bool eq = in.op == Op::EqM;
        Map2(in, 1, [eq](float* d, const float* x, const float* y) {
          d[0] = std::equal(x, x + 16, y) == eq ? 1.f : 0.f;
        });
        return true;
      }
      case Op::EqS:
      case Op::NeS: {
        bool same = R(in.b).s == R(in.c).s;
        R(in.a).f[0] = same == (in.op == Op::EqS) ? 1.f : 0.f;
        if (R(in.a).varying) std::fill(R(in.a).f.begin(), R(in.a).f.end(), R(in.a).f[0]);
        return true;
      }
      case Op::Select: {
        // a = b ? c : d
        RegData& d = R(in.a);
        const RegData& c = R(in.b);
        const RegData& x = R(in.c);
        const RegData& y = R(in.d);
        if (d.type == BaseType::String) {
          d.s = c.f[0] != 0 ? x.s : y.s;
          return true;
        }
        const int comps = d.comps;
        const uint8_t* m = d.varying ? MaskPtr() : nullptr;
        int count = d.varying ? n_ : 1;
        for (int i = 0; i < count; ++i) {
          if (m && !m[i]) continue;
          bool t = c.f[c.varying ? size_t(i) : 0] != 0;
          const RegData& src = t ? x : y;
          const float* p = src.f.data() + (src.varying ? size_t(i) * comps : 0);
          std::copy(p, p + comps, d.f.data() + size_t(i) * comps);
        }
        return true;
      }
      case Op::CompGet: return CompGet(in, false);
      case Op::CompSet: return CompGet(in, true);
      case Op::ArrayGet: return ArrayGet(in);
      case Op::ArraySet: return ArraySet(in);
      case Op::ArrayAlloc: {
        float len = R(in.b).f[0];
        if (!(len >= 0) || len > float(1 << 22))
          return Error("array length " + std::to_string(len) + " is negative or too large");
        size_t bytes = size_t(len) * size_t(R(in.a).Points(n_) * R(in.a).comps) * sizeof(float);
        if (bytes > (size_t(1) << 30)) return Error("array of " + std::to_string(int(len)) +
                                                    " elements is too large for this grid");
        R(in.a).Resize(n_, int(len));
        return true;
      }
      case Op::Jmp: next = size_t(in.a); return true;
      case Op::IfBegin: {
        const RegData& c = R(in.b);
        Mask t = TakeMask(), e = TakeMask();
        const Mask& cur = Top().m;
        for (int i = 0; i < n_; ++i) {
          bool v = c.f[c.varying ? size_t(i) : 0] != 0;
          t[size_t(i)] = cur[size_t(i)] && v;
          e[size_t(i)] = cur[size_t(i)] && !v;
        }
        bool any = Any(t);
        PushLevel(std::move(t));
        Top().elseM = std::move(e);
        if (!any) next = size_t(in.a);
        return true;
      }
      case Op::Else: {
        Level& l = Top();
        if (l.elseM.size() != size_t(n_)) return Error("bad if/else nesting");
        std::swap(l.m, l.elseM);
        l.elseM.clear();  // keeps the then-mask's storage for the pool
        l.full = All(l.m);
        if (!Any(l.m)) next = size_t(in.a);
        return true;
      }
      case Op::IfEnd: PopLevel(); return true;
      case Op::LoopBegin: {
        PushLevel(Top().m);
        LoopRec rec;
        rec.level = levels_.size() - 1;
        rec.continued.assign(size_t(n_), 0);
        loops_.push_back(std::move(rec));
        return true;
      }
      case Op::LoopTest: {
        const RegData& c = R(in.b);
        Level& l = Top();
        bool any = false;
        for (int i = 0; i < n_; ++i) {
          if (!l.m[size_t(i)]) continue;
          if (c.f[c.varying ? size_t(i) : 0] == 0) l.m[size_t(i)] = 0;
          else any = true;
        }
        l.full = l.full && any && All(l.m);
        if (!any) next = size_t(in.a);
        return true;
      }
      case Op::LoopNext: {
        if (loops_.empty() || loops_.back().kind != LoopRec::Loop) return Error("bad loop nesting");
        LoopRec& rec = loops_.back();
        Level& l = levels_[rec.level];
        for (int i = 0; i < n_; ++i)
          if (rec.continued[size_t(i)]) l.m[size_t(i)] = 1, rec.continued[size_t(i)] = 0;
        l.full = All(l.m);
        return true;
      }
      case Op::LoopEnd:
      case Op::IllumEnd:
      case Op::GatherEnd:
        if (!loops_.empty() && loops_.back().kind == LoopRec::Illum && s_.spareLights.size() < kKeptMasks)
          s_.spareLights.push_back(std::move(loops_.back().lights));  // --- lights: for the next loop
        if (!loops_.empty()) loops_.pop_back();
        PopLevel();
        return true;
      case Op::Break:
      case Op::Continue: {
        if (int(loops_.size()) < in.a || in.a < 1) return Error("break/continue outside a loop");
        LoopRec& rec = loops_[loops_.size() - size_t(in.a)];
        if (in.op == Op::Continue && rec.kind != LoopRec::Loop) {
          ClearActive(rec.level, nullptr, false);  // the next light/sample starts from entry
          return true;
        }
        if (in.op == Op::Break) {
          ClearActive(rec.level, nullptr);
        } else {
          ClearActive(rec.level, &rec.continued);
        }
        return true;
      }
      case Op::FuncBegin:
        PushLevel(Top().m);
        funcs_.push_back(levels_.size() - 1);
        return true;
      case Op::Return:
        if (funcs_.empty()) {
          ClearActive(0, nullptr);  // return from the shader body
        } else {
          ClearActive(funcs_.back(), nullptr);
        }
        return true;
      case Op::FuncEnd:
        if (!funcs_.empty()) funcs_.pop_back();
        PopLevel();
        return true;
      case Op::IllumBegin: {
        LoopRec rec;
        rec.kind = LoopRec::Illum;
        rec.args = in.a;
        rec.entry = Top().m;
        const RegData& P = R(prog_.args[size_t(in.a + 1)]);
        IlluminanceQuery q;
        if (prog_.args[size_t(in.a)] >= 0) q.category = R(prog_.args[size_t(in.a)]).s[0];
        q.n = n_;
        q.P = P.f.data();
        q.pointStride = P.varying ? 3 : 0;
        if (const RegData* axis = OptReg(prog_.args[size_t(in.a + 2)]))
          q.N = axis->f.data(), q.normalStride = axis->varying ? 3 : 0;
        else if (const RegData* N = s_.Global("N"))
          q.N = N->f.data(), q.normalStride = N->varying ? 3 : 0;
        q.mask = rec.entry.data();
        q.shader = s_.self;
        rec.outerLight = s_.currentLight;
        if (!s_.spareLights.empty()) {  // --- lights: storage of an earlier loop's lights
          rec.lights = std::move(s_.spareLights.back());
          s_.spareLights.pop_back();
        }
        Status s = s_.host->Illuminance(q, rec.lights);
        if (!s.ok()) return Error(s.message());
        PushLevel(Top().m);
        rec.level = levels_.size() - 1;
        loops_.push_back(std::move(rec));
        return true;
      }
      case Op::IllumNext:
        if (loops_.empty() || loops_.back().kind != LoopRec::Illum) return Error("bad loop nesting");
        return IllumNext(in, next);
      case Op::Illuminate: return LightStatement(in, next, false);
      case Op::Solar: return LightStatement(in, next, true);
      case Op::GatherBegin: {
        LoopRec rec;
        rec.kind = LoopRec::Gather;
        rec.args = in.a;
        rec.argc = in.b;
        rec.entry = Top().m;
        float samples = R(prog_.args[size_t(in.a + 4)]).f[0];
        rec.count = std::isfinite(samples) ? int(std::clamp(samples, 0.f, 1e6f)) : 0;
        PushLevel(Top().m);
        rec.level = levels_.size() - 1;
        loops_.push_back(std::move(rec));
        return true;
      }
      case Op::GatherNext:
        if (loops_.empty() || loops_.back().kind != LoopRec::Gather) return Error("bad loop nesting");
        return GatherNext(in, next);
      case Op::ParamInit:
        if (s_.bound[size_t(in.a)]) next = size_t(in.b);
        return true;
      case Op::Call: return Call(in);
      case Op::PluginCall: return PluginCall(in, pc_);
    }
    return Error("bad instruction");
  }

  Shader::State& s_;
  const int n_;
  const Program& prog_;
  std::vector<Level> levels_;
  std::vector<LoopRec> loops_;
  std::vector<size_t> funcs_;
  std::vector<Mask> spare_;  // masks of popped levels, reused
  struct PluginBuffers {
    std::vector<shadeop::GridArg> args;
    std::vector<std::vector<float>> scratch;
    std::vector<std::vector<const char*>> strs;
    std::vector<std::pair<int, int>> broadcast;
    std::vector<int> stringOuts;
  } plugin_;  // PluginCall's, reused across calls
  std::vector<ArgRef> args_;
  std::string error_;
  size_t pc_ = 0;
  // --- gather5: GatherWide's lanes and StepSliced's slices (reused), and
  // the body instruction that failed in a wide run (for its location).
  std::vector<RegData> wide_, slices_;
  RegData accumulated_;  // an accumulating shadeop's terms, a lane per sample
  const Instr* failedAt_ = nullptr;
};

}  // namespace

void Shader::SetStepLimit(size_t steps) { st_->stepLimit = steps; }

Status Shader::Run(const uint8_t* runMask) {
  if (!st_->sizeError.empty()) return MakeError(st_->sizeError);
  st_->lightCache.valid = false;
  st_->self = this;
  st_->currentLight = nullptr;
  st_->randomCalls.assign(size_t(st_->n), 0);  // every Run draws the same values
  st_->uniformRandomCalls = 0;
  Exec e(*st_);
  return e.Run(runMask);
}

void LightList::Add(Shader* light, const LightGeometry* geometry) {
  // A light without illuminate() or solar() is ambient: it gives Cl alone.
  bool ambient = true;
  for (const Instr& in : light->program().code)
    if (in.op == Op::Illuminate || in.op == Op::Solar) ambient = false;
  lights_.push_back({light, geometry, ambient});
}

namespace {

// --- lights: LightList's scratch, per thread and kept across grids (a
// frame calls Illuminate once per grid and light loop). A light's run can
// shade ray hits whose surfaces query their lights on the same thread, so
// each nesting depth has its own (a deque: deeper ones leave outer ones in place).
struct LightScratch {
  std::vector<float> ps, ns;  // Ps, Ns as n points when the query's are not
  std::vector<float> lp, ln;  // an area light's sample points and normals
};
thread_local std::deque<LightScratch> tLightScratch;
thread_local size_t tLightDepth = 0;
struct ScratchLease {
  LightScratch& scratch;
  ScratchLease() : scratch(Take()) {}
  ~ScratchLease() { --tLightDepth; }
  static LightScratch& Take() {
    if (tLightScratch.size() <= tLightDepth) tLightScratch.emplace_back();
    return tLightScratch[tLightDepth++];
  }
};

// n points of 3 floats from values of the given stride (0: one value for all;
// null values: zeros), or values itself when they already are.
const float* Points3(const float* values, int stride, int n, std::vector<float>& scratch) {
  if (values && stride == 3) return values;
  scratch.resize(size_t(n) * 3);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) scratch[size_t(i) * 3 + k] = values ? values[size_t(i) * size_t(stride) + k] : 0.f;
  return scratch.data();
}

// A global or output of a run light as n colours/vectors in dst (storage reused).
void FetchTriple(const Shader& light, const char* name, int n, std::vector<float>& dst) {
  int comps = 0;
  bool varying = false;
  const float* v = light.Value(name, &comps, &varying);
  dst.resize(size_t(n) * 3);
  if (!v) {
    std::fill(dst.begin(), dst.end(), 0.f);
  } else if (varying) {
    std::copy(v, v + size_t(n) * 3, dst.begin());
  } else {
    for (int i = 0; i < n; ++i) std::copy(v, v + 3, dst.begin() + std::ptrdiff_t(i) * 3);
  }
}

}  // namespace

Status LightList::Illuminate(const IlluminanceQuery& q, std::vector<LightSample>& out) {
  // The samples of `out` are refilled in place: their vectors keep their
  // storage from the last query of this instance (a light loop's, or the
  // surface's diffuse()/specular() cache), so nothing is allocated per grid.
  size_t used = 0;
  // Ps is the surface point being lit, Ns the normal it is lit about
  // (RISpec's light-shader globals; see IlluminanceQuery::N): the same for
  // every light.
  const ScratchLease lease;
  LightScratch& scratch = lease.scratch;
  const float* ps = Points3(q.P, q.pointStride, q.n, scratch.ps);
  const float* ns = Points3(q.N, q.normalStride, q.n, scratch.ns);
  for (const Entry& entry : lights_) {
    Shader* light = entry.shader;
    if (light->program().regs.empty() || (q.ambientOnly && !entry.ambient)) continue;
    const int samples = entry.geometry ? entry.geometry->Samples() : 1;
    for (int k = 0; k < samples; ++k) {
      const float* P = ps;
      if (entry.geometry) {
        scratch.lp.assign(size_t(q.n) * 3, 0.f), scratch.ln.assign(size_t(q.n) * 3, 0.f);
        entry.geometry->Place(q, k, scratch.lp.data(), scratch.ln.data());
        P = scratch.lp.data();
      }
      light->SetGrid(q.n);
      light->SetMessageShader("surface", q.shader);  // surface("name", v) in the light
      Status s = light->SetGlobal("Ps", ps, true);
      if (!s.ok()) return s;
      s = light->SetGlobal("Ns", ns, true);
      if (!s.ok()) return s;
      s = light->SetGlobal("P", P, true);
      if (!s.ok()) return s;
      if (entry.geometry)
        if (s = light->SetGlobal("N", scratch.ln.data(), true); !s.ok()) return s;
      s = light->Run(q.mask);
      if (!s.ok()) return s;
      if (used == out.size()) out.emplace_back();
      LightSample& ls = out[used++];
      FetchTriple(*light, "Cl", q.n, ls.Cl);
      FetchTriple(*light, "Ol", q.n, ls.Ol);
      light->Parameters(ls.params);  // for lightsource() in the surface
      ls.category.clear();
      for (const ParamValue& v : ls.params)
        if (v.name == "__category" && v.type == BaseType::String && !v.s.empty()) ls.category = v.s[0];
      if (entry.ambient) {
        ls.L.clear(), ls.valid.clear();
      } else {
        FetchTriple(*light, "L", q.n, ls.L);
        for (float& x : ls.L) x = -x;  // the light's L points at the surface
        ls.valid.assign(light->LitMask().begin(), light->LitMask().end());
      }
      if (entry.geometry)
        if (s = entry.geometry->Weigh(q, k, P, ls.Cl.data()); !s.ok()) return s;
    }
  }
  out.resize(used);
  return {};
}

}  // namespace shl::sl
