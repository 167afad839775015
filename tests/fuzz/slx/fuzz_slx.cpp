// Fuzz target for the .slx reader and the VM: damaged compiled shaders must
// be rejected by the validator or run without crashing.
#include <cstddef>
#include <cstdint>
#include <string>

#include "renderer/sl/bake3d.h"
#include "renderer/sl/program.h"
#include "renderer/sl/vm.h"
#include "tests/fuzz/quiet.h"
#include "util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 256 * 1024) return 0;
  static shl::fuzz::QuietErrorHandler quiet;
  shl::ScopedErrorHandler scoped(&quiet);
  auto p = shl::sl::ReadSlx(std::string(reinterpret_cast<const char*>(data), size), "fuzz.slx");
  if (!p) return 0;
  shl::sl::Shader sh(std::make_shared<shl::sl::Program>(*p));
  sh.SetStepLimit(20000);
  sh.SetGrid(3);
  (void)sh.Run();
  shl::sl::BakeRegistry::Global().Discard();  // bake3d() points are never flushed here
  return 0;
}
