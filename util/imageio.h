// The image I/O boundary: the only code that includes OpenImageIO. Images are
// linear float RGB(A)/any-channel rasters, row 0 at the top.
#pragma once

#include <string>
#include <vector>

#include "util/error.h"
#include "util/math.h"

namespace shl {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<float> pixels;  // width*height*channels, row-major, top row first

  Image() = default;
  Image(int w, int h, int c, float fill = 0.f)
      : width(w), height(h), channels(c), pixels(size_t(w) * h * c, fill) {}
  float* At(int x, int y) { return &pixels[(size_t(y) * width + x) * channels]; }
  const float* At(int x, int y) const { return &pixels[(size_t(y) * width + x) * channels]; }
};

// Reads any format OpenImageIO knows (EXR, HDR, PFM, PNG, TIFF, ...) as
// float. Images of more than 2^31 pixels are refused from the header, before
// anything is allocated; a short PFM body says how many bytes are missing.
// 8/16-bit files are returned as stored (sRGB-encoded values are not
// linearised here; callers that need radiance should use float formats).
Expected<Image> ReadImage(const std::string& path);

struct WriteOptions {
  // For 8-bit formats (PNG, JPEG): apply the sRGB transfer curve to linear
  // values. Data images (normals, colormapped scalars) turn it off.
  bool srgbEncode = true;
  // 0: the format's own sample type (below). 8 or 16: unsigned integers of
  // that many bits in a TIFF or PNG, values in [0, 1] scaled to the full
  // range (a renderer's quantized display; Quantize has already rounded).
  int integerBits = 0;
  // Names of the channels as stored (EXR and TIFF keep them: "R", "G", "B",
  // "A", "Z", "_occlusion.R"); empty: OpenImageIO's defaults. A "Z" and an
  // "A" channel are marked as the file's depth and alpha.
  std::vector<std::string> channelNames;
  // .exr: always 32-bit float, never half (a farm tile, whose merge decides
  // half or float from the whole frame's values as a one-piece write does).
  bool fullFloat = false;
};
// Writes by extension: .exr (half float, or float when a value is beyond
// half's range), .hdr/.tif (float), .png/.jpg (8 bit), unless
// options.integerBits asks for 8- or 16-bit integers (.tif, .png). Non-finite pixels
// (and, for .hdr, values from 2^127 on) are refused, naming the first.
// Atomic: written to a temporary beside path, then renamed.
Status WriteImage(const std::string& path, const Image& image, const WriteOptions& options = {});

// What a file's header says, without reading its pixels.
struct ImageInfo {
  int width = 0, height = 0, channels = 0;
  int bitsPerSample = 0;  // as stored: 8, 16, 32 ...
  bool floatingPoint = false;
  std::vector<std::string> channelNames;  // as the file names them
};
Expected<ImageInfo> ReadImageInfo(const std::string& path);

// A perceptually uniform colormap (viridis-like) for scalars in [0, 1].
Vec3 Colormap(float t);

}  // namespace shl
