// Fuzz target for the .bkm reader: parse the image, then decode bricks both
// on demand (through lookups with a tiny cache) and all at once; then, with
// the map resident, compare the fast and reference lookup paths.
#include <cstddef>
#include <cstdint>
#include <cstring>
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

  // The same image resident: the fast lookup path must agree with the
  // reference path bit for bit, whatever the map holds.
  auto resident = BrickMap::OpenMemory(std::move(bytes), "fuzz.bkm", {.cacheMB = 64});
  if (!resident) return 0;
  std::vector<float> ref(info.stride);
  for (int i = 0; i < 64; ++i) {
    const DVec3 f(0.05 + 0.3 * (i % 4), 0.05 + 0.3 * (i / 4 % 4), 0.05 + 0.3 * (i / 16));
    const Vec3 p(info.origin + f * info.size);
    const Vec3 n = i % 3 == 0 ? Vec3(0) : Vec3(0.3f, -0.5f, 0.8f);
    const float radius = float(info.size * 0.002 * (i % 8 + 1));
    const bool lerp = i % 2 == 1;
    (*resident)->SetLookupPath(BrickMap::LookupPath::Fast);
    const bool a = (*resident)->Lookup(p, n, radius, lerp, out.data());
    (*resident)->SetLookupPath(BrickMap::LookupPath::Reference);
    const bool b = (*resident)->Lookup(p, n, radius, lerp, ref.data());
    if (a != b || std::memcmp(out.data(), ref.data(), sizeof(float) * out.size()) != 0) __builtin_trap();
  }
  return 0;
}
