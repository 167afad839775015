// OpenEXR files written through the OpenEXR library directly, not through
// OpenImageIO. OpenEXR (with Imath, Iex and IlmThread) lives in a small
// module of its own, libshl_exr_module.so, loaded the first time an .exr is
// written (util/nativeimagewrite.cpp), so start-up pays nothing for it and
// an EXR display costs milliseconds instead of OpenImageIO's ~0.5 s.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/imageio.h"

namespace shl {

#define SHL_EXR_MODULE_ENTRY "shl_exr_module_v1"

struct ExrModule {
  size_t size = sizeof(ExrModule);  // checked by the loader
  // Writes image to path (a staging file: the caller renames it) as a
  // scanline EXR, zip-compressed, its channels named names (one per image
  // channel), all half or all float.
  Status (*writeExr)(const std::string& path, const Image& image, const std::vector<std::string>& names,
                     bool half) = nullptr;
};

// The entry point's type: extern "C" const ExrModule* shl_exr_module_v1().
using ExrModuleEntry = const ExrModule* (*)();

}  // namespace shl
