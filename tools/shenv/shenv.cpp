// shenv: projects a lat-long HDR environment map onto RGB spherical harmonics
// and writes the coefficients as JSON
// ({"bands":B,"frame":"map","coefficients":[[r,g,b],...]}; the frame is the
// z-up map frame whatever --layout says, as shfit --frame map writes it),
// optionally the irradiance environment map (Ramamoorthi 0.4.4: the map
// convolved with the clamped cosine) and the band-limited reconstruction, so
// the ringing of a given band count and window can be seen.
#include <cstdio>
#include <string>

#include "shadeops/sh/envmap.h"
#include "tools/common/toolmain.h"
#include "util/atomicfile.h"
#include "util/filecheck.h"

namespace {

using namespace shl;

std::string CoefficientsJson(const ShRgb& sh) {
  std::string s = "{\"bands\":" + std::to_string(sh.bands) + ",\"frame\":\"map\",\"coefficients\":[";
  char buf[128];
  for (size_t i = 0; i < sh.coefficients.size(); ++i) {
    const Vec3& c = sh.coefficients[i];
    std::snprintf(buf, sizeof buf, "%s\n[%.9g,%.9g,%.9g]", i ? "," : "", c.x, c.y, c.z);
    s += buf;
  }
  return s + "\n]}\n";
}

}  // namespace

int main(int argc, char** argv) {
  shl::Tool tool("shenv", "Project a lat-long environment map onto RGB spherical harmonics");
  std::string input, jsonPath, irradiancePath, reconstructionPath, windowName = "none",
              layoutName = "thesis";
  int bands = 3, width = 0;
  auto& app = tool.app();
  app.add_option("map", input, "lat-long (equirectangular, 2:1) HDR map: .exr, .hdr, ...")->required();
  app.add_option("-b,--bands", bands, "number of SH bands (coefficients = bands^2)")
      ->check(InRange(1, kShMaxBands));
  app.add_option("-w,--window", windowName, "ringing window: none, hanning, lanczos");
  app.add_option("--layout", layoutName,
                 "map layout: thesis (phi = 2pi u) or blender (phi = pi - 2pi u)");
  app.add_option("-o,--json", jsonPath, "write coefficients as JSON here (default: stdout)");
  app.add_option("--irradiance", irradiancePath, "write the irradiance environment map image");
  app.add_option("--reconstruction", reconstructionPath, "write the SH reconstruction image");
  app.add_option("--width", width, "width of written images (default: the input's width)")
      ->check(InRange(2, 16384));
  app.footer(
      "Map layout: z up, row 0 at +z; thesis: column 0 at phi = 0 (+x), phi growing with x\n"
      "(the thesis' spherical coordinates); blender: the centre column faces +x, phi\n"
      "decreasing with x. Coefficients use the thesis' real SH basis, z up.");
  return tool.Run(argc, argv, [&] {
    const ShWindow window = RequireOption(ParseShWindow(windowName));
    const LatLongLayout layout = RequireOption(ParseLatLongLayout(layoutName));
    if (width % 2) throw UsageError("--width must be even");
    for (const std::string* out : {&jsonPath, &irradiancePath, &reconstructionPath})
      if (!out->empty()) Require(CheckNotSameFile(input, *out));
    const Image map = Require(ReadImage(input));
    const ShRgb sh = Require(ProjectLatLong(map, bands, window, input, layout));
    if (width == 0) width = map.width;
    if (width % 2)
      throw ToolError(input + ": the map is " + std::to_string(width) + " pixels wide; give an even --width");
    const std::string json = CoefficientsJson(sh);
    // The JSON is committed last: a failing image write leaves no JSON behind.
    AtomicFile out;
    if (!jsonPath.empty()) Require(out.Open(jsonPath));
    if (!reconstructionPath.empty())
      Require(WriteImage(reconstructionPath,
                         Require(RenderLatLong(sh, width, layout, input + ": reconstruction"))));
    if (!irradiancePath.empty()) {
      const ShRgb irr = Require(ShIrradianceRgb(sh, input));
      Require(WriteImage(irradiancePath, Require(RenderLatLong(irr, width, layout, input + ": irradiance"))));
    }
    if (jsonPath.empty()) {
      std::fwrite(json.data(), 1, json.size(), stdout);
    } else {
      Require(out.Write(json.data(), json.size()));
      Require(out.Commit());
    }
    tool.SetResultOnStdout(jsonPath.empty());
    tool.Summary("shenv: %s: %dx%d -> %d bands (%d coefficients), window %s\n", input.c_str(), map.width,
                 map.height, bands, ShCoefficientCount(bands), windowName.c_str());
    return 0;
  });
}
