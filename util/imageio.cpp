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
#include "util/imagewriteplan.h"
#include "util/stagedwrite.h"

namespace shl {

namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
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
  auto plan = PlanImageWrite(path, image, options);
  if (!plan) return plan.status();
  static constexpr OIIO::TypeDesc::BASETYPE kType[] = {OIIO::TypeDesc::UINT8, OIIO::TypeDesc::UINT16,
                                                       OIIO::TypeDesc::HALF, OIIO::TypeDesc::FLOAT};
  const OIIO::TypeDesc type = kType[int(plan->type)];

  // OpenImageIO writes a file of the same extension (so that it picks the
  // format); AtomicFile puts it in place.
  AtomicFile target;
  if (Status s = target.OpenStaged(path, detail::LowerExtension(path)); !s) return s;
  const std::string& temp = target.StagingPath();
  const std::vector<float> pixels = PreparedSamples(*plan, image, options);
  auto out = OIIO::ImageOutput::create(temp);
  if (!out) return Error{path + ": cannot create image writer: " + OneLine(OIIO::geterror())};
  OIIO::ImageSpec spec(image.width, image.height, image.channels, type);
  if (options.channelNames.size() == size_t(image.channels)) {
    spec.channelnames = plan->channelNames;
    spec.alpha_channel = plan->alphaChannel;
    spec.z_channel = plan->zChannel;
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
