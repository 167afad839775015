#include "util/texture.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "util/filecheck.h"
#include "util/maketexture.h"
#include "util/stagedwrite.h"
#include "util/texturestats.h"

namespace shl {
namespace {

// The process-wide texture system. It is created on first use and never
// destroyed: OpenImageIO's own statics may already be gone when ours would
// run at exit, and the OS reclaims the cache anyway.
OIIO::TextureSystem* System() {
  static OIIO::TextureSystem* ts = [] {
    OIIO::TextureSystem* t = OIIO::TextureSystem::create(/*shared=*/false);
    t->attribute("max_memory_MB", 256.0f);
    // Plain (untiled, unmipped) images are looked up at their one level.
    t->attribute("automip", 0);
    return t;
  }();
  return ts;
}

OIIO::TextureOpt::Wrap ToOiio(TextureWrap w) {
  switch (w) {
    case TextureWrap::Black: return OIIO::TextureOpt::WrapBlack;
    case TextureWrap::Clamp: return OIIO::TextureOpt::WrapClamp;
    case TextureWrap::Periodic: return OIIO::TextureOpt::WrapPeriodic;
    case TextureWrap::Mirror: return OIIO::TextureOpt::WrapMirror;
    case TextureWrap::Default: break;
  }
  return OIIO::TextureOpt::WrapDefault;
}

OIIO::TextureOpt::InterpMode ToOiio(TextureInterp i) {
  switch (i) {
    case TextureInterp::Closest: return OIIO::TextureOpt::InterpClosest;
    case TextureInterp::Bilinear: return OIIO::TextureOpt::InterpBilinear;
    case TextureInterp::Bicubic: return OIIO::TextureOpt::InterpBicubic;
    case TextureInterp::Smart: break;
  }
  return OIIO::TextureOpt::InterpSmartBicubic;
}

}  // namespace

Expected<TextureFile> TextureFile::Open(const std::string& path) {
  // Only regular files: a FIFO or device named as a texture would block or
  // stream forever.
  if (Status s = CheckRegularFile(path); !s) return s;
  OIIO::TextureSystem* ts = System();
  OIIO::ustring name(path);
  OIIO::TextureSystem::TextureHandle* h = ts->get_texture_handle(name);
  if (!h || !ts->good(h)) {
    std::string why = ts->geterror();
    if (why.empty()) why = "cannot open texture";
    // OIIO's message often repeats the file name; keep it on one line.
    for (char& c : why)
      if (c == '\n') c = ' ';
    return Error{path + ": " + why};
  }
  TextureFile f;
  f.path_ = path;
  f.handle_ = h;
  int res[2] = {0, 0};
  if (!ts->get_texture_info(h, nullptr, 0, OIIO::ustring("channels"), OIIO::TypeInt, &f.channels_) ||
      !ts->get_texture_info(h, nullptr, 0, OIIO::ustring("resolution"), OIIO::TypeDesc(OIIO::TypeDesc::INT, 2), res)) {
    std::string why = ts->geterror();
    return Error{path + ": " + (why.empty() ? std::string("cannot read texture header") : why)};
  }
  f.width_ = res[0];
  f.height_ = res[1];
  const char* description = nullptr;
  if (ts->get_texture_info(h, nullptr, 0, OIIO::ustring("ImageDescription"), OIIO::TypeString, &description) &&
      description)
    f.cubeFov_ = CubeFovFromDescription(description);
  (void)ts->geterror();  // most files have no description
  return f;
}

bool TextureFile::Lookup(const TextureLookupOptions& o, float s, float t, float dsdx, float dtdx, float dsdy,
                         float dtdy, int nchannels, float* result) const {
  OIIO::TextureOpt opt;
  opt.firstchannel = o.firstChannel;
  opt.sblur = o.sblur;
  opt.tblur = o.tblur;
  opt.swidth = o.swidth;
  opt.twidth = o.twidth;
  opt.fill = o.fill;
  opt.swrap = ToOiio(o.swrap);
  opt.twrap = ToOiio(o.twrap);
  opt.interpmode = ToOiio(o.interp);
  opt.mipmode = !o.mip   ? OIIO::TextureOpt::MipModeNoMIP
                : o.lerp ? OIIO::TextureOpt::MipModeDefault
                         : OIIO::TextureOpt::MipModeOneLevel;
  OIIO::TextureSystem* ts = System();
  auto* h = static_cast<OIIO::TextureSystem::TextureHandle*>(handle_);
  // Channels past the file's last get the fill value (OpenImageIO does not
  // promise that for a first channel beyond the file); a one-channel map
  // looked up for several channels replicates its grey.
  const bool grey = channels_ == 1 && o.firstChannel == 0;
  const int have = grey ? 1 : std::clamp(channels_ - o.firstChannel, 0, nchannels);
  for (int k = have; k < nchannels; ++k) result[k] = o.fill;
  if (have == 0) return true;
  if (ts->texture(h, ts->get_perthread_info(), opt, s, t, dsdx, dtdx, dsdy, dtdy, have, result)) {
    if (grey)
      for (int k = 1; k < nchannels; ++k) result[k] = result[0];
    return true;
  }
  (void)ts->geterror();  // clear the per-thread message
  for (int k = 0; k < nchannels; ++k) result[k] = o.fill;
  return false;
}

void SetTextureCacheMB(float megabytes) { System()->attribute("max_memory_MB", megabytes); }

void InvalidateTexture(const std::string& path) { System()->invalidate(OIIO::ustring(path), true); }

void InvalidateAllTextures() { System()->invalidate_all(true); }

TextureCacheStats TextureCacheStatistics() {
  OIIO::TextureSystem* ts = System();
  TextureCacheStats s;
  int files = 0, tiles = 0;
  long long bytes = 0, memory = 0;
  float io = 0;
  ts->getattribute("stat:unique_files", files);
  ts->getattribute("stat:tiles_created", tiles);
  ts->getattribute("stat:bytes_read", OIIO::TypeDesc::INT64, &bytes);
  ts->getattribute("stat:cache_memory_used", OIIO::TypeDesc::INT64, &memory);
  ts->getattribute("stat:fileio_time", io);
  s.filesOpened = files, s.tilesRead = tiles, s.bytesRead = bytes, s.memoryBytes = memory, s.ioSeconds = io;
  return s;
}

namespace {

// Larger depth maps are refused before their pixels are allocated.
constexpr int kMaxDepthSide = 1 << 16;

// The spec of one view: one float channel named "z", the light's matrices.
OIIO::ImageSpec DepthViewSpec(const DepthMap& map) {
  const Image& d = map.depth;
  OIIO::ImageSpec spec(d.width, d.height, 1, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"z"};
  spec.attribute("worldtocamera", OIIO::TypeMatrix, map.worldToCamera.data());
  spec.attribute("worldtoscreen", OIIO::TypeMatrix, map.worldToScreen.data());
  return spec;
}

// The views as the subimages of one file (multi-image TIFF, multi-part EXR).
Status WriteDepthViews(const std::string& path, const std::vector<DepthMap>& views) {
  if (views.empty()) return Error{path + ": a depth map needs at least one view"};
  for (const DepthMap& map : views) {
    const Image& d = map.depth;
    if (d.width <= 0 || d.height <= 0 || d.channels != 1 || d.pixels.size() != size_t(d.width) * d.height)
      return Error{path + ": a depth map needs a non-empty one-channel image"};
  }
  // Any name but .exr is a TIFF: RIB names zfiles "shadow.z" and MakeShadow reads them by that name.
  return detail::WriteStaged(path, [&](const std::string& temp) -> Status {
    auto out = OIIO::ImageOutput::create(temp);
    if (!out) return Error{path + ": cannot create image writer: " + OIIO::geterror()};
    if (views.size() > 1 && !out->supports("multiimage"))
      return Error{path + ": this file type holds one view only (use a TIFF name)"};
    std::vector<OIIO::ImageSpec> specs;
    for (const DepthMap& map : views) specs.push_back(DepthViewSpec(map));
    const bool opened = views.size() == 1 ? out->open(temp, specs[0]) : out->open(temp, int(specs.size()), specs.data());
    if (!opened) return Error{path + ": cannot write depth map: " + out->geterror()};
    for (size_t k = 0; k < views.size(); ++k) {
      if (k > 0 && !out->open(temp, specs[k], OIIO::ImageOutput::AppendSubimage))
        return Error{path + ": cannot write depth map view: " + out->geterror()};
      if (!out->write_image(OIIO::TypeDesc::FLOAT, views[k].depth.pixels.data()))
        return Error{path + ": cannot write depth map: " + out->geterror()};
    }
    if (!out->close()) return Error{path + ": cannot write depth map: " + out->geterror()};
    return {};
  });
}

// The view at the input's current subimage and level.
Expected<DepthMap> ReadDepthView(OIIO::ImageInput& in, const std::string& path, int subimage, int level) {
  const OIIO::ImageSpec& spec = in.spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.depth > 1 || spec.width > kMaxDepthSide ||
      spec.height > kMaxDepthSide)
    return Error{path + ": unsupported depth map dimensions"};
  if (spec.nchannels != 1)
    return Error{path + ": a depth map has one channel, this file has " + std::to_string(spec.nchannels)};
  DepthMap map;
  const OIIO::ParamValue* w2c = spec.find_attribute("worldtocamera", OIIO::TypeMatrix);
  const OIIO::ParamValue* w2s = spec.find_attribute("worldtoscreen", OIIO::TypeMatrix);
  if (!w2c || !w2s) return Error{path + ": not a depth map (no worldtocamera/worldtoscreen matrices)"};
  std::memcpy(map.worldToCamera.data(), w2c->data(), 16 * sizeof(float));
  std::memcpy(map.worldToScreen.data(), w2s->data(), 16 * sizeof(float));
  map.depth = Image(spec.width, spec.height, 1);
  if (!in.read_image(subimage, level, 0, 1, OIIO::TypeDesc::FLOAT, map.depth.pixels.data()))
    return Error{path + ": cannot read depth map pixels: " + in.geterror()};
  return map;
}

Expected<std::unique_ptr<OIIO::ImageInput>> OpenDepthMap(const std::string& path) {
  if (Status s = CheckRegularFile(path); !s) return s;
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string why = OIIO::geterror();
    for (char& c : why)
      if (c == '\n') c = ' ';
    return Error{path + ": " + (why.empty() ? std::string("cannot open depth map") : why)};
  }
  return std::unique_ptr<OIIO::ImageInput>(std::move(in));
}

}  // namespace

Status WriteDepthMap(const std::string& path, const DepthMap& map) { return WriteDepthViews(path, {map}); }

Status WriteDepthMapViews(const std::string& path, const std::vector<DepthMap>& views) {
  return WriteDepthViews(path, views);
}

Expected<DepthMap> ReadDepthMap(const std::string& path) {
  auto in = OpenDepthMap(path);
  if (!in) return in.status();
  return ReadDepthView(**in, path, 0, 0);
}

Expected<std::vector<DepthMap>> ReadDepthMapViews(const std::string& path) {
  auto in = OpenDepthMap(path);
  if (!in) return in.status();
  OIIO::ImageInput& file = **in;
  std::vector<DepthMap> views;
  // Every subimage's first level, and the first subimage's full-size levels.
  for (int subimage = 0; file.seek_subimage(subimage, 0); ++subimage) {
    const int width = file.spec().width, height = file.spec().height;
    for (int level = 0; file.seek_subimage(subimage, level); ++level) {
      if (level > 0 && (subimage > 0 || file.spec().width != width || file.spec().height != height)) break;
      auto view = ReadDepthView(file, path, subimage, level);
      if (!view) return view.status();
      views.push_back(std::move(*view));
      if (views.size() > 4096) return Error{path + ": more than 4096 views"};
    }
  }
  if (views.empty()) return Error{path + ": no depth map in the file"};
  return views;
}

}  // namespace shl
