#include "renderer/reyes/display.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <filesystem>

#include "util/imageio.h"
#include "util/parallel.h"
#include "util/random.h"
#include "util/texture.h"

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
  // Depth maps keep the name the RIB gives ("shadow.z"), which MakeShadow reads.
  if (type == "zfile" || type == "shadow" || type == "null") return d.name;
  // "file", "tiff" and anything else: TIFF.
  return ext == ".tif" || ext == ".tiff" ? d.name : d.name + ".tif";
}

namespace {

// --- perf21: std::round (halves away from zero, the sign of a zero kept)
// without the libm call it is at the baseline instruction set: once per
// channel of every pixel, on the thread that writes the image.
[[gnu::always_inline]] inline float RoundHalfAway(float v) {
  if (!(std::abs(v) < 8388608.f)) return std::round(v);  // 2^23 and beyond are integers (or inf, NaN)
  const float t = float(int(v));  // truncated, exactly
  const float r = v - t;          // the fraction, exactly
  return r >= 0.5f ? t + 1 : r <= -0.5f ? t - 1 : std::copysign(t, v);
}

// --- perf22: ExposeAndQuantize's body, inlined into WriteDisplays' loop
// over every channel of every pixel (a call each cost more than its work).
[[gnu::always_inline]] inline float ExposeAndQuantizeInline(float c, const Options& o, const Quantize& q, int x, int y,
                                                            int channel) {
  // Exposure is for colour (channels 0-2): alpha and depth are only quantized.
  if (channel < 3 && (o.gain != 1 || o.gamma != 1)) c = std::pow(std::max(0.f, c * o.gain), 1 / o.gamma);
  if (q.one <= 0) return c;
  float d = 0;
  if (q.dither > 0) {
    SplitMix64 rng{(uint64_t(uint32_t(x)) << 32 | uint32_t(y)) * 4 + uint64_t(channel) + 0x243f6a8885a308d3ull};
    d = q.dither * (2 * rng.UniformFloat() - 1);
  }
  const float v = std::clamp(RoundHalfAway(q.zero + c * (q.one - q.zero) + d), q.min, q.max);
  return v / q.one;
}

}  // namespace

float ExposeAndQuantize(float c, const Options& o, const Quantize& q, int x, int y, int channel) {
  return ExposeAndQuantizeInline(c, o, q, x, y, channel);
}

// As PRMan's and Aqsis' file displays do: colour quantized to 0..255 is
// stored as 8-bit samples, to 0..65535 as 16-bit; unquantized colour, a
// depth channel (one sample type per file) and EXR stay float.
int IntegerBits(const DisplayTarget& d, const std::vector<OutputChannel>& channels, const Quantize& q) {
  const std::string ext = Lower(std::filesystem::path(d.path).extension().string());
  if (ext != ".tif" && ext != ".tiff" && ext != ".png") return 0;
  for (const OutputChannel& c : channels)
    if (c.kind == OutputChannel::Depth) return 0;
  if (q.min < 0 || q.max > q.one) return 0;  // values outside [0, 1] need float
  if (q.one == 255) return 8;
  if (q.one == 65535) return 16;
  return 0;
}

namespace {

bool IsDepthMapType(const std::string& type) { return type == "zfile" || type == "shadow"; }

// The matrices shadow() projects with: world to the light's camera, and
// world to its screen, x/w and y/w in [-1, 1] across the image written
// (the crop region when there is one), as OpenImageIO's shadow lookups and
// util/texture.h's DepthMap expect.
void DepthMapMatrices(const Options& o, const FrameImage& img, DepthMap& map) {
  const Camera cam(o);
  const double l = cam.screen[0], r = cam.screen[1], b = cam.screen[2], t = cam.screen[3];
  // Camera to full-image screen, homogeneous (row vectors): X = ax x + cx z, Y = ay y + cy z, W = z.
  Xform proj;
  proj(0, 0) = 2 / (r - l), proj(1, 1) = 2 / (t - b);
  if (cam.perspective) {
    proj(0, 0) *= cam.focal, proj(1, 1) *= cam.focal;
    proj(2, 0) = -(r + l) / (r - l), proj(2, 1) = -(t + b) / (t - b);
    proj(2, 3) = 1, proj(3, 3) = 0;
  } else {
    proj(3, 0) = -(r + l) / (r - l), proj(3, 1) = -(t + b) / (t - b);
  }
  // Full-image screen to the crop region's: X' = a X + c W.
  Xform crop;
  const double ax = double(o.xRes) / img.width, ay = double(o.yRes) / img.height;
  crop(0, 0) = ax, crop(3, 0) = (o.xRes - 2.0 * img.xOrigin) / img.width - 1;
  crop(1, 1) = ay, crop(3, 1) = 1 - ay + 2.0 * img.yOrigin / img.height;
  const Xform screenFromWorld = o.cameraFromWorld.Then(proj).Then(crop);
  for (int i = 0; i < 16; ++i) {
    map.worldToCamera[size_t(i)] = float(o.cameraFromWorld.m[size_t(i)]);
    map.worldToScreen[size_t(i)] = float(screenFromWorld.m[size_t(i)]);
  }
}

// zfile and shadow displays: the depth (by the depth filter, unquantized)
// with the camera's matrices, in the form shadow() reads.
Status WriteDepthDisplay(const DisplayTarget& d, const Options& o, const FrameImage& img) {
  DepthMap map;
  map.depth = Image(img.width, img.height, 1);
  map.depth.pixels = img.z;
  DepthMapMatrices(o, img, map);
  if (!d.spec.append || !std::filesystem::exists(d.path)) return WriteDepthMap(d.path, map);
  // An occlusion map grows by a view per frame (Aqsis' "append").
  auto views = ReadDepthMapViews(d.path);
  if (!views) return MakeError("cannot append a view to " + d.path + ": " + views.message());
  views->push_back(std::move(map));
  return WriteDepthMapViews(d.path, *views);
}

}  // namespace

Status WriteDisplays(const std::vector<DisplayTarget>& displays, const Options& o, const FrameImage& img,
                     const AovLayout& aovs, std::vector<std::string>* written) {
  for (const DisplayTarget& d : displays) {
    if (Lower(d.spec.type) == "null") continue;
    if (IsDepthMapType(Lower(d.spec.type))) {
      if (Status s = WriteDepthDisplay(d, o, img); !s.ok()) return s;
      if (written) written->push_back(d.path);
      continue;
    }
    std::vector<OutputChannel> channels = d.spec.channels;
    if (channels.empty()) {
      auto parsed = ParseDisplayMode(d.spec.mode, o.displayChannels);
      if (!parsed) return MakeError(d.path + ": " + parsed.message());
      channels = *parsed;
    }
    Image out(img.width, img.height, int(channels.size()));
    const Quantize& cq = d.spec.quantizeSet ? d.spec.quantize : o.colorQuantize;
    std::vector<int> aovOffset(channels.size(), -1);
    for (size_t k = 0; k < channels.size(); ++k)
      if (channels[k].kind == OutputChannel::Aov) aovOffset[k] = aovs.Offset(channels[k].var.name, channels[k].comp);
    // A display with a pixel filter of its own reads the layer filtered with
    // it; an output variable with its own filter reads that filter's layer.
    const FrameImage::Layer* layer = d.spec.filterSet ? img.LayerOf(d.spec.filter) : nullptr;
    const std::vector<float>& rgba = layer ? layer->rgba : img.rgba;
    std::vector<const std::vector<float>*> aovOf(channels.size(), layer ? &layer->aov : &img.aov);
    std::vector<Quantize> quantizeOf(channels.size(), cq);
    for (size_t k = 0; k < channels.size(); ++k) {
      if (channels[k].kind != OutputChannel::Aov) continue;
      // Quantize "name" of the output variable, unless the display quantizes itself.
      const auto own = o.aovQuantize.find(channels[k].var.name);
      const bool named = !d.spec.quantizeSet && own != o.aovQuantize.end();
      quantizeOf[k] = ChannelQuantize(channels[k], named ? own->second : cq);
      if (channels[k].var.filterSet) {
        const FrameImage::Layer* own = img.LayerOf(channels[k].var.filter);
        aovOf[k] = own ? &own->aov : &img.aov;
      }
    }
    // Rows in parallel: each pixel's values depend on the pixel alone (its
    // dither is seeded by it), so the image is the same for any threads.
    const Options noExposure{};  // depth is only quantized
    ParallelFor(0, img.height, 16, [&](int64_t rowBegin, int64_t rowEnd) {
      for (int y = int(rowBegin); y < int(rowEnd); ++y)
        for (int x = 0; x < img.width; ++x) {
          float* px = out.At(x, y);
          const size_t pixel = size_t(y) * img.width + x;
          const float* in = &rgba[pixel * 4];
          const int fx = x + img.xOrigin, fy = y + img.yOrigin;
          for (size_t k = 0; k < channels.size(); ++k) {
            const OutputChannel& c = channels[k];
            if (c.kind == OutputChannel::Depth) {
              // Dithered by the pixel of the full image, as colour: a crop matches it.
              const float z = img.z[pixel];
              px[k] = o.depthQuantize.one > 0 ? ExposeAndQuantizeInline(z, noExposure, o.depthQuantize, fx, fy, 4) : z;
            } else if (c.kind == OutputChannel::Aov) {
              // Quantized as colour is, without exposure; dither seeded past rgbaz's channels.
              const float v = aovOffset[k] >= 0 ? (*aovOf[k])[pixel * size_t(img.aovComps) + size_t(aovOffset[k])] : 0.f;
              px[k] = ExposeAndQuantizeInline(v, o, quantizeOf[k], fx, fy, 5 + int(k));
            } else {
              const int ch = c.kind == OutputChannel::Alpha ? 3 : c.comp;
              px[k] = ExposeAndQuantizeInline(in[ch], o, cq, fx, fy, ch);
            }
          }
        }
    });
    WriteOptions wo;
    wo.srgbEncode = false;  // the values are what Exposure and Quantize made them
    // One sample type per file: integer only when every channel quantizes alike.
    bool alike = true;
    for (const Quantize& q : quantizeOf)
      alike &= q.one == cq.one && q.min == cq.min && q.max == cq.max && q.zero == cq.zero;
    wo.integerBits = alike ? IntegerBits(d, channels, cq) : 0;
    wo.fullFloat = d.fullFloat;
    for (const OutputChannel& c : channels) wo.channelNames.push_back(c.fileName);
    if (Status s = WriteImage(d.path, out, wo); !s.ok()) return s;
    if (written) written->push_back(d.path);
  }
  return {};
}

// --- features: display channel parameters

std::vector<PixelFilter> OwnDisplayFilters(const Options& o) {
  std::vector<PixelFilter> filters;
  auto add = [&](const PixelFilter& f) {
    if (SameFilter(f, o.filter)) return;
    for (const PixelFilter& g : filters)
      if (SameFilter(f, g)) return;
    filters.push_back(f);
  };
  for (const DisplaySpec& d : o.displays) {
    if (d.filterSet) add(d.filter);
    for (const OutputChannel& c : d.channels)
      if (c.kind == OutputChannel::Aov && c.var.filterSet) add(c.var.filter);
  }
  return filters;
}

Quantize ChannelQuantize(const OutputChannel& c, const Quantize& displayQ) {
  Quantize q = c.var.quantizeSet ? c.var.quantize : displayQ;
  if (c.var.ditherSet) q.dither = c.var.dither;
  return q;
}

}  // namespace shl::reyes
