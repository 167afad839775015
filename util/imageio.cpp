#include "util/imageio.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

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

}  // namespace

Expected<Image> ReadImage(const std::string& path) {
  // Images are read whole: /dev/zero or a FIFO would never end.
  if (Status s = CheckRegularFile(path); !s) return s;
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string why = OIIO::geterror();
    if (why.empty()) why = "cannot open image";
    return Error{path + ": " + why};
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1)
    return Error{path + ": unsupported image dimensions"};
  Image img(spec.width, spec.height, spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data())) {
    std::string why = in->geterror();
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
  if (!out) return Error{path + ": cannot create image writer: " + OIIO::geterror()};
  OIIO::ImageSpec spec(image.width, image.height, image.channels, type);
  if (!out->open(temp, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()) ||
      !out->close())
    return Error{path + ": cannot write image: " + out->geterror()};
  return target.Commit();
}

Vec3 Colormap(float t) {
  // Control points of matplotlib's viridis at t = 0, 1/8, ..., 1.
  static constexpr std::array<std::array<float, 3>, 9> kStops = {{{0.267f, 0.005f, 0.329f},
                                                                  {0.279f, 0.175f, 0.483f},
                                                                  {0.231f, 0.322f, 0.546f},
                                                                  {0.173f, 0.448f, 0.557f},
                                                                  {0.129f, 0.569f, 0.549f},
                                                                  {0.153f, 0.680f, 0.502f},
                                                                  {0.369f, 0.788f, 0.383f},
                                                                  {0.678f, 0.863f, 0.190f},
                                                                  {0.993f, 0.906f, 0.144f}}};
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.f, 1.f) * 8.f;
  int i = std::min(int(t), 7);
  float f = t - float(i);
  const auto& a = kStops[i];
  const auto& b = kStops[i + 1];
  return {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])};
}

}  // namespace shl
