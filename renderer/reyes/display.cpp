#include "renderer/reyes/display.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <filesystem>

#include "util/imageio.h"
#include "util/random.h"

namespace shl::reyes {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::string DisplayPath(const DisplaySpec& d, const std::string& framebufferDir) {
  namespace fs = std::filesystem;
  const std::string type = Lower(d.type);
  const std::string ext = Lower(fs::path(d.name).extension().string());
  if (type == "framebuffer") {
    fs::path stem = fs::path(d.name).stem();
    if (stem.empty()) stem = "ri";
    return (fs::path(framebufferDir) / stem).string() + ".png";
  }
  if (type == "openexr" || type == "exr") return ext == ".exr" ? d.name : d.name + ".exr";
  if (type == "png") return ext == ".png" ? d.name : d.name + ".png";
  // "file", "tiff" and anything else: TIFF.
  return ext == ".tif" || ext == ".tiff" ? d.name : d.name + ".tif";
}

float ExposeAndQuantize(float c, const Options& o, const Quantize& q, int x, int y, int channel) {
  // Exposure is for colour (channels 0-2): alpha and depth are only quantized.
  if (channel < 3 && (o.gain != 1 || o.gamma != 1)) c = std::pow(std::max(0.f, c * o.gain), 1 / o.gamma);
  if (q.one <= 0) return c;
  float d = 0;
  if (q.dither > 0) {
    SplitMix64 rng{(uint64_t(uint32_t(x)) << 32 | uint32_t(y)) * 4 + uint64_t(channel) + 0x243f6a8885a308d3ull};
    d = q.dither * (2 * rng.UniformFloat() - 1);
  }
  const float v = std::clamp(std::round(c * q.one + d), q.min, q.max);
  return v / q.one;
}

// As PRMan's and Aqsis' file displays do: colour quantized to 0..255 is
// stored as 8-bit samples, to 0..65535 as 16-bit; unquantized colour, a
// depth channel (one sample type per file) and EXR stay float.
int IntegerBits(const DisplayTarget& d, const std::vector<int>& channels, const Quantize& q) {
  const std::string ext = Lower(std::filesystem::path(d.path).extension().string());
  if (ext != ".tif" && ext != ".tiff" && ext != ".png") return 0;
  if (std::find(channels.begin(), channels.end(), 4) != channels.end()) return 0;
  if (q.min < 0 || q.max > q.one) return 0;  // values outside [0, 1] need float
  if (q.one == 255) return 8;
  if (q.one == 65535) return 16;
  return 0;
}

Status WriteDisplays(const std::vector<DisplayTarget>& displays, const Options& o, const FrameImage& img,
                     std::vector<std::string>* written) {
  for (const DisplayTarget& d : displays) {
    const std::string mode = Lower(d.spec.mode);
    // Channels in the order the mode names them (rgb, rgba, rgbz, rgbaz, a, z, az).
    std::vector<int> channels;  // 0-3 rgba, 4 z
    for (char c : mode) {
      const size_t at = std::string("rgbaz").find(c);
      if (at != std::string::npos) channels.push_back(int(at));
    }
    if (channels.empty()) return MakeError(d.path + ": display mode '" + d.spec.mode + "' has no channels (rgb, rgba, z ...)");
    Image out(img.width, img.height, int(channels.size()));
    const Quantize& cq = d.spec.quantizeSet ? d.spec.quantize : o.colorQuantize;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        float* px = out.At(x, y);
        const float* in = &img.rgba[(size_t(y) * img.width + x) * 4];
        for (size_t k = 0; k < channels.size(); ++k) {
          if (channels[k] == 4) {
            // Dithered by the pixel of the full image, as colour: a crop matches it.
            const float z = img.z[size_t(y) * img.width + x];
            px[k] = o.depthQuantize.one > 0 ? ExposeAndQuantize(z, Options{}, o.depthQuantize, x + img.xOrigin, y + img.yOrigin, 4) : z;
          } else {
            px[k] = ExposeAndQuantize(in[channels[k]], o, cq, x + img.xOrigin, y + img.yOrigin, channels[k]);
          }
        }
      }
    WriteOptions wo;
    wo.srgbEncode = false;  // the values are what Exposure and Quantize made them
    wo.integerBits = IntegerBits(d, channels, cq);
    if (Status s = WriteImage(d.path, out, wo); !s.ok()) return s;
    if (written) written->push_back(d.path);
  }
  return {};
}

}  // namespace shl::reyes
