// shtxmake: texture files for shrender's texture(), environment() and
// shadow(), in the manner of PRMan's txmake and OpenImageIO's maketx:
//   shtxmake -mode periodic -filter gaussian -width 2 wood.tif wood.tx
//   shtxmake -envlatl sky.exr sky.env
//   shtxmake -envcube px.tif nx.tif py.tif ny.tif pz.tif nz.tif room.env
//   shtxmake -shadow light.z.exr light.shd
// Tiled, MIP-mapped files through util/maketexture.h (OpenImageIO's
// make_texture); the output is written atomically, never half.
#include <array>
#include <string>
#include <vector>

#include "tools/common/singledash.h"
#include "tools/common/toolmain.h"
#include "util/maketexture.h"

int main(int argc, char** argv) {
  using namespace shl;
  Tool tool("shtxmake", "Make tiled, MIP-mapped textures, environment maps and shadow maps");
  std::vector<std::string> files;
  std::string mode, smode, tmode, filter = "box";
  float width = 0, swidth = 0, twidth = 0, fov = 90;
  bool envlatl = false, envcube = false, shadow = false;
  CLI::App& app = tool.app();
  app.add_option("files", files, "IN OUT (-envcube: PX NX PY NY PZ NZ OUT)")->required()->expected(2, 7);
  const auto wraps = CLI::IsMember({"black", "clamp", "periodic", "mirror"});
  app.add_option("--mode", mode, "wrap mode in s and t: black, clamp, periodic, mirror (default black)")->check(wraps);
  app.add_option("--smode", smode, "wrap mode in s (overrides --mode)")->check(wraps);
  app.add_option("--tmode", tmode, "wrap mode in t (overrides --mode)")->check(wraps);
  app.add_option("--filter", filter, "filter making the MIP levels: box, triangle, gaussian, catmull-rom, sinc, "
                                     "mitchell, disk, blackman-harris, lanczos3, bspline, ...")
      ->capture_default_str();
  app.add_option("--width", width, "filter width in s and t, in texels of the level made (default 1)")
      ->check(InRange(1e-3, 64));
  app.add_option("--swidth", swidth, "filter width in s (overrides --width)")->check(InRange(1e-3, 64));
  app.add_option("--twidth", twidth, "filter width in t (overrides --width)")->check(InRange(1e-3, 64));
  app.add_flag("--envlatl", envlatl, "a lat-long environment map (s periodic, t clamped)");
  app.add_flag("--envcube", envcube, "a cube-face environment map from six faces px nx py ny pz nz");
  app.add_option("--fov", fov, "field of view of the cube faces in degrees")->capture_default_str()->check(InRange(90, 179.9));
  app.add_flag("--shadow", shadow, "a shadow map from a depth map (float z with worldtocamera/worldtoscreen)");
  app.footer("Options also take one dash (-mode periodic), as txmake's do.");
  SingleDashArgs args(argc, argv,
                      {"mode", "smode", "tmode", "filter", "width", "swidth", "twidth", "envlatl", "envcube", "fov",
                       "shadow"});
  return tool.Run(args.argc(), args.argv(), [&] {
    if (int(envlatl) + int(envcube) + int(shadow) > 1)
      throw UsageError("-envlatl, -envcube and -shadow exclude each other");
    const size_t want = envcube ? 7 : 2;
    if (files.size() != want)
      throw UsageError(envcube ? "-envcube takes six faces (px nx py ny pz nz) and an output"
                               : "expected an input and an output file");
    TextureMakeOptions o;
    o.swrap = !smode.empty() ? smode : !mode.empty() ? mode : "black";
    o.twrap = !tmode.empty() ? tmode : !mode.empty() ? mode : "black";
    o.filter = filter;
    o.swidth = swidth > 0 ? swidth : width > 0 ? width : 1;
    o.twidth = twidth > 0 ? twidth : width > 0 ? width : 1;
    if (TextureFilterName(filter).empty()) throw UsageError("--filter: unknown filter '" + filter + "'");
    if ((envlatl || envcube || shadow) && (!mode.empty() || !smode.empty() || !tmode.empty()))
      throw UsageError("wrap modes are fixed for environment and shadow maps");
    const std::string& out = files.back();
    const char* kind = "texture";
    if (shadow) {
      Require(MakeShadowFile(files[0], out));
      kind = "shadow map";
    } else if (envcube) {
      Require(MakeCubeFaceEnvironmentFile({files[0], files[1], files[2], files[3], files[4], files[5]}, out, fov, o));
      kind = "cube-face environment";
    } else if (envlatl) {
      Require(MakeLatLongEnvironmentFile(files[0], out, o));
      kind = "lat-long environment";
    } else {
      Require(MakeTextureFile(files[0], out, o));
    }
    // What was made (nothing more to say of an output written through, such
    // as /dev/null).
    auto levels = ReadTextureLevelInfo(out);
    if (levels && !levels->empty())
      tool.Summary("%s: %s, %dx%d, %d channel(s), %zu MIP level(s)\n", out.c_str(), kind, (*levels)[0].width,
                   (*levels)[0].height, (*levels)[0].channels, levels->size());
    return 0;
  });
}
