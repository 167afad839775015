#include "renderer/reyes/dynamicload.h"

#include <dlfcn.h>

#include <filesystem>

namespace shl::reyes {

std::string FindProceduralDso(std::string_view name, const std::vector<std::string>& dirs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string n(name);
  for (const std::string& file : {n, n + ".so"}) {
    const fs::path p(file);
    if (p.is_absolute()) {
      if (fs::is_regular_file(p, ec)) return p.string();
      continue;
    }
    for (const std::string& dir : dirs) {
      const fs::path q = (dir.empty() ? fs::path(".") : fs::path(dir)) / p;
      if (fs::is_regular_file(q, ec)) return fs::absolute(q, ec).string();
    }
  }
  return {};
}

Expected<ProceduralDso> LoadProceduralDso(const std::string& path) {
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = ::dlerror();
    return MakeError(why ? why : "cannot be loaded");
  }
  ProceduralDso dso;
  dso.library = std::shared_ptr<void>(handle, [](void* h) { ::dlclose(h); });
  void* convert = ::dlsym(handle, "ConvertParameters");
  void* subdivide = ::dlsym(handle, "Subdivide");
  void* free = ::dlsym(handle, "Free");
  for (auto [symbol, entry] : {std::pair{convert, "ConvertParameters"}, {subdivide, "Subdivide"}, {free, "Free"}})
    if (!symbol) return MakeError(std::string("has no ") + entry + " entry point");
  dso.convertParameters = reinterpret_cast<RtPointer (*)(RtString)>(convert);
  dso.subdivide = reinterpret_cast<RtProcSubdivFunc>(subdivide);
  dso.free = reinterpret_cast<RtProcFreeFunc>(free);
  return dso;
}

}  // namespace shl::reyes
