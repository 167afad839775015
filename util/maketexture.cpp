#include "util/maketexture.h"

#include <OpenImageIO/filter.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <vector>

#include "util/filecheck.h"
#include "util/stagedwrite.h"
#include "util/texture.h"

namespace shl {
namespace {

// Larger than any texture a renderer should make (2^28 texels per side is
// far past what the tile cache or a TIFF directory handles).
constexpr int kMaxTextureSide = 1 << 16;

bool KnownWrap(const std::string& w) {
  TextureWrap unused;
  return ParseTextureWrap(w, &unused);
}

OIIO::ImageBuf ToBuf(const Image& image) {
  OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf buf(spec);
  buf.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, image.pixels.data());
  return buf;
}

Status CheckImage(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != size_t(image.width) * image.height * image.channels)
    return Error{path + ": refusing to make a texture from an empty or inconsistent image"};
  if (image.width > kMaxTextureSide || image.height > kMaxTextureSide)
    return Error{path + ": refusing a texture of " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                 " texels (at most " + std::to_string(kMaxTextureSide) + " a side)"};
  return {};
}

// The next MIP level: half the size (at least 1), filtered from level.
OIIO::ImageBuf Downsample(const OIIO::ImageBuf& level, OIIO::Filter2D* filter) {
  const OIIO::ImageSpec& s = level.spec();
  OIIO::ImageSpec next(std::max(1, s.width / 2), std::max(1, s.height / 2), s.nchannels, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf out(next);
  OIIO::ImageBufAlgo::resize(out, level, filter);
  return out;
}

struct FilterDeleter {
  void operator()(OIIO::Filter2D* f) const { OIIO::Filter2D::destroy(f); }
};
using FilterPtr = std::unique_ptr<OIIO::Filter2D, FilterDeleter>;

// Every level below the first, down to 1x1.
std::vector<OIIO::ImageBuf> MipLevels(const OIIO::ImageBuf& base, OIIO::Filter2D* filter) {
  std::vector<OIIO::ImageBuf> levels;
  const OIIO::ImageBuf* prev = &base;
  while (prev->spec().width > 1 || prev->spec().height > 1) {
    levels.push_back(Downsample(*prev, filter));
    prev = &levels.back();
  }
  return levels;
}

// A scratch folder for the level files make_texture reads, removed with it.
class ScratchFolder {
 public:
  Status Create() {
    std::string templ = (std::filesystem::temp_directory_path() / "shl-mip-XXXXXX").string();
    if (!::mkdtemp(templ.data())) return Error{"cannot create a scratch folder in " + templ};
    path_ = templ;
    return {};
  }
  ~ScratchFolder() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  std::string File(int k) const { return path_ + "/level" + std::to_string(k) + ".exr"; }

 private:
  std::string path_;
};

// make_texture of base into a staged file that replaces path: tiled 64x64
// float, with the mode's own settings in config.
Status StagedMakeTexture(OIIO::ImageBufAlgo::MakeTextureMode mode, const OIIO::ImageBuf& base,
                         const std::string& path, OIIO::ImageSpec config, const char* what) {
  config.format = OIIO::TypeDesc::FLOAT;
  config.tile_width = config.tile_height = 64;
  return detail::WriteStaged(path, [&](const std::string& temp) -> Status {
    std::ostringstream log;
    if (!OIIO::ImageBufAlgo::make_texture(mode, base, temp, config, &log)) {
      std::string why = OIIO::geterror();
      if (why.empty()) why = log.str();
      return Error{path + ": cannot make " + what + ": " + OneLine(why)};
    }
    return {};
  });
}

// Writes base and levels (already filtered) as a tiled MIP-mapped file.
Status WriteTexture(const std::string& path, OIIO::ImageBuf& base, const std::vector<OIIO::ImageBuf>& levels,
                    const TextureMakeOptions& o) {
  ScratchFolder scratch;
  if (Status s = scratch.Create(); !s) return Error{path + ": " + s.message()};
  std::string list;
  for (size_t k = 0; k < levels.size(); ++k) {
    const std::string f = scratch.File(int(k) + 1);
    if (!levels[k].write(f, OIIO::TypeDesc::FLOAT))
      return Error{path + ": cannot write a MIP level: " + OneLine(levels[k].geterror())};
    list += (k ? ";" : "") + f;
  }
  OIIO::ImageSpec config;
  config.attribute("wrapmodes", o.swrap + "," + o.twrap);
  config.attribute("maketx:filtername", TextureFilterName(o.filter));
  if (!list.empty()) config.attribute("maketx:mipimages", list);
  return StagedMakeTexture(OIIO::ImageBufAlgo::MakeTxTexture, base, path, config, "texture");
}

FilterPtr MakeFilter(const TextureMakeOptions& o) {
  return FilterPtr(OIIO::Filter2D::create(TextureFilterName(o.filter), o.swidth, o.twidth));
}

Expected<Image> ReadPicture(const std::string& picture) {
  auto img = ReadImage(picture);
  if (!img) return img.status();
  if (Status s = CheckImage(*img, picture); !s) return s;
  return img;
}

}  // namespace

std::string TextureFilterName(std::string_view name) {
  std::string n(name);
  if (n.size() > 8 && n.rfind("Ri", 0) == 0 && n.substr(n.size() - 6) == "Filter") {
    // RiCatmullRomFilter -> catmull-rom
    std::string core = n.substr(2, n.size() - 8), out;
    for (size_t i = 0; i < core.size(); ++i) {
      char c = core[i];
      if (std::isupper(static_cast<unsigned char>(c)) && i > 0) out += '-';
      out += char(std::tolower(static_cast<unsigned char>(c)));
    }
    n = out;
  }
  if (n == "separable-catmull-rom") n = "catmull-rom";
  for (int i = 0, e = OIIO::Filter2D::num_filters(); i < e; ++i) {
    OIIO::FilterDesc fd;
    OIIO::Filter2D::get_filterdesc(i, &fd);
    if (n == fd.name) return n;
  }
  return "";
}

Status CheckTextureMakeOptions(const TextureMakeOptions& o) {
  if (!KnownWrap(o.swrap)) return Error{"unknown wrap mode '" + o.swrap + "' (black, clamp, periodic, mirror)"};
  if (!KnownWrap(o.twrap)) return Error{"unknown wrap mode '" + o.twrap + "' (black, clamp, periodic, mirror)"};
  if (TextureFilterName(o.filter).empty())
    return Error{"unknown filter '" + o.filter +
                 "' (box, triangle, gaussian, catmull-rom, sinc, mitchell, disk, blackman-harris, ...)"};
  auto width = [](float w) { return std::isfinite(w) && w > 0 && w <= 64; };
  if (!width(o.swidth) || !width(o.twidth))
    return Error{"filter widths must be in (0, 64], not " + std::to_string(o.swidth) + " " + std::to_string(o.twidth)};
  return {};
}

Status MakeTexture(const Image& image, const std::string& path, const TextureMakeOptions& o) {
  if (Status s = CheckImage(image, path); !s) return s;
  if (Status s = CheckTextureMakeOptions(o); !s) return Error{path + ": " + s.message()};
  OIIO::ImageBuf base = ToBuf(image);
  FilterPtr filter = MakeFilter(o);
  return WriteTexture(path, base, MipLevels(base, filter.get()), o);
}

Status MakeTexture(const Image& image, const std::string& path, const std::string& wrap) {
  TextureMakeOptions o;
  o.swrap = o.twrap = wrap;
  return MakeTexture(image, path, o);
}

Status MakeTextureFile(const std::string& picture, const std::string& path, const TextureMakeOptions& o) {
  auto img = ReadPicture(picture);
  if (!img) return img.status();
  return MakeTexture(*img, path, o);
}

Status MakeLatLongEnvironment(const Image& image, const std::string& path, TextureMakeOptions o) {
  o.swrap = "periodic", o.twrap = "clamp";
  return MakeTexture(image, path, o);
}

Status MakeLatLongEnvironmentFile(const std::string& picture, const std::string& path, TextureMakeOptions o) {
  auto img = ReadPicture(picture);
  if (!img) return img.status();
  return MakeLatLongEnvironment(*img, path, o);
}

Status MakeCubeFaceEnvironment(const std::array<Image, 6>& faces, const std::string& path, float fovDegrees,
                               TextureMakeOptions o) {
  static const char* kNames[6] = {"px", "nx", "py", "ny", "pz", "nz"};
  for (int f = 0; f < 6; ++f) {
    if (Status s = CheckImage(faces[f], path); !s) return s;
    if (faces[f].width != faces[f].height || faces[f].width != faces[0].width ||
        faces[f].channels != faces[0].channels)
      return Error{path + ": cube face " + kNames[f] + " is " + std::to_string(faces[f].width) + "x" +
                   std::to_string(faces[f].height) + " with " + std::to_string(faces[f].channels) +
                   " channels; the faces must be square, of one size and one channel count"};
  }
  if (!(fovDegrees >= 90 && fovDegrees < 180))
    return Error{path + ": cube face field of view must be in [90, 180), not " + std::to_string(fovDegrees)};
  o.swrap = o.twrap = "clamp";
  if (Status s = CheckTextureMakeOptions(o); !s) return Error{path + ": " + s.message()};
  // Each face's MIP chain on its own, then every level laid out 3x2.
  FilterPtr filter = MakeFilter(o);
  std::array<std::vector<OIIO::ImageBuf>, 6> chains;
  for (int f = 0; f < 6; ++f) {
    OIIO::ImageBuf base = ToBuf(faces[f]);
    chains[f] = MipLevels(base, filter.get());
    chains[f].insert(chains[f].begin(), std::move(base));
  }
  // Atlas column and row of each face: top px py pz, bottom nx ny nz.
  auto atlas = [&](size_t level) {
    const int w = chains[0][level].spec().width;
    OIIO::ImageBuf out(OIIO::ImageSpec(3 * w, 2 * w, faces[0].channels, OIIO::TypeDesc::FLOAT));
    for (int f = 0; f < 6; ++f)
      OIIO::ImageBufAlgo::paste(out, (f / 2) * w, (f % 2) * w, 0, 0, chains[f][level]);
    return out;
  };
  OIIO::ImageBuf base = atlas(0);
  // TIFF keeps no attributes of our own: the mark goes in the description.
  base.specmod().attribute("ImageDescription", CubeDescription(fovDegrees));
  std::vector<OIIO::ImageBuf> levels;
  for (size_t k = 1; k < chains[0].size(); ++k) levels.push_back(atlas(k));
  return WriteTexture(path, base, levels, o);
}

Status MakeCubeFaceEnvironmentFile(const std::array<std::string, 6>& faces, const std::string& path, float fovDegrees,
                                   TextureMakeOptions o) {
  std::array<Image, 6> images;
  for (int f = 0; f < 6; ++f) {
    auto img = ReadPicture(faces[f]);
    if (!img) return img.status();
    images[f] = std::move(*img);
  }
  return MakeCubeFaceEnvironment(images, path, fovDegrees, o);
}

Status MakeShadowFile(const std::string& picture, const std::string& path) {
  auto map = ReadDepthMap(picture);
  if (!map) return map.status();
  if (Status s = CheckImage(map->depth, path); !s) return s;
  OIIO::ImageBuf base = ToBuf(map->depth);
  base.specmod().channelnames = {"z"};
  base.specmod().attribute("worldtocamera", OIIO::TypeMatrix, map->worldToCamera.data());
  base.specmod().attribute("worldtoscreen", OIIO::TypeMatrix, map->worldToScreen.data());
  return StagedMakeTexture(OIIO::ImageBufAlgo::MakeTxShadow, base, path, OIIO::ImageSpec(), "shadow map");
}

Expected<Image> ReadTextureLevel(const std::string& path, int level) {
  if (Status s = CheckRegularFile(path); !s) return s;
  auto in = OIIO::ImageInput::open(path);
  if (!in) return Error{path + ": " + OneLine(OIIO::geterror())};
  if (level < 0 || !in->seek_subimage(0, level)) return Error{path + ": no MIP level " + std::to_string(level)};
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width > kMaxTextureSide || spec.height > kMaxTextureSide) return Error{path + ": texture too large"};
  Image img(spec.width, spec.height, spec.nchannels);
  if (!in->read_image(0, level, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
    return Error{path + ": " + OneLine(in->geterror())};
  return img;
}

Expected<std::vector<ImageInfo>> ReadTextureLevelInfo(const std::string& path) {
  if (Status s = CheckRegularFile(path); !s) return s;
  auto in = OIIO::ImageInput::open(path);
  if (!in) return Error{path + ": " + OneLine(OIIO::geterror())};
  std::vector<ImageInfo> levels;
  for (int level = 0; in->seek_subimage(0, level); ++level) {
    const OIIO::ImageSpec& spec = in->spec();
    ImageInfo info;
    info.width = spec.width, info.height = spec.height, info.channels = spec.nchannels;
    info.bitsPerSample = int(spec.format.size() * 8);
    info.floatingPoint = spec.format.is_floating_point();
    levels.push_back(info);
  }
  return levels;
}

}  // namespace shl
