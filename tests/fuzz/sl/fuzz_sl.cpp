// Fuzz target for the shading-language front end: preprocess, parse, check
// and generate code for arbitrary text; compiled shaders must survive a .slx
// round trip and a short run on a small grid.
#include <cstddef>
#include <cstdint>
#include <string>

#include "renderer/sl/bake3d.h"
#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"
#include "tests/fuzz/quiet.h"
#include "util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 64 * 1024) return 0;
  static shl::fuzz::QuietErrorHandler quiet;
  shl::ScopedErrorHandler scoped(&quiet);  // printf() in shaders reports through the handler
  std::string text(reinterpret_cast<const char*>(data), size);
  shl::sl::CompileOptions opt;
  opt.maxIncludeDepth = 0;  // never read files named by the input
  opt.readPlugins = false;  // nor open plugins they name
  shl::sl::CompileOutput out = shl::sl::CompileString("fuzz.sl", text, opt);
  for (const shl::sl::Program& p : out.shaders) {
    std::string slx = shl::sl::WriteSlx(p);
    auto back = shl::sl::ReadSlx(slx, "fuzz.slx");
    if (!back || shl::sl::WriteSlx(*back) != slx) __builtin_trap();  // the writer and reader disagree
    shl::sl::Shader sh(std::make_shared<shl::sl::Program>(p));
    sh.SetStepLimit(20000);
    sh.SetGrid(4, 2, 2);
    (void)sh.Run();
    shl::sl::BakeRegistry::Global().Discard();  // bake3d() points are never flushed here
  }
  return 0;
}
