// Textures that shl_imageio reads and filters itself, without loading the
// image module: binary PPM and PGM files (P6, P5; 8 or 16 bits) and the
// TIFFs util/nativetiff.h reads (MakeTexture's tiled MIP-mapped files,
// plain striped ones), of at most kMaxNativeTexels texels. Loading OpenImageIO costs ~0.4 s of CPU per
// process (the dynamic linker resolving its ~260 libraries), more than a
// whole small textured frame; a renderer reading a PPM checker should not
// pay it. TextureFile::Open (util/imagemodule.cpp) asks here first and
// falls back to OpenImageIO for every other file.
//
// The image is held as float with the file's MIP levels, or a pyramid
// built in memory (2x2 box averages down to 1x1) for a one-level file, and
// looked up with the same conventions as
// OpenImageIO's TextureSystem (util/texture.h): texel centres at
// ((x+0.5)/w, (y+0.5)/h), the file's default wrap black, an anisotropic
// footprint sampled along its major axis (up to 32 probes) at the level its
// minor axis selects, levels blended unless opt.lerp is off, and "smart"
// interpolation: a uniform cubic B-spline when magnifying, bilinear
// otherwise.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/texture.h"
#include "util/texturestats.h"

namespace shl::detail {

// Larger images go to OpenImageIO's tile cache, whose memory is bounded
// (a native texture is held whole: at most 4 float channels of 2048x2048
// and its levels, 85 MB).
constexpr long long kMaxNativeTexels = 2048LL * 2048;

struct NativeTextureLevel {
  int width = 0, height = 0;
  std::vector<float> texels;  // width*height*channels, top row first
};

class NativeTexture {
 public:
  int channels = 0;
  std::vector<NativeTextureLevel> levels;  // levels[0] the image itself
  // What TextureWrap::Default means: the file's wrap modes (a texture made
  // by MakeTexture stores them), black for a file that names none.
  TextureWrap swrap = TextureWrap::Black, twrap = TextureWrap::Black;

  // Lookup of nchannels channels from opt.firstChannel, as
  // TextureFile::Lookup promises (fill for missing channels, a grey map
  // replicated).
  void Lookup(const TextureLookupOptions& opt, float s, float t, float dsdx, float dtdx, float dsdy, float dtdy,
              int nchannels, float* result) const;
};

// The decoded image of path when it is a file read natively (kept for the
// life of the process, like OpenImageIO's handles), nullptr when it is not
// (another format, or too large: OpenImageIO's business), an error naming
// the file when it is a PPM/PGM that cannot be read.
Expected<const NativeTexture*> OpenNativeTexture(const std::string& path);

// What the native textures read so far: files, tiles or strips decoded,
// pixel bytes decoded, texel memory held, seconds reading and decoding.
TextureCacheStats NativeTextureStatistics();

// Drops what was read of path (or of every file) so the next open reads the
// file again; textures already handed out stay valid.
void ForgetNativeTexture(const std::string& path);
void ForgetAllNativeTextures();

// Decodes a binary PPM/PGM held in memory (exposed for tests); channels 3
// or 1, values divided by the file's maxval.
Expected<NativeTextureLevel> DecodePnm(const std::string& bytes, const std::string& name, int& channels);

}  // namespace shl::detail
