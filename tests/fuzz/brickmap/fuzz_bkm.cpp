// Fuzz target for the .bkm reader: parse the image, then decode bricks both
// on demand (through lookups with a tiny cache) and all at once.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "brickmap/brickmap.h"
#include "tests/fuzz/quiet.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace shl;
  static shl::fuzz::QuietErrorHandler quiet;
  ScopedErrorHandler scope(&quiet);
  std::vector<uint8_t> bytes(data, data + size);
  auto map = BrickMap::OpenMemory(bytes, "fuzz.bkm", {.cacheMB = 0.001});
  if (!map) return 0;
  const BrickMapInfo& info = (*map)->Info();
  std::vector<float> out(info.stride);
  for (int i = 0; i < 27; ++i) {
    const DVec3 f(0.1 + 0.4 * (i % 3), 0.1 + 0.4 * (i / 3 % 3), 0.1 + 0.4 * (i / 9));
    const Vec3 p(info.origin + f * info.size);
    (*map)->Lookup(p, Vec3(0, 0, 1), 0.f, false, out.data());
    (*map)->Lookup(p, Vec3(0), float(info.size * 0.01 * (i + 1)), true, out.data());
    BrickMap::VoxelHit hit;
    (*map)->FindVoxel(DVec3(p), info.levels - 1, hit, out.data());
  }
  (void)(*map)->Verify();
  return 0;
}
