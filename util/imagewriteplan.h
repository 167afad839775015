// What WriteImage writes for a path and options: the file format, the
// sample type and which channels are alpha and depth. One decision shared by
// the OpenImageIO module (util/imageio.cpp) and the writers of our own
// (util/tiffwrite.h, util/pngwrite.h, util/exrwrite.h), so a file is the same
// whichever of them writes it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/imageio.h"

namespace shl {

enum class ImageFileFormat { Exr, Png, Jpeg, Hdr, Tiff };
enum class SampleType { UInt8, UInt16, Half, Float };

struct ImageWritePlan {
  ImageFileFormat format = ImageFileFormat::Exr;
  SampleType type = SampleType::Half;
  // PNG and JPEG: values are sRGB-encoded (colour, options.srgbEncode) or
  // clamped to [0, 1] before they are quantized (PreparedSamples).
  bool eightBitFormat = false;
  // The channel names as stored: the options' names, or OpenImageIO's
  // defaults ("Y" for one channel, else R, G, B, A, channel4, ...).
  std::vector<std::string> channelNames;
  int alphaChannel = -1;  // the channel named "A" (by default the fourth of four or more)
  int zChannel = -1;      // the channel named "Z"
};

// Checks the image and options (sizes, the extension, integer bits, values
// the format cannot hold: NaN, inf, RGBE overflow) and decides the plan.
Expected<ImageWritePlan> PlanImageWrite(const std::string& path, const Image& image, const WriteOptions& options);

// The image's samples as the format's quantizer receives them: for PNG and
// JPEG sRGB-encoded (colour channels of a four-channel image, when asked)
// or clamped; otherwise a copy.
std::vector<float> PreparedSamples(const ImageWritePlan& plan, const Image& image, const WriteOptions& options);

// A value in [0, 1] as an unsigned integer of full range max (255, 65535),
// rounded to nearest, ties away from zero, as OpenImageIO converts; clamped.
inline uint32_t QuantizeUnsigned(float v, float max) {
  if (!(v > 0)) return 0;  // NaN too
  if (v >= 1) return uint32_t(max);
  return uint32_t(v * max + 0.5f);
}

// Writes a whole encoded file atomically (a temporary beside path, renamed
// onto it), or through an output that is not a regular file.
Status WriteFileBytes(const std::string& path, const std::vector<uint8_t>& bytes);

}  // namespace shl
