#include "util/imagewriteplan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "util/atomicfile.h"
#include "util/stagedwrite.h"

namespace shl {
namespace {

constexpr float kHalfMax = 65504.f;
// RGBE (.hdr) keeps a value's exponent in a byte: from 2^127 on it wraps
// round (OpenImageIO writes 3e38 as 0).
constexpr float kRgbeLimit = 0x1p127f;

float SrgbEncode(float v) {
  v = std::clamp(v, 0.f, 1.f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
}

// Refuses, naming the first such pixel, values a file cannot hold: NaN and
// inf in any format, and values an RGBE file would wrap round.
Status CheckStorable(const std::string& path, const Image& image, bool rgbe) {
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const float v = image.pixels[i];
    const bool bad = !std::isfinite(v) || (rgbe && std::abs(v) >= kRgbeLimit);
    if (!bad) continue;
    const size_t pixel = i / size_t(image.channels);
    char value[32];
    std::snprintf(value, sizeof value, "%g", double(v));
    return Error{path + ": pixel (" + std::to_string(pixel % size_t(image.width)) + ", " +
                 std::to_string(pixel / size_t(image.width)) + ") is " + value +
                 (rgbe ? ", which an .hdr file cannot hold" : ", which is not finite") + "; nothing written"};
  }
  return {};
}

// OpenImageIO's names for channels nobody named.
std::vector<std::string> DefaultChannelNames(int channels) {
  if (channels == 1) return {"Y"};
  static const char* const kFirst[] = {"R", "G", "B", "A"};
  std::vector<std::string> names;
  for (int c = 0; c < channels; ++c) names.push_back(c < 4 ? kFirst[c] : "channel" + std::to_string(c));
  return names;
}

}  // namespace

Expected<ImageWritePlan> PlanImageWrite(const std::string& path, const Image& image, const WriteOptions& options) {
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != size_t(image.width) * image.height * image.channels)
    return Error{path + ": refusing to write an empty or inconsistent image"};
  const std::string ext = detail::LowerExtension(path);
  ImageWritePlan plan;
  if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
    plan.format = ext == ".png" ? ImageFileFormat::Png : ImageFileFormat::Jpeg;
    plan.type = SampleType::UInt8;
    plan.eightBitFormat = true;
  } else if (ext == ".hdr" || ext == ".tif" || ext == ".tiff") {
    plan.format = ext == ".hdr" ? ImageFileFormat::Hdr : ImageFileFormat::Tiff;
    plan.type = SampleType::Float;
  } else if (ext != ".exr") {
    return Error{path + ": unknown image format '" + ext + "' (use .exr, .png, .jpg, .hdr, .tif)"};
  }
  if (options.integerBits != 0) {
    if (options.integerBits != 8 && options.integerBits != 16)
      return Error{path + ": " + std::to_string(options.integerBits) + "-bit integer samples are not supported (8 or 16)"};
    if (plan.format != ImageFileFormat::Tiff && plan.format != ImageFileFormat::Png)
      return Error{path + ": integer samples are written only to .tif and .png"};
    plan.type = options.integerBits == 8 ? SampleType::UInt8 : SampleType::UInt16;
  }
  if (Status s = CheckStorable(path, image, plan.format == ImageFileFormat::Hdr); !s) return s;
  // Half overflows to inf above 65504 (a sun in an HDR map): such images
  // are written as float instead.
  if (plan.type == SampleType::Half && options.fullFloat) plan.type = SampleType::Float;
  if (plan.type == SampleType::Half &&
      std::any_of(image.pixels.begin(), image.pixels.end(), [](float v) { return std::abs(v) > kHalfMax; }))
    plan.type = SampleType::Float;

  if (options.channelNames.size() == size_t(image.channels)) {
    plan.channelNames = options.channelNames;
    for (int c = 0; c < image.channels; ++c) {
      if (plan.channelNames[size_t(c)] == "A") plan.alphaChannel = c;
      if (plan.channelNames[size_t(c)] == "Z") plan.zChannel = c;
    }
  } else {
    plan.channelNames = DefaultChannelNames(image.channels);
    if (image.channels >= 4) plan.alphaChannel = 3;
  }
  return plan;
}

std::vector<float> PreparedSamples(const ImageWritePlan& plan, const Image& image, const WriteOptions& options) {
  std::vector<float> pixels = image.pixels;
  if (!plan.eightBitFormat) return pixels;
  for (size_t i = 0; i < pixels.size(); ++i) {
    const bool alpha = image.channels == 4 && i % 4 == 3;
    pixels[i] = options.srgbEncode && !alpha ? SrgbEncode(pixels[i]) : std::clamp(pixels[i], 0.f, 1.f);
  }
  return pixels;
}

Status WriteFileBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  AtomicFile file;
  if (Status s = file.Open(path); !s) return s;
  if (Status s = file.Write(bytes.data(), bytes.size()); !s) return s;
  return file.Commit();
}

}  // namespace shl
