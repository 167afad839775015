// Internal to shadeops/host: the loaded-plugin records and the renderer-side
// implementations of the plugin API's context interfaces.
#pragma once

#include <cstdarg>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <utility>

#include "RslPlugin.h"
#include "shadeop.h"
#include "shadeops/host/shadeophost.h"

namespace shl::shadeop {

using ClassicEntry = int (*)(void* initdata, int argc, void** argv);
using ClassicInit = void* (*)(int ctx, void* texturectx);
using ClassicCleanup = void (*)(void* initdata);

// One callable overload of one plugin.
struct Function {
  Plugin* plugin = nullptr;
  Interface iface = Interface::Iterator;
  Prototype proto;
  std::string slName;
  // Iterator API.
  RslEntryFunc entry = nullptr;
  RslVoidFunc init = nullptr;
  RslVoidFunc cleanup = nullptr;
  // --- gather5: listed in the plugin's shlAccumulatingShadeops (shadeophost.h's
  // Resolved::accumulates).
  bool accumulates = false;
  // Classic API.
  ClassicEntry classic = nullptr;
  ClassicInit classicInit = nullptr;
  ClassicCleanup classicCleanup = nullptr;
  // Lazily initialised on first use, possibly from a const Resolved.
  mutable void* initData = nullptr;
  mutable std::once_flag initOnce;
  mutable bool initialized = false;  // written inside initOnce, read at cleanup
};

class HostMessages;

class Plugin {
 public:
  Plugin();
  ~Plugin();
  std::string path;
  // Messages without a shader position (init / cleanup), valid as long as
  // the plugin is loaded, so a plugin may keep the pointer.
  std::unique_ptr<HostMessages> messages;
  void* handle = nullptr;
  const RslFunctionTable* table = nullptr;
  std::vector<std::unique_ptr<Function>> iteratorFunctions;
  // Classic tables looked up by SL name (empty vector: the plugin has none).
  std::map<std::string, std::vector<std::unique_ptr<Function>>, std::less<>> classic;
};

// printf-style messages to the error handler, prefixed with the plugin and
// placed at the calling shader's position.
class HostMessages final : public RixMessages {
 public:
  HostMessages(const Plugin* plugin, const SourceLocation* where) : plugin_(plugin), where_(where) {}
  void Error(const char* format, ...) override;
  void Warning(const char* format, ...) override;
  void Info(const char* format, ...) override;
  void InfoAlways(const char* format, ...) override;

 private:
  void Emit(Severity s, const char* format, va_list args);
  const Plugin* plugin_;
  const SourceLocation* where_;
};

class HostStorage final : public RixStorage {
 public:
  ~HostStorage();
  void* Get(const char* key) override;
  void Set(const char* key, void* data, RixCleanupFunc cleanup = 0) override;
  void Clear(const char* key) override;
  void Lock() override { userLock_.lock(); }
  void Unlock() override { userLock_.unlock(); }
  void ClearAll(RixContext* ctx);

 private:
  std::mutex mutex_;
  std::recursive_mutex userLock_;
  std::map<std::string, std::pair<void*, RixCleanupFunc>, std::less<>> items_;
};

// Context handed to init / cleanup functions (no grid).
class HostRixContext : public RixContext {
 public:
  HostRixContext(PluginHost::Impl* host, const Plugin* plugin) : host_(host), plugin_(plugin) {}
  RixInterface* GetRixInterface(RixInterfaceId id) const override;

 private:
  PluginHost::Impl* host_;
  const Plugin* plugin_;
};

struct PluginHost::Impl {
  std::mutex mutex;  // guards everything below except the per-function init
  std::vector<std::string> searchPath;
  std::vector<std::unique_ptr<Plugin>> plugins;  // load order
  std::map<std::string, Plugin*> byPath;
  std::vector<Plugin*> scanned;  // every *.so of the search path
  bool scanDone = false;
  HostStorage storage;

  // Thread data (key: plugin) and local data (key: function), per thread.
  std::mutex dataMutex;
  std::map<std::pair<std::thread::id, const void*>, std::pair<void*, RixCleanupFunc>> threadData;

  ~Impl();
  Expected<Plugin*> Open(const std::string& path);  // mutex held
  const std::vector<std::unique_ptr<Function>>& ClassicTable(Plugin* p, std::string_view slName);
  void EnsureInit(const Function& f);
  void* GetData(const void* key) const;
  void SetData(const void* key, void* data, RixCleanupFunc cleanup, RixContext* ctx);
};

}  // namespace shl::shadeop
