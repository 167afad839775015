// libFuzzer target for the texture readers that run without OpenImageIO
// (util/nativetexture.h): the binary PPM/PGM decoder and the TIFF reader
// (util/nativetiff.h: directories, tags, strips and tiles, deflate,
// predictor). Any crash, hang, leak or oversized allocation is a bug;
// declining a file or reporting an error is expected and fine.
#include <cmath>
#include <cstdint>
#include <string>

#include "util/nativetexture.h"
#include "util/nativetiff.h"

namespace {

// A decoded level must hold exactly what its size claims.
void CheckLevel(const shl::detail::NativeTextureLevel& level, int channels) {
  if (level.width <= 0 || level.height <= 0 || channels <= 0) __builtin_trap();
  if (level.texels.size() != size_t(level.width) * size_t(level.height) * size_t(channels)) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  int channels = 0;
  if (auto pnm = shl::detail::DecodePnm(bytes, "fuzz.ppm", channels); pnm && pnm->width > 0) {
    CheckLevel(*pnm, channels);  // (width 0: too large to hold, left to OpenImageIO)
    for (float v : pnm->texels)
      if (!(v >= 0 && std::isfinite(v))) __builtin_trap();  // integer samples scaled by 1/maxval
  }
  if (shl::detail::IsTiff(bytes)) {
    shl::detail::NativeTiff tiff;
    if (shl::detail::ReadNativeTiff(bytes, tiff)) {
      if (tiff.levels.empty() || tiff.levels[0].width * 1LL * tiff.levels[0].height > shl::detail::kMaxNativeTexels)
        __builtin_trap();
      for (const auto& level : tiff.levels) CheckLevel(level, tiff.channels);
    }
  }
  return 0;
}
