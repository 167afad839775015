// A reader for the TIFF files textures usually are, for util/nativetexture.h:
// what MakeTexture / shtxmake / maketx write (tiled, MIP-mapped, one
// directory per level, float samples, deflate) and plain striped TIFFs
// (util/tiffwrite.h's), so such a texture is looked up without loading
// OpenImageIO. Anything else it declines (returns false) and OpenImageIO
// reads the file: other compressions, planar or tiled-by-plane layouts,
// sample types but 8/16-bit unsigned and 32-bit float, environment and
// shadow maps (Pixar's texture-format tag), or a malformed file (whose
// error OpenImageIO then reports).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "util/nativetexture.h"

namespace shl::detail {

struct NativeTiff {
  int channels = 0;
  std::vector<NativeTextureLevel> levels;        // every directory, finest first
  TextureWrap swrap = TextureWrap::Black, twrap = TextureWrap::Black;  // the file's "wrapmodes"
  int64_t blocks = 0;  // tiles or strips decoded
};

bool IsTiff(const std::string& head);

// Decodes bytes (a whole file) into out when it is a TIFF this reader
// takes, at most kMaxNativeTexels texels in its first level.
bool ReadNativeTiff(const std::string& bytes, NativeTiff& out);

}  // namespace shl::detail
