// Helpers shared by the shadeops tests: GridArg construction, a recording
// error handler, and access to the test plugins' counters.
#pragma once

#include <dlfcn.h>

#include <string>
#include <vector>

#include "shadeops/host/shadeophost.h"
#include "util/error.h"

namespace shl::shadeop::test {

inline std::string PluginDir() { return SHL_TEST_PLUGIN_DIR; }

class RecordingHandler : public ErrorHandler {
 public:
  void Report(const Diagnostic& d) override { messages.push_back(d.ToString()); }
  std::vector<std::string> messages;
};

inline GridArg Arg(ValueType t, void* data, bool varying, bool writeable = false, int arrayLength = 0) {
  GridArg a;
  a.type = t;
  a.data = data;
  a.varying = varying;
  a.writeable = writeable;
  a.isArray = arrayLength > 0;
  a.arrayLength = arrayLength;
  return a;
}

inline ArgType Type(ValueType t, bool varying = true, int arrayLength = 0, bool writeable = false) {
  ArgType a;
  a.type = t;
  a.varying = varying;
  a.isArray = arrayLength > 0;
  a.arrayLength = arrayLength;
  a.writeable = writeable;
  return a;
}

// Keeps a plugin loaded (so its counters survive the host) and reads them.
class PluginCounters {
 public:
  explicit PluginCounters(const std::string& file)
      : handle_(dlopen((PluginDir() + "/" + file).c_str(), RTLD_NOW | RTLD_LOCAL)) {}
  ~PluginCounters() {
    if (handle_) dlclose(handle_);
  }
  int& operator[](const char* name) {
    static int none = -1;
    void* p = handle_ ? dlsym(handle_, name) : nullptr;
    return p ? *static_cast<int*>(p) : none;
  }
  bool ok() const { return handle_ != nullptr; }

 private:
  void* handle_;
};

}  // namespace shl::shadeop::test
