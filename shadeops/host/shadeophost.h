// The plugin host: finds shadeop plugins, resolves calls and runs them over
// a grid. This is the interface the shading-language VM uses; it knows
// nothing about the VM's internals (the VM describes its grid storage with
// GridArg) and nothing about the plugin ABIs leaks out of it.
//
// Typical use by the VM:
//   PluginHost host({"shaders", "/usr/lib/shlight/shaders"});
//   // at shader load, for each `plugin "name";` directive:
//   Expected<Plugin*> p = host.LoadPlugin("shadeop_sh", where);
//   // for each call of an unknown function:
//   Expected<Resolved> f = host.Resolve("shOcclusion", argTypes, plugins, where);
//   // per grid, with the VM's registers described by GridArg:
//   Status s = host.Call(*f, grid, args, where);   // args[0] = result
//
// Lookup order for a name: the plugins named by the shader (LoadPlugin, in
// order), then (Aqsis style) every *.so of the search path that exports
// <name>_shadeops. Within the candidates the best type match wins; at equal
// cost an iterator function beats a classic one and earlier plugins win.
//
// Calls: an iterator function is called once per grid with the run flags; a
// classic function once per active point, copying arguments in and the
// result plus every writeable argument back, or once in total when every
// argument is uniform (the result is then broadcast to the active points).
// Init functions run before a function's first call (once, thread safe);
// cleanup functions when the host is destroyed, before the plugins are
// unloaded. Plugin code never throws into the host: exceptions and non-zero
// return codes become a failed Status naming the shader position.
//
// Thread safety: LoadPlugin, Resolve and Call may be called concurrently.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "shadeops/host/prototype.h"
#include "util/error.h"

namespace shl::shadeop {

class Plugin;
struct Function;

// The static type of one call argument, as the compiler knows it.
struct ArgType {
  ValueType type = ValueType::Float;
  bool isArray = false;
  int arrayLength = 0;   // arrays: element count (0 = unknown at compile time)
  bool varying = true;
  bool writeable = false;
};

// One argument (or the result) of a grid call, laid out in the VM's storage.
// The value of grid point p, array element e, component c is at
//   data[p * pointStride + e * elementStride + c * componentStride]
// counted in floats (strings: in const char* slots). Uniform arguments use
// only p = 0. Strides left at -1 mean "contiguous": componentStride 1,
// elementStride = ComponentCount(type), pointStride = elements * that.
// Any other layout (say, structure-of-arrays registers) is gathered into a
// contiguous scratch copy for the plugin and scattered back if writeable.
struct GridArg {
  ValueType type = ValueType::Float;
  bool isArray = false;
  int arrayLength = 0;      // element count for arrays
  bool varying = true;
  bool writeable = false;
  void* data = nullptr;     // float* or const char** (strings)
  int pointStride = -1;
  int elementStride = -1;
  int componentStride = -1;
};

// The grid of one call. runFlags has gridSize entries (non-zero = active);
// nullptr means every point is active.
struct GridContext {
  int gridSize = 1;
  const uint8_t* runFlags = nullptr;
};

// A resolved call: the chosen function and its prototype. The VM converts
// its arguments to the prototype's parameter types (float -> triple,
// point/vector/normal between each other) before calling; cost tells how far
// the match was (0 = exact).
struct Resolved {
  const Function* function = nullptr;
  const Prototype* prototype = nullptr;
  Interface iface = Interface::Iterator;
  int cost = 0;
  // --- gather5: the plugin lists this prototype in its optional
  // `extern "C" const char* const shlAccumulatingShadeops[]` (null-ended):
  // each point's value of its one output argument becomes that value plus a
  // term of the other arguments alone (shadeop_sh's shProject), so a VM may
  // sum the terms of many calls made at once in their order instead of
  // calling once per gather sample.
  bool accumulates = false;
};

class PluginHost {
 public:
  explicit PluginHost(std::vector<std::string> searchPath = {});
  ~PluginHost();
  PluginHost(const PluginHost&) = delete;
  PluginHost& operator=(const PluginHost&) = delete;

  // Option "searchpath" "shader"; "&" in an entry is not expanded here.
  void SetSearchPath(std::vector<std::string> dirs);
  const std::vector<std::string>& SearchPath() const;

  // `plugin "name";` -- a bare name is looked up as name.so (then name) in
  // each search-path directory; a name with a '/' is tried as given (with
  // and without .so, relative names against the search path too) and, if
  // absent, by its base name on the search path (so shaders carrying another
  // studio's absolute plugin path still find ours). Loading twice returns
  // the same Plugin. Errors name `where` (the directive's position).
  Expected<Plugin*> LoadPlugin(std::string_view name, const SourceLocation& where = {});

  // Every function callable as slName: from `plugins` (the shader's plugin
  // directives), then from the *.so files of the search path.
  std::vector<Resolved> Candidates(std::string_view slName, std::span<Plugin* const> plugins);

  // The best overload for the argument types; resultType (if not Void)
  // prefers overloads returning that type. Errors list the candidates.
  Expected<Resolved> Resolve(std::string_view slName, std::span<const ArgType> args,
                             std::span<Plugin* const> plugins, const SourceLocation& where = {},
                             ValueType resultType = ValueType::Void);

  // Runs a resolved function over a grid. args[0] is the result (type Void
  // for void functions; then data may be null), args[1..] match the
  // prototype's parameters in type and array-ness. String outputs point at
  // storage valid until the next Call on the same thread; copy them.
  Status Call(const Resolved& f, const GridContext& grid, std::span<const GridArg> args,
              const SourceLocation& where = {});

  // Plugin name (file path) for messages.
  static const std::string& PluginPath(const Plugin& p);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Cost of passing an argument of type `arg` to a parameter `param`, or -1
// when it cannot be passed (exposed for the compiler and tests).
int MatchCost(const ParamType& param, const ArgType& arg);

}  // namespace shl::shadeop
