// Plugin discovery, loading, prototype tables, overload resolution and the
// lifecycle (init / cleanup / unload). Calls are in call.cpp.
#include <dlfcn.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "shadeops/host/hostimpl.h"

namespace shl::shadeop {
namespace fs = std::filesystem;

namespace {

// Bounds on tables read from a foreign library, so a table missing its
// terminator cannot make the host walk through memory forever.
constexpr int kMaxTableEntries = 4096;

bool IsFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string JoinPath(const std::vector<std::string>& dirs) {
  std::string s;
  for (const std::string& d : dirs) s += (s.empty() ? "" : ":") + d;
  return s.empty() ? "(empty)" : s;
}

bool IsTriple(ValueType t) {
  return t == ValueType::Point || t == ValueType::Vector || t == ValueType::Normal;
}

}  // namespace

// ---------------------------------------------------------------- messages

void HostMessages::Emit(Severity s, const char* format, va_list args) {
  char buf[1024];
  std::vsnprintf(buf, sizeof buf, format ? format : "", args);
  std::string msg = "plugin " + fs::path(plugin_->path).filename().string() + ": " + buf;
  while (!msg.empty() && msg.back() == '\n') msg.pop_back();
  Report(s, *where_, std::move(msg));
}
#define SHL_EMIT(sev)             \
  va_list args;                   \
  va_start(args, format);         \
  Emit(sev, format, args);        \
  va_end(args)
void HostMessages::Error(const char* format, ...) { SHL_EMIT(Severity::Error); }
void HostMessages::Warning(const char* format, ...) { SHL_EMIT(Severity::Warning); }
void HostMessages::Info(const char* format, ...) { SHL_EMIT(Severity::Info); }
void HostMessages::InfoAlways(const char* format, ...) { SHL_EMIT(Severity::Info); }
#undef SHL_EMIT

// ----------------------------------------------------------------- storage

HostStorage::~HostStorage() { ClearAll(nullptr); }

void* HostStorage::Get(const char* key) {
  std::lock_guard lock(mutex_);
  auto it = items_.find(std::string_view(key ? key : ""));
  return it == items_.end() ? nullptr : it->second.first;
}

void HostStorage::Set(const char* key, void* data, RixCleanupFunc cleanup) {
  std::pair<void*, RixCleanupFunc> old{nullptr, nullptr};
  {
    std::lock_guard lock(mutex_);
    auto& slot = items_[key ? key : ""];
    old = slot;
    slot = {data, cleanup};
  }
  if (old.second && old.first != data) old.second(nullptr, old.first);
}

void HostStorage::Clear(const char* key) {
  std::pair<void*, RixCleanupFunc> old{nullptr, nullptr};
  {
    std::lock_guard lock(mutex_);
    auto it = items_.find(std::string_view(key ? key : ""));
    if (it == items_.end()) return;
    old = it->second;
    items_.erase(it);
  }
  if (old.second) old.second(nullptr, old.first);
}

void HostStorage::ClearAll(RixContext* ctx) {
  std::map<std::string, std::pair<void*, RixCleanupFunc>, std::less<>> items;
  {
    std::lock_guard lock(mutex_);
    items.swap(items_);
  }
  for (auto& [key, item] : items)
    if (item.second) item.second(ctx, item.first);
}

namespace {
const SourceLocation kNowhere;
}
Plugin::Plugin() : messages(std::make_unique<HostMessages>(this, &kNowhere)) {}
Plugin::~Plugin() = default;

RixInterface* HostRixContext::GetRixInterface(RixInterfaceId id) const {
  if (id == k_RixMessages) return plugin_ ? plugin_->messages.get() : nullptr;
  if (id == k_RixStorage) return &host_->storage;
  return nullptr;
}

// -------------------------------------------------------------- thread data

void* PluginHost::Impl::GetData(const void* key) const {
  auto* self = const_cast<Impl*>(this);
  std::lock_guard lock(self->dataMutex);
  auto it = threadData.find({std::this_thread::get_id(), key});
  return it == threadData.end() ? nullptr : it->second.first;
}

void PluginHost::Impl::SetData(const void* key, void* data, RixCleanupFunc cleanup, RixContext* ctx) {
  std::pair<void*, RixCleanupFunc> old{nullptr, nullptr};
  {
    std::lock_guard lock(dataMutex);
    auto& slot = threadData[{std::this_thread::get_id(), key}];
    old = slot;
    slot = {data, cleanup};
  }
  if (old.second && old.first != data) old.second(ctx, old.first);
}

// -------------------------------------------------------------- lifecycle

PluginHost::PluginHost(std::vector<std::string> searchPath) : impl_(std::make_unique<Impl>()) {
  impl_->searchPath = std::move(searchPath);
}

PluginHost::~PluginHost() = default;

PluginHost::Impl::~Impl() {
  // Per-function cleanup, then data the plugins stored, then table cleanup,
  // and only then unload: cleanup code lives in the libraries.
  for (auto it = plugins.rbegin(); it != plugins.rend(); ++it) {
    Plugin& p = **it;
    HostRixContext ctx(this, &p);
    auto cleanupFn = [&](const Function& f) {
      if (!f.initialized) return;
      if (f.iface == Interface::Iterator && f.cleanup) f.cleanup(&ctx);
      if (f.iface == Interface::Classic && f.classicCleanup) f.classicCleanup(f.initData);
    };
    for (auto& f : p.iteratorFunctions) cleanupFn(*f);
    for (auto& [name, table] : p.classic)
      for (auto& f : table) cleanupFn(*f);
  }
  for (auto& [key, item] : threadData)
    if (item.second) {
      HostRixContext ctx(this, plugins.empty() ? nullptr : plugins.front().get());
      item.second(&ctx, item.first);
    }
  threadData.clear();
  storage.ClearAll(nullptr);
  for (auto it = plugins.rbegin(); it != plugins.rend(); ++it) {
    Plugin& p = **it;
    if (p.table && p.table->m_cleanup) {
      HostRixContext ctx(this, &p);
      p.table->m_cleanup(&ctx);
    }
    if (p.handle) dlclose(p.handle);
  }
}

void PluginHost::SetSearchPath(std::vector<std::string> dirs) {
  std::lock_guard lock(impl_->mutex);
  impl_->searchPath = std::move(dirs);
  impl_->scanDone = false;
  impl_->scanned.clear();
}

const std::vector<std::string>& PluginHost::SearchPath() const { return impl_->searchPath; }

const std::string& PluginHost::PluginPath(const Plugin& p) { return p.path; }

Expected<Plugin*> PluginHost::Impl::Open(const std::string& file) {
  std::error_code ec;
  fs::path canonical = fs::weakly_canonical(file, ec);
  std::string key = ec ? file : canonical.string();
  if (auto it = byPath.find(key); it != byPath.end()) return it->second;

  dlerror();
  void* handle = dlopen(key.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* raw = dlerror();
    std::string why = raw ? raw : "";
    if (why.rfind(key + ": ", 0) == 0) why.erase(0, key.size() + 2);  // dlerror repeats the path
    return Error{key + ": cannot load plugin: " + (why.empty() ? "dlopen failed" : why)};
  }
  auto plugin = std::make_unique<Plugin>();
  plugin->path = key;
  plugin->handle = handle;

  if (auto* table = static_cast<const RslFunctionTable*>(dlsym(handle, "RslPublicFunctions"))) {
    if (table->m_magic != RSL_PLUGIN_MAGIC || table->m_version != RSL_PLUGIN_VERSION) {
      Warning({key}, "RslPublicFunctions was not built against shlight's RslPlugin.h (version " +
                         std::to_string(RSL_PLUGIN_VERSION) + "); its functions are ignored");
    } else {
      plugin->table = table;
      const RslFunction* fns = table->m_functions;
      for (int i = 0; fns && i < kMaxTableEntries && fns[i].prototype; ++i) {
        Expected<Prototype> proto = ParsePrototype(fns[i].prototype, Interface::Iterator);
        if (!proto) {
          Warning({key}, "RslPublicFunctions entry " + std::to_string(i) + ": " + proto.message());
          continue;
        }
        if (!fns[i].entry) {
          Warning({key}, "RslPublicFunctions entry " + std::to_string(i) + " (" +
                             fns[i].prototype + ") has no entry function");
          continue;
        }
        auto f = std::make_unique<Function>();
        f->plugin = plugin.get();
        f->iface = Interface::Iterator;
        f->slName = proto->name;
        f->proto = std::move(*proto);
        f->entry = fns[i].entry;
        f->init = fns[i].init;
        f->cleanup = fns[i].cleanup;
        // --- gather5: shlight's optional list of accumulating prototypes.
        if (auto* acc = static_cast<const char* const*>(dlsym(handle, "shlAccumulatingShadeops")))
          for (int k = 0; k < kMaxTableEntries && acc[k]; ++k)
            if (std::string(acc[k]) == fns[i].prototype) f->accumulates = true;
        plugin->iteratorFunctions.push_back(std::move(f));
      }
    }
  }
  Plugin* p = plugin.get();
  plugins.push_back(std::move(plugin));
  byPath[key] = p;
  if (p->table && p->table->m_init) {
    HostRixContext ctx(this, p);
    p->table->m_init(&ctx);
  }
  return p;
}

Expected<Plugin*> PluginHost::LoadPlugin(std::string_view nameView, const SourceLocation& where) {
  std::lock_guard lock(impl_->mutex);
  const std::string name(nameView);
  if (name.empty()) return MakeError(where, "plugin name is empty");
  std::vector<fs::path> tries;
  auto addWithSuffix = [&](const fs::path& p) {
    if (p.extension() != ".so") tries.push_back(p.string() + ".so");
    tries.push_back(p);
  };
  const bool hasDir = name.find('/') != std::string::npos;
  if (hasDir) addWithSuffix(name);
  if (!fs::path(name).is_absolute())
    for (const std::string& dir : impl_->searchPath) addWithSuffix(fs::path(dir) / name);
  if (hasDir)  // another site's absolute path: fall back to the base name
    for (const std::string& dir : impl_->searchPath)
      addWithSuffix(fs::path(dir) / fs::path(name).filename());
  if (!hasDir && impl_->searchPath.empty()) addWithSuffix(name);

  for (const fs::path& p : tries) {
    if (!IsFile(p)) continue;
    Expected<Plugin*> plugin = impl_->Open(p.string());
    if (!plugin) return MakeError(where, plugin.message());
    return plugin;
  }
  return MakeError(where, "plugin \"" + name + "\" not found (shader search path: " +
                              JoinPath(impl_->searchPath) + ")");
}

const std::vector<std::unique_ptr<Function>>& PluginHost::Impl::ClassicTable(Plugin* p,
                                                                           std::string_view slName) {
  if (auto it = p->classic.find(slName); it != p->classic.end()) return it->second;
  auto& table = p->classic[std::string(slName)];
  const std::string symbol = std::string(slName) + "_shadeops";
  auto* specs = static_cast<const SHADEOP_SPEC*>(dlsym(p->handle, symbol.c_str()));
  if (!specs) return table;
  auto lookup = [&](const char* sym) -> void* {
    if (!sym || !*sym) return nullptr;
    void* addr = dlsym(p->handle, sym);
    if (!addr) Warning({p->path}, symbol + ": symbol '" + sym + "' not found; ignored");
    return addr;
  };
  for (int i = 0; i < kMaxTableEntries && specs[i].definition && specs[i].definition[0]; ++i) {
    const std::string where = symbol + "[" + std::to_string(i) + "]";
    Expected<Prototype> proto = ParsePrototype(specs[i].definition, Interface::Classic);
    if (!proto) {
      Warning({p->path}, where + ": " + proto.message());
      continue;
    }
    void* entry = dlsym(p->handle, proto->name.c_str());
    if (!entry) {
      Warning({p->path}, where + ": function '" + proto->name + "' not found; entry ignored");
      continue;
    }
    auto f = std::make_unique<Function>();
    f->plugin = p;
    f->iface = Interface::Classic;
    f->slName = std::string(slName);
    f->proto = std::move(*proto);
    f->classic = reinterpret_cast<ClassicEntry>(entry);
    f->classicInit = reinterpret_cast<ClassicInit>(lookup(specs[i].init));
    f->classicCleanup = reinterpret_cast<ClassicCleanup>(lookup(specs[i].shutdown));
    table.push_back(std::move(f));
  }
  return table;
}

void PluginHost::Impl::EnsureInit(const Function& f) {
  std::call_once(f.initOnce, [&] {
    if (f.iface == Interface::Iterator && f.init) {
      HostRixContext ctx(this, f.plugin);
      f.init(&ctx);
    }
    if (f.iface == Interface::Classic && f.classicInit) f.initData = f.classicInit(0, nullptr);
    f.initialized = true;
  });
}

// ------------------------------------------------------------- resolution

std::vector<Resolved> PluginHost::Candidates(std::string_view slName,
                                             std::span<Plugin* const> plugins) {
  std::lock_guard lock(impl_->mutex);
  if (!impl_->scanDone) {
    // Aqsis style: every shared object of the shader search path may carry
    // classic tables. Sorted, so the order (and the winner of a tie) does
    // not depend on the directory listing.
    impl_->scanDone = true;
    for (const std::string& dir : impl_->searchPath) {
      std::vector<fs::path> files;
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.path().extension() == ".so" && IsFile(e.path())) files.push_back(e.path());
      std::sort(files.begin(), files.end());
      for (const fs::path& f : files) {
        Expected<Plugin*> p = impl_->Open(f.string());
        if (!p) {
          Warning({}, p.message());
          continue;
        }
        if (std::find(impl_->scanned.begin(), impl_->scanned.end(), *p) == impl_->scanned.end())
          impl_->scanned.push_back(*p);
      }
    }
  }
  std::vector<Plugin*> order(plugins.begin(), plugins.end());
  for (Plugin* p : impl_->scanned)
    if (std::find(order.begin(), order.end(), p) == order.end()) order.push_back(p);

  std::vector<Resolved> out;
  auto add = [&](const Function& f) {
    out.push_back({&f, &f.proto, f.iface, 0});
  };
  for (size_t i = 0; i < order.size(); ++i) {
    Plugin* p = order[i];
    // Iterator functions are offered only by plugins the shader names.
    if (i < plugins.size())
      for (const auto& f : p->iteratorFunctions)
        if (f->slName == slName) add(*f);
    for (const auto& f : impl_->ClassicTable(p, slName)) add(*f);
  }
  return out;
}

int MatchCost(const ParamType& param, const ArgType& arg) {
  if (param.isArray != arg.isArray) return -1;
  if (param.isArray && param.arrayLength > 0 && arg.arrayLength > 0 &&
      param.arrayLength != arg.arrayLength)
    return -1;
  if (param.detail == Detail::Uniform && arg.varying) return -1;
  if (param.isOutput && !arg.writeable) return -1;
  if (param.type == arg.type) return 0;
  if (IsTriple(param.type) && IsTriple(arg.type)) return 1;
  // Promotions the VM performs before the call; never into outputs/arrays.
  if (param.isOutput || param.isArray || arg.type != ValueType::Float) return -1;
  if (IsTriple(param.type) || param.type == ValueType::Color) return 2;
  if (param.type == ValueType::Matrix) return 3;
  return -1;
}

Expected<Resolved> PluginHost::Resolve(std::string_view slName, std::span<const ArgType> args,
                                       std::span<Plugin* const> plugins, const SourceLocation& where,
                                       ValueType resultType) {
  std::vector<Resolved> candidates = Candidates(slName, plugins);
  const Resolved* best = nullptr;
  int bestCost = 0;
  for (const Resolved& c : candidates) {
    if (c.prototype->params.size() != args.size()) continue;
    int cost = 0;
    for (size_t i = 0; i < args.size() && cost >= 0; ++i) {
      int k = MatchCost(c.prototype->params[i], args[i]);
      cost = k < 0 ? -1 : cost + k;
    }
    if (cost < 0) continue;
    if (resultType != ValueType::Void && c.prototype->result.type != resultType) cost += 10;
    // Iterator functions win ties (one call per grid instead of per point).
    const int rank = 2 * cost + (c.iface == Interface::Classic ? 1 : 0);
    if (!best || rank < bestCost) {
      best = &c;
      bestCost = rank;
    }
  }
  if (!best) {
    std::string sig = std::string(slName) + "(";
    for (size_t i = 0; i < args.size(); ++i) {
      ParamType t;
      t.type = args[i].type;
      t.isArray = args[i].isArray;
      t.arrayLength = args[i].arrayLength;
      t.detail = args[i].varying ? Detail::Varying : Detail::Uniform;
      sig += (i ? ", " : "") + t.ToString();
    }
    sig += ")";
    if (candidates.empty())
      return MakeError(where, "no shadeop named '" + std::string(slName) + "' in the loaded plugins or on the shader search path");
    std::string msg = "no overload of '" + std::string(slName) + "' matches " + sig + "; candidates:";
    for (const Resolved& c : candidates) msg += " \"" + c.prototype->ToString() + "\"";
    return MakeError(where, msg);
  }
  Resolved r = *best;
  r.cost = bestCost / 2;
  r.accumulates = r.function && r.function->accumulates;
  impl_->EnsureInit(*r.function);
  return r;
}

}  // namespace shl::shadeop
