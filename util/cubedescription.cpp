// The cube-face environment's field of view as MakeCubeFaceEnvironment
// stores it in the file's description. Pure string work, compiled into both
// shl_imageio and the image module (util/imagemodule.h), which each need it.
#include <cstdio>
#include <cstdlib>

#include "util/maketexture.h"

namespace shl {

std::string CubeDescription(float fovDegrees) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "shl:cubefov=%.9g", fovDegrees);
  return buf;
}

float CubeFovFromDescription(const std::string& description) {
  const std::string key = "shl:cubefov=";
  size_t at = description.find(key);
  if (at == std::string::npos) return 0;
  float fov = std::strtof(description.c_str() + at + key.size(), nullptr);
  return fov >= 90 && fov < 180 ? fov : 0;
}

}  // namespace shl
