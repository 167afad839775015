// A TIFF writer of our own (baseline TIFF 6.0, strips, interleaved samples):
// 8/16-bit unsigned or 32-bit float samples, any number of channels, the
// alpha channel marked as associated alpha, uncompressed or deflate (zlib)
// with the horizontal predictor for integers. It writes what OpenImageIO's
// TIFF writer writes for the same image, so OpenImageIO (and every other TIFF
// reader) reads the same pixels back, without loading OpenImageIO.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/imageio.h"
#include "util/imagewriteplan.h"

namespace shl {

struct TiffWriteOptions {
  SampleType type = SampleType::Float;  // UInt8, UInt16 or Float (Half is refused)
  bool deflate = true;
  int alphaChannel = -1;  // marked ExtraSamples "associated alpha"
  // Depth maps: the light camera's matrices, stored in the tags
  // OpenImageIO reads as "worldtocamera" and "worldtoscreen".
  bool depthMatrices = false;
  std::array<float, 16> worldToCamera{}, worldToScreen{};
};

// The file's bytes. Values of integer types are in [0, 1] (clamped and
// rounded to the full range).
Expected<std::vector<uint8_t>> EncodeTiff(const Image& image, const TiffWriteOptions& options);

// Encodes and writes atomically (WriteFileBytes).
Status WriteTiff(const std::string& path, const Image& image, const TiffWriteOptions& options);

}  // namespace shl
