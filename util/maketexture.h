// Making texture files: tiled, MIP-mapped TIFF (or OpenEXR) through
// OpenImageIO's make_texture, for RenderMan's MakeTexture,
// MakeLatLongEnvironment, MakeCubeFaceEnvironment and MakeShadow (the
// renderer's requests and the shtxmake tool both come here).
//
//   TextureMakeOptions o;             // RenderMan's arguments
//   o.swrap = o.twrap = "periodic";
//   o.filter = "gaussian", o.swidth = o.twidth = 2;
//   Status s = MakeTextureFile("wood.tif", "wood.tx", o);
//
// The MIP levels are made here, each from the one before with the named
// filter at the given widths (in texels of the level being made), and handed
// to make_texture, which writes them as they are: OpenImageIO's own level
// making has no filter widths. All writes are atomic.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "util/error.h"
#include "util/imageio.h"

namespace shl {

struct TextureMakeOptions {
  std::string swrap = "black", twrap = "black";  // black, clamp, periodic, mirror
  std::string filter = "box";                    // see TextureFilterName
  float swidth = 1, twidth = 1;                  // in texels of the level being made
};

// The OpenImageIO filter for a RenderMan filter name (box, triangle,
// gaussian, catmull-rom, separable-catmull-rom, sinc, mitchell, disk,
// blackman-harris, bessel is not known, and their RiXxxFilter spellings) or
// an OpenImageIO name (lanczos3, bspline, ...); "" when unknown.
std::string TextureFilterName(std::string_view name);
// Fails naming the first wrap mode, filter or width that is not acceptable.
Status CheckTextureMakeOptions(const TextureMakeOptions& options);

// A plain texture ("textureformat" "Plain Texture").
Status MakeTexture(const Image& image, const std::string& path, const TextureMakeOptions& options);
Status MakeTextureFile(const std::string& picture, const std::string& path, const TextureMakeOptions& options);

// A lat-long environment in RenderMan's layout (docs/sl-services.md): s
// periodic, t clamped whatever the options say.
Status MakeLatLongEnvironment(const Image& image, const std::string& path, TextureMakeOptions options);
Status MakeLatLongEnvironmentFile(const std::string& picture, const std::string& path, TextureMakeOptions options);

// A cube-face environment from six square faces of one size in RenderMan's
// order px nx py ny pz nz, each as seen by a left-handed camera at the
// centre looking along the axis (up +y for the x and z faces, -z for py, +z
// for ny) with a field of view of fovDegrees (90 for faces that just meet).
// Stored as one texture of 3x2 faces (top row px py pz, bottom row nx ny
// nz) whose every MIP level is made face by face (no colour bleeds across
// faces), marked "shl:cubefov=<fov>" in its ImageDescription.
enum CubeFace { kCubePx, kCubeNx, kCubePy, kCubeNy, kCubePz, kCubeNz };
Status MakeCubeFaceEnvironment(const std::array<Image, 6>& faces, const std::string& path, float fovDegrees,
                               TextureMakeOptions options);
// The ImageDescription of a cube-face map, and its field of view read back
// from one (0 when the description has no valid mark).
std::string CubeDescription(float fovDegrees);
float CubeFovFromDescription(const std::string& description);
Status MakeCubeFaceEnvironmentFile(const std::array<std::string, 6>& faces, const std::string& path,
                                   float fovDegrees, TextureMakeOptions options);

// A shadow map from a depth map (util/texture.h: one float channel with the
// "worldtocamera"/"worldtoscreen" matrices, as a zfile or shadow display
// writes it): tiled float, one level, the matrices kept.
Status MakeShadowFile(const std::string& picture, const std::string& path);

// One MIP level of a texture file (0 the finest), for checking what was
// made; fails when the file has no such level.
Expected<Image> ReadTextureLevel(const std::string& path, int level);
// The size of every MIP level of a texture file, finest first (headers only).
Expected<std::vector<ImageInfo>> ReadTextureLevelInfo(const std::string& path);

}  // namespace shl
