// A PNG writer of our own (zlib only): greyscale, grey+alpha, RGB and RGBA
// with 8 or 16-bit samples. As PNG requires, and as OpenImageIO's PNG writer
// does, colour is stored unassociated from alpha (divided by it after
// quantization), so OpenImageIO reads back the pixels it would have written.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/imageio.h"
#include "util/imagewriteplan.h"

namespace shl {

struct PngWriteOptions {
  SampleType type = SampleType::UInt8;  // UInt8 or UInt16
  int alphaChannel = -1;                // colour is divided by this channel; -1: none
};

// The file's bytes; image values in [0, 1] (clamped), 1 to 4 channels.
Expected<std::vector<uint8_t>> EncodePng(const Image& image, const PngWriteOptions& options);

// Encodes and writes atomically (WriteFileBytes).
Status WritePng(const std::string& path, const Image& image, const PngWriteOptions& options);

}  // namespace shl
