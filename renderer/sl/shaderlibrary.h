// Loading shaders by name the way a RenderMan renderer does: a search path
// (Option "searchpath" "shader" ["dir:dir:&"]), compiled .slx files beside
// their .sl sources, recompiled when the source is newer, and an in-memory
// cache keyed by file path and modification time.
//
//   sl::ShaderLibrary lib;
//   lib.SetSearchPath("shaders:&");              // "&" = the previous path
//   auto prog = lib.Load("plastic");             // Expected<shared_ptr<const Program>>
//   sl::Shader sh(*prog);
//
// Thread safe: grids of different objects may load shaders concurrently.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "renderer/sl/compiler.h"
#include "renderer/sl/program.h"
#include "util/error.h"

namespace shl::sl {

class ShaderLibrary {
 public:
  // defaultPath is what "@" means in a search path (the standard shaders);
  // it is also the initial search path.
  explicit ShaderLibrary(std::string defaultPath = ".");

  // RenderMan search-path syntax: directories separated by ':', "&" is the
  // current path, "@" the default path. Empty entries are dropped.
  void SetSearchPath(const std::string& path);
  const std::vector<std::string>& SearchPath() const { return dirs_; }
  // The path as a ':'-joined string (for messages).
  std::string SearchPathString() const;

  // Options for compiling .sl sources (include directories, defines). The
  // source's own directory is always searched for #include first.
  void SetCompileOptions(const CompileOptions& options) { compile_ = options; }
  // Whether compiled sources are written back as .slx beside the .sl (a
  // read-only shader directory only costs a recompile per process).
  void SetWriteSlx(bool write) { writeSlx_ = write; }

  // Finds `name` (a shader name, "name.sl", "name.slx", or a path with a '/',
  // taken as given) in the first search-path directory that has name.slx or
  // name.sl. A .sl newer than its .slx (or with no .slx, or with one that no
  // longer loads) is compiled; the result is cached until either file
  // changes. Errors: "shader 'x' not found in search path 'a:b'", or the
  // first compile error as file:line:col.
  Expected<std::shared_ptr<const Program>> Load(const std::string& name);

  // Shaders compiled (not loaded from .slx or the cache) since construction.
  int Compiles() const { return compiles_; }
  void ClearCache();

 private:
  struct Entry {
    std::shared_ptr<const Program> program;
    int64_t slMtime = -1, slxMtime = -1;
  };
  Expected<std::shared_ptr<const Program>> LoadFrom(const std::string& dir, const std::string& base,
                                                   bool& found);

  std::string defaultPath_;
  std::vector<std::string> dirs_;
  CompileOptions compile_;
  bool writeSlx_ = true;
  mutable std::mutex mutex_;
  std::map<std::string, Entry> cache_;  // by the .sl/.slx path stem
  int compiles_ = 0;
};

}  // namespace shl::sl
