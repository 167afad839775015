#include "util/moduleload.h"

#include <dlfcn.h>
#include <link.h>
#include <limits.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>

#ifndef SHL_BUILD_DIR
#error "SHL_BUILD_DIR, SHL_BUILD_MODULE_DIR, SHL_INSTALL_MODULE_DIR, SHL_MODULE_DIR_FROM_BINDIR must be defined (util/CMakeLists.txt)"
#endif

namespace shl {
namespace {

namespace fs = std::filesystem;

// The file of the binary this code is linked into (tool, test, the shadeop
// DSO, a program of a user of the library): the main program's link map has
// no name, so it is /proc/self/exe.
std::string ThisBinary() {
  Dl_info info{};
  link_map* map = nullptr;
  if (dladdr1(reinterpret_cast<void*>(&ThisBinary), &info, reinterpret_cast<void**>(&map), RTLD_DL_LINKMAP) &&
      map && map->l_name && map->l_name[0])
    return map->l_name;
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, size_t(n)) : std::string();
}

bool Inside(const fs::path& file, const fs::path& dir) {
  std::error_code ec;
  const fs::path f = fs::weakly_canonical(file, ec), d = fs::weakly_canonical(dir, ec);
  auto fi = f.begin();
  for (auto di = d.begin(); di != d.end(); ++di, ++fi)
    if (fi == f.end() || *fi != *di) return false;
  return true;
}

}  // namespace

std::vector<std::string> ModuleCandidates(const std::string& name, const char* envVar) {
  if (const char* env = std::getenv(envVar); env && *env) return {env};
  const fs::path binary = ThisBinary();
  // A build-tree binary must never load an installed module of another build.
  if (!binary.empty() && Inside(binary, SHL_BUILD_DIR)) return {(fs::path(SHL_BUILD_MODULE_DIR) / name).string()};
  std::vector<std::string> paths;
  if (!binary.empty()) {
    const fs::path dir = binary.parent_path();
    paths.push_back((dir / name).string());
    paths.push_back((dir / SHL_MODULE_DIR_FROM_BINDIR / name).lexically_normal().string());
  }
  paths.push_back((fs::path(SHL_INSTALL_MODULE_DIR) / name).string());
  return paths;
}

}  // namespace shl
