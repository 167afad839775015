// Fuzz target for the renderer: any RIB bytes are parsed and rendered by
// reyes::Renderer and must render or fail cleanly (ASan/UBSan watch the
// geometry, hider and shading code). The frame is forced to 16x12 pixels
// and one thread, the renderer is sandboxed (it writes no file and runs no
// program) and bounded (PixelSamples at most 4 per axis, ShadingRate at
// least 0.5), so an input cannot make a frame take long; the front end
// opens no files and expands little.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "renderer/reyes/renderer.h"
#include "renderer/ri/frontend.h"
#include "renderer/ri/parser.h"
#include "tests/fuzz/quiet.h"
#include "util/parallel.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static shl::fuzz::QuietErrorHandler quiet;
  static shl::ThreadLimit oneThread(1);
  shl::ScopedErrorHandler scope(&quiet);
  shl::ri::FrontendOptions o;
  o.allowFiles = false;
  o.maxFileBytes = 1 << 20;
  o.maxExpandedValues = 100000;
  o.maxArchiveDepth = 8;
  o.maxBlockDepth = 200;
  shl::reyes::RendererConfig config;
  config.standardShaderPath = SHL_SOURCE_DIR "/shaders";
  config.xRes = 16, config.yRes = 12;
  config.sandboxed = true;
  config.maxPixelSamples = 4;
  config.minShadingRate = 0.5f;
  shl::reyes::Renderer renderer(config);
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  (void)shl::ri::ParseRibString(bytes, renderer, o, "fuzz.rib");
  return 0;
}
