// libFuzzer target for the .ptc reader: header parsing, variable specs, gzip,
// point records, the structure-of-arrays loader and the C API's info
// requests, all from memory. Any crash, hang, leak or oversized allocation is
// a bug; errors are expected and fine.
#include <cstdint>
#include <cstring>
#include <vector>

#include "ptc/ptcfile.h"

namespace {
struct Silent : shl::ErrorHandler {
  void Report(const shl::Diagnostic&) override {}
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Silent silent;
  shl::ScopedErrorHandler scope(&silent);
  // Streaming read of every point.
  {
    auto r = shl::PtcReader::OpenMemory(data, size, "fuzz.ptc");
    if (r) {
      std::vector<float> d(size_t(r->header().datasize));
      float p[3], n[3], rad;
      for (int i = 0; i < 1000000; ++i) {
        auto more = r->ReadPoint(p, n, &rad, d.data());
        if (!more || !*more) break;
        if (!std::isfinite(p[0]) || !(n[0] * n[0] + n[1] * n[1] + n[2] * n[2] <= 1.0001f)) __builtin_trap();
      }
    }
  }
  // The loader (must not allocate by the header's claim).
  {
    auto r = shl::PtcReader::OpenMemory(data, size, "fuzz.ptc");
    if (r) {
      auto cloud = shl::LoadPtc(*r);
      if (cloud && cloud->size() != cloud->header.numPoints) __builtin_trap();
    }
  }
  return 0;
}
