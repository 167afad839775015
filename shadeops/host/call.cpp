// Running a resolved shadeop over a grid: argument marshalling for the
// iterator API (once per grid) and the classic API (once per active point).
#include <array>
#include <cstring>
#include <deque>
#include <span>
#include <utility>
#include <vector>

#include "shadeops/host/hostimpl.h"

namespace shl::shadeop {
namespace {

bool IsTriple(ValueType t) {
  return t == ValueType::Point || t == ValueType::Vector || t == ValueType::Normal;
}

// Types whose storage is identical, so an argument of one can be handed to a
// parameter of the other without conversion.
bool SameStorage(ValueType param, ValueType arg) {
  return param == arg || (IsTriple(param) && IsTriple(arg));
}

int RslTypeCode(ValueType t) {
  switch (t) {
    case ValueType::Void: return k_RslVoid;
    case ValueType::Float: return k_RslFloat;
    case ValueType::Point: return k_RslPoint;
    case ValueType::Vector: return k_RslVector;
    case ValueType::Normal: return k_RslNormal;
    case ValueType::Color: return k_RslColor;
    case ValueType::Matrix: return k_RslMatrix;
    case ValueType::String: return k_RslString;
  }
  return k_RslVoid;
}

// The VM's view of one argument with every stride resolved.
struct View {
  char* base = nullptr;
  size_t scalar = sizeof(float);  // bytes per float / string slot
  int comps = 1, elems = 1;
  int ps = 0, es = 0, cs = 0;     // in scalars
  bool varying = false;

  char* At(int p, int e, int c) const {
    return base + (static_cast<long>(p) * ps + static_cast<long>(e) * es + static_cast<long>(c) * cs) *
                      static_cast<long>(scalar);
  }
  bool Contiguous() const { return cs == 1 && es == comps && (!varying || ps >= comps * elems); }
};

View MakeView(const GridArg& a) {
  View v;
  v.base = static_cast<char*>(a.data);
  v.scalar = a.type == ValueType::String ? sizeof(const char*) : sizeof(float);
  v.comps = ComponentCount(a.type);
  v.elems = a.isArray ? a.arrayLength : 1;
  v.cs = a.componentStride >= 0 ? a.componentStride : 1;
  v.es = a.elementStride >= 0 ? a.elementStride : v.comps;
  v.ps = a.pointStride >= 0 ? a.pointStride : v.comps * v.elems;
  v.varying = a.varying;
  return v;
}

void CopyValue(const View& from, int p, const View& to, int q) {
  for (int e = 0; e < from.elems; ++e)
    for (int c = 0; c < from.comps; ++c) std::memcpy(to.At(q, e, c), from.At(p, e, c), from.scalar);
}

// CopyValue for each point q of `points` (from point q, or point 0 when
// from is uniform, to point q), with the slot size (a float or a string
// pointer) a constant so each copy compiles to a move: this runs for every
// element of every active point of every call (an SH array of 16 per point
// per gather sample in shBake.sl), where a libc memcpy per value cost more
// than the shadeop.
template <size_t kScalar>
void CopySlots(const View& from, const View& to, std::span<const int> points) {
  const long fromStride = from.varying ? long(from.ps) * long(kScalar) : 0;
  const long toStride = long(to.ps) * long(kScalar);
  // The loop whose writes are contiguous goes innermost: points when the
  // destination keeps a slot of every point together (element-major
  // storage), slots when it keeps a point's slots together (the plugin's
  // layout).
  if (to.ps <= to.es || from.elems * from.comps == 1) {
    for (int e = 0; e < from.elems; ++e)
      for (int c = 0; c < from.comps; ++c) {
        const char* src = from.At(0, e, c);
        char* dst = to.At(0, e, c);
        for (int q : points) std::memcpy(dst + q * toStride, src + q * fromStride, kScalar);
      }
    return;
  }
  thread_local std::vector<std::pair<long, long>> slots;  // (from, to) byte offsets within a point
  slots.clear();
  for (int e = 0; e < from.elems; ++e)
    for (int c = 0; c < from.comps; ++c)
      slots.emplace_back(from.At(0, e, c) - from.base, to.At(0, e, c) - to.base);
  for (int q : points) {
    const char* src = from.base + q * fromStride;
    char* dst = to.base + q * toStride;
    for (auto [f, t] : slots) std::memcpy(dst + t, src + f, kScalar);
  }
}

void CopyPoints(const View& from, const View& to, std::span<const int> points) {
  if (from.scalar == sizeof(float)) return CopySlots<sizeof(float)>(from, to, points);
  if (from.scalar == sizeof(const char*)) return CopySlots<sizeof(const char*)>(from, to, points);
  for (int q : points) CopyValue(from, from.varying ? q : 0, to, q);
}

// Per-thread scratch reused across calls, and the arena that holds strings
// returned by classic shadeops until the next call on this thread.
struct Scratch {
  std::vector<unsigned int> flags;
  std::vector<int> active;
  std::deque<std::string> strings;
};
thread_local Scratch tScratch;

// The context of one iterator-API call.
class CallContext final : public RslContext {
 public:
  CallContext(PluginHost::Impl* host, const Function* f, const SourceLocation* where)
      : host_(host), function_(f), messages_(f->plugin, where) {}
  RixInterface* GetRixInterface(RixInterfaceId id) const override {
    if (id == k_RixMessages) return &messages_;
    if (id == k_RixStorage) return &host_->storage;
    return nullptr;
  }
  const char* GetPluginName() const override { return function_->plugin->path.c_str(); }
  RixStorage* GetGlobalStorage() const override { return &host_->storage; }
  void* GetThreadData() const override { return host_->GetData(function_->plugin); }
  void SetThreadData(void* data, RslCleanupFunc cleanup) override {
    host_->SetData(function_->plugin, data, cleanup, this);
  }
  void* GetLocalData() const override { return host_->GetData(function_); }
  void SetLocalData(void* data, RslCleanupFunc cleanup) override {
    host_->SetData(function_, data, cleanup, this);
  }

 private:
  PluginHost::Impl* host_;
  const Function* function_;
  mutable HostMessages messages_;
};

std::string ArgName(size_t i) { return i == 0 ? "result" : "argument " + std::to_string(i); }

}  // namespace

Status PluginHost::Call(const Resolved& r, const GridContext& grid, std::span<const GridArg> args,
                        const SourceLocation& where) {
  if (!r.function) return MakeError(where, "shadeop call without a resolved function");
  const Function& f = *r.function;
  const Prototype& proto = f.proto;
  auto fail = [&](const std::string& what) {
    return MakeError(where, f.slName + " (\"" + proto.ToString() + "\" in " + f.plugin->path + "): " + what);
  };
  if (args.size() != proto.params.size() + 1)
    return fail("called with " + std::to_string(static_cast<int>(args.size()) - 1) + " arguments");
  if (grid.gridSize < 1) return fail("empty grid");
  for (size_t i = 0; i < args.size(); ++i) {
    const ParamType& pt = i == 0 ? proto.result : proto.params[i - 1];
    const GridArg& a = args[i];
    if (i == 0 && pt.type == ValueType::Void) continue;
    if (!SameStorage(pt.type, a.type) || pt.isArray != a.isArray)
      return fail(ArgName(i) + " is " + std::string(ValueTypeName(a.type)) + (a.isArray ? "[]" : "") +
                  ", the prototype wants " + pt.ToString());
    if (a.isArray && (a.arrayLength < 1 || (pt.arrayLength > 0 && pt.arrayLength != a.arrayLength)))
      return fail(ArgName(i) + " has array length " + std::to_string(a.arrayLength));
    if (!a.data) return fail(ArgName(i) + " has no storage");
  }
  impl_->EnsureInit(f);

  // Run flags as the plugin API wants them, and the active points.
  Scratch& scratch = tScratch;
  scratch.strings.clear();
  const int n = grid.gridSize;
  scratch.flags.resize(n);
  scratch.active.resize(n);
  int actives = 0;
  for (int p = 0; p < n; ++p) {
    // Written always, counted when active: no branch on run flags that a
    // gather body run over its samples makes random.
    scratch.flags[p] = grid.runFlags ? (grid.runFlags[p] ? 1u : 0u) : 1u;
    scratch.active[actives] = p;
    actives += int(scratch.flags[p]);
  }
  scratch.active.resize(actives);
  if (scratch.active.empty()) return Status::Ok();
  const std::vector<int>& active = scratch.active;
  const int first = active.front();

  if (f.iface == Interface::Iterator) {
    CallContext ctx(impl_.get(), &f, &where);
    ctx.m_runFlags = scratch.flags.data();
    ctx.m_gridSize = n;
    ctx.m_numActive = static_cast<int>(active.size());
    // On the stack for the usual argument counts: a call per gather sample
    // (shBake.sl's shProject) made these two allocations a visible cost.
    constexpr size_t kStackArgs = 16;
    std::array<RslArg, kStackArgs> stackArgs;
    std::array<const RslArg*, kStackArgs> stackArgv;
    std::vector<RslArg> heapArgs;
    std::vector<const RslArg*> heapArgv;
    if (args.size() > kStackArgs) heapArgs.resize(args.size()), heapArgv.resize(args.size());
    const std::span<RslArg> rslArgs =
        args.size() > kStackArgs ? std::span<RslArg>(heapArgs) : std::span<RslArg>(stackArgs.data(), args.size());
    const std::span<const RslArg*> argv = args.size() > kStackArgs
                                              ? std::span<const RslArg*>(heapArgv)
                                              : std::span<const RslArg*>(stackArgv.data(), args.size());
    // Arguments whose layout or detail differ from what the plugin sees get
    // a contiguous copy: (index, VM view, plugin view, storage).
    struct Copy {
      size_t index;
      View vm, plug;
      std::vector<char> storage;
    };
    std::vector<Copy> copies;
    bool anyVarying = false;
    for (size_t i = 1; i < args.size(); ++i) anyVarying |= args[i].varying;

    for (size_t i = 0; i < args.size(); ++i) {
      const ParamType& pt = i == 0 ? proto.result : proto.params[i - 1];
      const GridArg& a = args[i];
      RslArg& ra = rslArgs[i];
      ra.m_context = &ctx;
      argv[i] = &ra;
      if (i == 0 && pt.type == ValueType::Void) {
        ra.m_type = k_RslVoid;
        ra.m_varying = anyVarying;
        continue;
      }
      ra.m_type = RslTypeCode(pt.type);
      ra.m_isArray = a.isArray;
      ra.m_arrayLength = a.isArray ? a.arrayLength : 0;
      ra.m_writeable = i == 0 || a.writeable;
      const bool plugVarying = pt.detail == Detail::Uniform   ? false
                               : pt.detail == Detail::Varying ? true
                                                              : a.varying;
      ra.m_varying = plugVarying;
      View vm = MakeView(a);
      if (plugVarying == a.varying && vm.Contiguous()) {
        ra.m_data = a.data;
        ra.m_byteStride = static_cast<int>(vm.ps * vm.scalar);
        continue;
      }
      Copy c{i, vm, vm, {}};
      c.plug.cs = 1;
      c.plug.es = vm.comps;
      c.plug.ps = vm.comps * vm.elems;
      c.plug.varying = plugVarying;
      c.storage.assign((plugVarying ? n : 1) * c.plug.ps * vm.scalar, 0);
      c.plug.base = c.storage.data();
      if (plugVarying)
        CopyPoints(vm, c.plug, active);
      else
        CopyValue(vm, vm.varying ? first : 0, c.plug, 0);
      ra.m_data = c.storage.data();
      ra.m_byteStride = static_cast<int>(c.plug.ps * vm.scalar);
      copies.push_back(std::move(c));
    }
    // Vector storage moved into `copies` keeps its buffer, so m_data stays valid.
    int rc = 0;
    try {
      rc = f.entry(&ctx, static_cast<int>(argv.size()), argv.data());
    } catch (const std::exception& e) {
      return fail(std::string("threw: ") + e.what());
    } catch (...) {
      return fail("threw an exception");
    }
    for (Copy& c : copies) {
      if (!rslArgs[c.index].m_writeable) continue;
      if (c.vm.varying)
        CopyPoints(c.plug, c.vm, active);
      else
        CopyValue(c.plug, c.plug.varying ? first : 0, c.vm, 0);
    }
    if (rc != 0) return fail("returned error code " + std::to_string(rc));
    return Status::Ok();
  }

  // Classic interface: one call per active point over per-point copies.
  const size_t argc = args.size();
  std::vector<std::array<float, 16>> values(argc);
  std::vector<STRING_DESC> strings(argc);
  std::vector<std::string> stringBuffers(argc);
  std::vector<void*> argv(argc);
  std::vector<View> views(argc);
  bool allUniform = true;
  for (size_t i = 1; i < argc; ++i) allUniform &= !args[i].varying;
  for (size_t i = 0; i < argc; ++i) {
    views[i] = MakeView(args[i]);
    argv[i] = args[i].type == ValueType::String ? static_cast<void*>(&strings[i]) : values[i].data();
  }
  const bool hasResult = proto.result.type != ValueType::Void;
  constexpr size_t kStringBuffer = 1024;  // room for a string result written in place

  auto load = [&](size_t i, int p) {
    const View& v = views[i];
    const int src = v.varying ? p : 0;
    if (args[i].type == ValueType::String) {
      const char* s = (i == 0) ? "" : *reinterpret_cast<const char**>(v.At(src, 0, 0));
      stringBuffers[i].assign(s ? s : "");
      stringBuffers[i].resize(std::max(stringBuffers[i].size() + 1, kStringBuffer), '\0');
      strings[i] = STRING_DESC{};
      strings[i].s = stringBuffers[i].data();
      strings[i].buflen = static_cast<int>(stringBuffers[i].size());
    } else {
      for (int c = 0; c < v.comps; ++c)
        values[i][c] = i == 0 ? 0.0f : *reinterpret_cast<const float*>(v.At(src, 0, c));
    }
  };
  auto store = [&](size_t i, int p) {
    const View& v = views[i];
    const int dst = v.varying ? p : 0;
    if (args[i].type == ValueType::String) {
      const char* s = strings[i].s ? strings[i].s : "";
      scratch.strings.emplace_back(s, strings[i].s == stringBuffers[i].data()
                                          ? strnlen(s, stringBuffers[i].size())
                                          : std::strlen(s));
      *reinterpret_cast<const char**>(v.At(dst, 0, 0)) = scratch.strings.back().c_str();
    } else {
      for (int c = 0; c < v.comps; ++c) *reinterpret_cast<float*>(v.At(dst, 0, c)) = values[i][c];
    }
  };

  const std::vector<int> once{first};
  for (int p : allUniform ? once : active) {
    for (size_t i = hasResult ? 0 : 1; i < argc; ++i) load(i, p);
    try {
      // The classic return value carries no agreed meaning; it is ignored.
      (void)f.classic(f.initData, static_cast<int>(argc), argv.data());
    } catch (const std::exception& e) {
      return fail(std::string("threw: ") + e.what());
    } catch (...) {
      return fail("threw an exception");
    }
    if (hasResult) {
      if (allUniform && views[0].varying)
        for (int q : active) store(0, q);
      else
        store(0, p);
    }
    for (size_t i = 1; i < argc; ++i)
      if (args[i].writeable) store(i, p);
  }
  return Status::Ok();
}

}  // namespace shl::shadeop
