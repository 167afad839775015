// Filtered texture lookups through OpenImageIO's TextureSystem: one instance
// per process with a bounded tile cache, shared by every thread (part of the
// shl_imageio boundary; nothing else includes OpenImageIO).
//
//   auto tex = TextureFile::Open("wood.tx");           // Expected<TextureFile>
//   TextureLookupOptions opt;                          // blur, width, fill, ...
//   float rgb[3];
//   tex->Lookup(opt, s, t, dsdx, dtdx, dsdy, dtdy, 3, rgb);
//
// Coordinates follow RenderMan: s to the right, t down, (0,0) the top-left
// corner of the image, texel centres at ((x+0.5)/w, (y+0.5)/h). Any image
// OpenImageIO reads can be looked up; tiled MIP-mapped files (MakeTexture)
// filter large footprints correctly, plain images use their one level.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "util/error.h"
#include "util/imageio.h"

namespace shl {

namespace detail {
class NativeTexture;  // util/nativetexture.h
}

enum class TextureWrap { Default, Black, Clamp, Periodic, Mirror };
// RenderMan's wrap-mode names (texture() options, MakeTexture, a texture
// file's "wrapmodes"): false for any other name, *w unchanged.
inline bool ParseTextureWrap(std::string_view name, TextureWrap* w) {
  if (name == "black") *w = TextureWrap::Black;
  else if (name == "clamp") *w = TextureWrap::Clamp;
  else if (name == "periodic") *w = TextureWrap::Periodic;
  else if (name == "mirror") *w = TextureWrap::Mirror;
  else return false;
  return true;
}
enum class TextureInterp { Smart, Closest, Bilinear, Bicubic };

struct TextureLookupOptions {
  int firstChannel = 0;
  float sblur = 0, tblur = 0;    // extra blur, as a fraction of the image
  float swidth = 1, twidth = 1;  // multipliers of the footprint
  float fill = 0;                // value of channels the file does not have
  TextureWrap swrap = TextureWrap::Default, twrap = TextureWrap::Default;
  TextureInterp interp = TextureInterp::Smart;
  bool mip = true;   // false: finest level only
  bool lerp = true;  // false: the one nearest MIP level, no blend of two
};

// A handle into the shared texture system. Cheap to copy; valid for the life
// of the process (handles are never freed, like OIIO's own).
class TextureFile {
 public:
  // Fails with "path: reason" when the file is missing or unreadable.
  static Expected<TextureFile> Open(const std::string& path);

  const std::string& path() const { return path_; }
  int channels() const { return channels_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // The field of view in degrees of a cube-face environment made by
  // MakeCubeFaceEnvironment (util/maketexture.h); 0 for any other file.
  float cubeFov() const { return cubeFov_; }

  // Filtered lookup of nchannels channels from opt.firstChannel over the
  // parallelogram spanned by (dsdx, dtdx) and (dsdy, dtdy) around (s, t).
  // Channels the file does not have get opt.fill, except that a one-channel
  // file gives its value in every channel. Returns false (result filled
  // with opt.fill) on a read error.
  bool Lookup(const TextureLookupOptions& opt, float s, float t, float dsdx, float dtdx, float dsdy,
              float dtdy, int nchannels, float* result) const;

 private:
  std::string path_;
  void* handle_ = nullptr;  // OIIO::TextureSystem::TextureHandle
  // Set instead of handle_ for a file shl_imageio reads itself
  // (util/nativetexture.h); such lookups never load OpenImageIO.
  const detail::NativeTexture* native_ = nullptr;
  int channels_ = 0, width_ = 0, height_ = 0;
  float cubeFov_ = 0;
};

// Bounds the memory of the shared tile cache (default 256 MB).
void SetTextureCacheMB(float megabytes);
// Forgets what the cache holds about a file (call after rewriting it), or
// about every file.
void InvalidateTexture(const std::string& path);
void InvalidateAllTextures();

// Writes a tiled, MIP-mapped texture (OpenImageIO's make_texture) from an
// image, levels box-filtered. wrap is stored as the file's default wrap mode
// ("black", "clamp", "periodic", "mirror"). Atomic. util/maketexture.h has
// the other filters and the environment and shadow maps.
Status MakeTexture(const Image& image, const std::string& path, const std::string& wrap = "black");

// A depth map for shadow(): camera-space z of the nearest surface per pixel
// and the light's matrices (RenderMan row-vector convention, p' = p * M).
struct DepthMap {
  Image depth;                       // 1 channel
  std::array<float, 16> worldToCamera{};
  std::array<float, 16> worldToScreen{};  // to [-1,1]^2 screen before the divide
};
// Stored as a float EXR (.exr) or TIFF (any other name: "shadow.z", .tif,
// .tx) with OpenImageIO's standard "worldtocamera" and "worldtoscreen"
// matrices. Atomic.
Status WriteDepthMap(const std::string& path, const DepthMap& map);
// Fails when the file has no matrices or more than one channel.
Expected<DepthMap> ReadDepthMap(const std::string& path);

// Occlusion maps (Aqsis' and PRMan's multi-view shadow maps): one depth map
// per view, rendered from directions around the scene. Written as the
// subimages of one float TIFF (EXR for .exr), each with its own matrices;
// `Display "shadow" ... "float append" [1]` adds a view per frame. Read:
// every subimage, and every MIP level of the first subimage that has the
// first level's size (Aqsis stores its views as a tiled file's directories,
// which OpenImageIO presents as levels). A plain depth map or shadow map is
// a one-view map (its smaller MIP levels are not views). Atomic.
Status WriteDepthMapViews(const std::string& path, const std::vector<DepthMap>& views);
Expected<std::vector<DepthMap>> ReadDepthMapViews(const std::string& path);

}  // namespace shl
