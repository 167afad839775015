// shfit: inverse lighting. Estimates SH lighting from an image of a diffuse
// object with known normals (Ramamoorthi 0.4.3), either a grey ball given its
// centre and radius in pixels, or a beauty image plus a normal image.
#include <cstdio>
#include <fstream>
#include <sstream>

#include "shadeops/sh/envmap.h"
#include "shadeops/sh/fit.h"
#include "tools/common/toolmain.h"
#include "util/atomicfile.h"
#include "util/imageio.h"

namespace {

std::vector<double> ParseNumbers(const std::string& text, size_t count, const char* what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw shl::ToolError(std::string(what) + ": '" + item + "' is not a number");
    }
  }
  if (v.size() != count)
    throw shl::ToolError(std::string(what) + ": expected " + std::to_string(count) +
                         " comma-separated numbers, got '" + text + "'");
  return v;
}

// A JSON string literal's contents: quotes, backslashes and control
// characters escaped (the source names a file, which may hold any of them).
std::string JsonEscape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

std::string LightingJson(const shl::ShFitResult& r, const std::string& source) {
  std::string s = "{\n  \"bands\": " + std::to_string(r.bands) + ",\n";
  s += "  \"frame\": \"the normals' frame (camera space for --ball: +x right, +y up, +z to the viewer)\",\n";
  s += "  \"source\": \"shfit " + JsonEscape(source) + "\",\n";
  s += "  \"coefficients\": [\n";
  char buf[128];
  for (size_t i = 0; i < r.lighting.size(); ++i) {
    std::snprintf(buf, sizeof buf, "    [%.9g, %.9g, %.9g]%s\n", r.lighting[i].r, r.lighting[i].g,
                  r.lighting[i].b, i + 1 < r.lighting.size() ? "," : "");
    s += buf;
  }
  s += "  ]\n}\n";
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  shl::Tool tool("shfit",
                 "Inverse lighting: estimate SH lighting from an image of a diffuse object with known normals");
  std::string ball, ballCenter, beauty, normals, output = "-", render;
  double ballRadius = 0;
  bool unsignedNormals = false;
  shl::ShFitOptions options;
  CLI::App& app = tool.app();
  app.add_option("--ball", ball, "image of a diffuse grey ball (orthographic view)");
  app.add_option("--center", ballCenter, "ball centre in pixels: cx,cy");
  app.add_option("--radius", ballRadius, "ball radius in pixels");
  app.add_option("--image", beauty, "beauty image of a diffuse object");
  app.add_option("--normals", normals, "normal image matching --image (signed floats)");
  app.add_flag("--unsigned-normals", unsignedNormals, "normals are stored as (n+1)/2 (8-bit maps)");
  app.add_option("--bands", options.bands, "SH bands to fit (3 = 9 coefficients per colour)")
      ->capture_default_str();
  app.add_option("--albedo", options.albedo, "diffuse albedo of the object")->capture_default_str();
  app.add_option("--robust", options.robustScale,
                 "Cauchy loss scale relative to the median radiance (0 = least squares)")
      ->capture_default_str();
  app.add_option("--prior", options.priorWeight, "Tikhonov prior weight on bands above 2")
      ->capture_default_str();
  app.add_option("--nonneg", options.nonNegativeWeight, "penalty weight on negative radiance")
      ->capture_default_str();
  app.add_option("--max-observations", options.maxObservations, "subsample above this many pixels")
      ->capture_default_str();
  app.add_option("-o,--output", output, "JSON file of lighting coefficients ('-' = stdout)")
      ->capture_default_str();
  app.add_option("--render", render, "also write the fitted lighting as a lat-long image (EXR)");
  return tool.Run(argc, argv, [&] {
    std::vector<shl::ShFitObservation> obs;
    std::string source;
    if (!ball.empty()) {
      if (!beauty.empty()) throw shl::ToolError("give either --ball or --image/--normals, not both");
      if (ballCenter.empty() || ballRadius <= 0)
        throw shl::ToolError("--ball needs --center cx,cy and --radius r");
      auto c = ParseNumbers(ballCenter, 2, "--center");
      shl::Image img = shl::Require(shl::ReadImage(ball));
      auto o = shl::ObservationsFromBall(img, c[0], c[1], ballRadius);
      if (!o) throw shl::ToolError(ball + ": " + o.message());
      obs = std::move(*o);
      source = "--ball " + ball;
    } else if (!beauty.empty()) {
      if (normals.empty()) throw shl::ToolError("--image needs --normals");
      shl::Image b = shl::Require(shl::ReadImage(beauty));
      shl::Image n = shl::Require(shl::ReadImage(normals));
      auto o = shl::ObservationsFromNormalMap(b, n, unsignedNormals);
      if (!o) throw shl::ToolError(beauty + ": " + o.message());
      obs = std::move(*o);
      source = "--image " + beauty;
    } else {
      throw shl::ToolError("nothing to fit: give --ball IMAGE or --image IMAGE --normals IMAGE");
    }
    shl::ShFitResult r = shl::Require(shl::ShFitLighting(obs, options));
    std::fprintf(stderr, "shfit: %d observations, %d iterations, rms residual %.4g\n", r.observations,
                 r.iterations, r.rmsResidual);
    const std::string json = LightingJson(r, source);
    // The JSON is committed last: a failing --render leaves no JSON behind.
    shl::AtomicFile f;
    if (output != "-") shl::Require(f.Open(output));
    if (!render.empty()) {
      shl::ShRgb sh{r.bands, r.lighting};
      shl::Require(shl::WriteImage(render, shl::Require(shl::RenderLatLong(sh, 256))));
    }
    if (output == "-") {
      std::fputs(json.c_str(), stdout);
    } else {
      shl::Require(f.Write(json.data(), json.size()));
      shl::Require(f.Commit());
    }
    return 0;
  });
}
