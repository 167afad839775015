#include "util/imageio.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <new>

#include "util/atomicfile.h"
#include "util/filecheck.h"

namespace shl {

namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

float SrgbEncode(float v) {
  v = std::clamp(v, 0.f, 1.f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
}

// The largest image ReadImage accepts: 2^31 pixels are 24 GB as RGB floats,
// already more than a workstation holds, and beyond it int pixel indices
// overflow. Smaller images that still do not fit fail with the file's name.
constexpr uint64_t kMaxImagePixels = uint64_t(1) << 31;

std::string GigaBytes(double bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g GB", bytes / 1e9);
  return buf;
}

// OpenImageIO reports a short PFM body with an empty message. A PFM header
// is "PF" or "Pf", width, height and scale separated by whitespace, and one
// whitespace byte before the raw floats, so the body's length is known.
Status CheckPfmLength(const std::string& path, uint64_t expected) {
  std::ifstream in(path, std::ios::binary);
  std::string head(256, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(size_t(in.gcount()));
  if (head.rfind("PF", 0) != 0 && head.rfind("Pf", 0) != 0) return {};  // another PNM
  size_t pos = 2;
  for (int token = 0; token < 3; ++token) {
    while (pos < head.size() && std::isspace(static_cast<unsigned char>(head[pos]))) ++pos;
    while (pos < head.size() && !std::isspace(static_cast<unsigned char>(head[pos]))) ++pos;
  }
  ++pos;  // the single whitespace byte that ends the header
  std::error_code ec;
  const uintmax_t fileSize = std::filesystem::file_size(path, ec);
  if (ec || pos > head.size() || pos > fileSize) return {};  // let the reader say what is wrong
  const uint64_t got = uint64_t(fileSize) - pos;
  if (got < expected)
    return Error{path + ": truncated: expected " + std::to_string(expected) + " bytes of pixels, got " +
                 std::to_string(got)};
  return {};
}

constexpr float kHalfMax = 65504.f;
// RGBE (.hdr) keeps a value's exponent in a byte: from 2^127 on it wraps
// round (OpenImageIO writes 3e38 as 0).
constexpr float kRgbeLimit = 0x1p127f;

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

}  // namespace

Expected<Image> ReadImage(const std::string& path) {
  // Images are read whole: /dev/zero or a FIFO would never end.
  if (Status s = CheckRegularFile(path); !s) return s;
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string why = OneLine(OIIO::geterror());
    if (why.empty()) why = "cannot open image";
    return Error{path + ": " + why};
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1)
    return Error{path + ": unsupported image dimensions"};
  // Headers are checked before anything is allocated: a few bytes can
  // declare an image of exabytes.
  // In double: 2^31 x 2^31 pixels of 4-byte channels overflow 64 bits.
  const double bytes = double(spec.width) * double(spec.height) * double(spec.nchannels) * sizeof(float);
  const std::string size = std::to_string(spec.width) + " x " + std::to_string(spec.height) + " x " +
                           std::to_string(spec.nchannels) + " channels";
  if (uint64_t(spec.width) * uint64_t(spec.height) > kMaxImagePixels)
    return Error{path + ": " + size + " is too large (it would need " + GigaBytes(bytes) +
                 "; the limit is 2^31 pixels)"};
  if (Lower(in->format_name()) == "pnm")  // OpenImageIO reads PFM as a kind of PNM
    if (Status s = CheckPfmLength(path, uint64_t(bytes)); !s) return s;
  Image img;
  try {
    img = Image(spec.width, spec.height, spec.nchannels);
  } catch (const std::bad_alloc&) {
    return Error{path + ": out of memory for " + size + " (" + GigaBytes(bytes) + ")"};
  }
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data())) {
    std::string why = OneLine(in->geterror());
    if (why.empty()) why = "truncated or corrupt pixel data";
    return Error{path + ": cannot read pixels: " + why};
  }
  return img;
}

Status WriteImage(const std::string& path, const Image& image, const WriteOptions& options) {
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != size_t(image.width) * image.height * image.channels)
    return Error{path + ": refusing to write an empty or inconsistent image"};
  const std::string ext = Lower(std::filesystem::path(path).extension().string());
  OIIO::TypeDesc type = OIIO::TypeDesc::HALF;
  bool eightBit = false;
  if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
    type = OIIO::TypeDesc::UINT8;
    eightBit = true;
  } else if (ext == ".hdr" || ext == ".tif" || ext == ".tiff") {
    type = OIIO::TypeDesc::FLOAT;
  } else if (ext != ".exr") {
    return Error{path + ": unknown image format '" + ext + "' (use .exr, .png, .jpg, .hdr, .tif)"};
  }
  if (options.integerBits != 0) {
    if (options.integerBits != 8 && options.integerBits != 16)
      return Error{path + ": " + std::to_string(options.integerBits) + "-bit integer samples are not supported (8 or 16)"};
    if (ext != ".tif" && ext != ".tiff" && ext != ".png")
      return Error{path + ": integer samples are written only to .tif and .png"};
    type = options.integerBits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
  }
  if (Status s = CheckStorable(path, image, ext == ".hdr"); !s) return s;
  // Half overflows to inf above 65504 (a sun in an HDR map): such images
  // are written as float instead.
  if (type == OIIO::TypeDesc::HALF && options.fullFloat) type = OIIO::TypeDesc::FLOAT;
  if (type == OIIO::TypeDesc::HALF &&
      std::any_of(image.pixels.begin(), image.pixels.end(), [](float v) { return std::abs(v) > kHalfMax; }))
    type = OIIO::TypeDesc::FLOAT;

  // OpenImageIO writes a file of the same extension (so that it picks the
  // format); AtomicFile puts it in place.
  AtomicFile target;
  if (Status s = target.OpenStaged(path, ext); !s) return s;
  const std::string& temp = target.StagingPath();
  std::vector<float> pixels = image.pixels;
  if (eightBit) {
    for (size_t i = 0; i < pixels.size(); ++i) {
      const bool alpha = image.channels == 4 && i % 4 == 3;
      pixels[i] = options.srgbEncode && !alpha ? SrgbEncode(pixels[i]) : std::clamp(pixels[i], 0.f, 1.f);
    }
  }
  auto out = OIIO::ImageOutput::create(temp);
  if (!out) return Error{path + ": cannot create image writer: " + OneLine(OIIO::geterror())};
  OIIO::ImageSpec spec(image.width, image.height, image.channels, type);
  if (options.channelNames.size() == size_t(image.channels)) {
    spec.channelnames = options.channelNames;
    spec.alpha_channel = spec.z_channel = -1;
    for (int c = 0; c < image.channels; ++c) {
      if (options.channelNames[size_t(c)] == "A") spec.alpha_channel = c;
      if (options.channelNames[size_t(c)] == "Z") spec.z_channel = c;
    }
  }
  if (!out->open(temp, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()) ||
      !out->close())
    return Error{path + ": cannot write image: " + OneLine(out->geterror())};
  return target.Commit();
}

Expected<ImageInfo> ReadImageInfo(const std::string& path) {
  if (Status s = CheckRegularFile(path); !s) return s;
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string why = OneLine(OIIO::geterror());
    return Error{path + ": " + (why.empty() ? std::string("cannot open image") : why)};
  }
  const OIIO::ImageSpec& spec = in->spec();
  ImageInfo info;
  info.width = spec.width;
  info.height = spec.height;
  info.channels = spec.nchannels;
  info.bitsPerSample = int(spec.format.size() * 8);
  info.floatingPoint = spec.format.is_floating_point();
  info.channelNames = spec.channelnames;
  return info;
}

}  // namespace shl
