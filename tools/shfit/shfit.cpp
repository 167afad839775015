// shfit: inverse lighting. Estimates SH lighting from an image of a diffuse
// object with known normals (Ramamoorthi 0.4.3), either a grey ball given its
// centre and radius in pixels, or a beauty image plus a normal image.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "shadeops/sh/envmap.h"
#include "shadeops/sh/fit.h"
#include "tools/common/toolmain.h"
#include "util/atomicfile.h"
#include "util/filecheck.h"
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

// How the lighting's frame relates to the ball / normal image, recorded in
// the JSON so readers can tell camera-frame from map-frame lighting.
struct FrameChoice {
  bool map = false;
  std::string up = "y";
  double rotateDegrees = 0;
};

std::string LightingJson(const shl::ShFitResult& r, const std::string& source,
                         const FrameChoice& frame) {
  std::string s = "{\n  \"bands\": " + std::to_string(r.bands) + ",\n";
  char buf[160];
  if (frame.map) {
    std::snprintf(buf, sizeof buf, "%.9g", frame.rotateDegrees);
    s += "  \"frame\": \"map\",\n  \"map_up\": \"" + frame.up + "\",\n  \"rotate_degrees\": " +
         buf + ",\n";
    s += "  \"frame_note\": \"z-up lat-long map frame of shenv and shrelight sh: (normals' +" +
         frame.up + " is map +z, then turned about +z)\",\n";
  } else {
    s += "  \"frame\": \"camera\",\n";
    s += "  \"frame_note\": \"the normals' frame (for --ball the camera: +x right, +y up, +z to the "
         "viewer); refit with --frame map for shrelight\",\n";
  }
  s += "  \"source\": \"shfit " + JsonEscape(source) + "\",\n";
  s += "  \"coefficients\": [\n";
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
  std::string frameName = "camera", layoutName = "thesis";
  FrameChoice frame;
  app.add_option("--frame", frameName,
                 "frame of the written lighting: camera (the normals' frame) or map (z-up "
                 "lat-long frame of shenv / shrelight sh:)")
      ->capture_default_str();
  CLI::Option* upOption =
      app.add_option("--map-up", frame.up,
                     "with --frame map: the normals' axis that is the map's zenith, as shrelight "
                     "--map-up (y: level photo of a ball, the camera faces map +y; z: photo from "
                     "straight above, or z-up world normals)")
          ->capture_default_str();
  CLI::Option* rotateOption =
      app.add_option("--rotate", frame.rotateDegrees,
                     "with --frame map: then turn the lighting by this many degrees about map +z "
                     "(same sense as shrelight env:MAP:DEGREES)")
          ->capture_default_str();
  app.add_option("--layout", layoutName, "lat-long layout of --render: thesis or blender (as shenv)")
      ->capture_default_str();
  return tool.Run(argc, argv, [&] {
    if (frameName != "camera" && frameName != "map")
      throw shl::ToolError("--frame: '" + frameName + "' is not one of camera, map");
    frame.map = frameName == "map";
    if (!frame.map && (upOption->count() || rotateOption->count()))
      throw shl::ToolError("--map-up and --rotate need --frame map");
    if (frame.up != "y" && frame.up != "z")
      throw shl::ToolError("--map-up: '" + frame.up + "' is not one of y, z");
    if (!std::isfinite(frame.rotateDegrees))
      throw shl::ToolError("--rotate: not a finite number of degrees");
    const shl::LatLongLayout layout = shl::Require(shl::ParseLatLongLayout(layoutName));
    for (const std::string* in : {&ball, &beauty, &normals})
      for (const std::string* out : {&output, &render})
        if (!in->empty() && !out->empty() && *out != "-") shl::Require(shl::CheckNotSameFile(*in, *out));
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
    if (frame.map)
      shl::Require(shl::ShFitRotateLighting(
          r, shl::ShFitFrameToMap(frame.up == "y" ? shl::ShUpAxis::Y : shl::ShUpAxis::Z,
                                  frame.rotateDegrees)));
    const std::string json = LightingJson(r, source, frame);
    // The JSON is committed last: a failing --render leaves no JSON behind.
    shl::AtomicFile f;
    if (output != "-") shl::Require(f.Open(output));
    if (!render.empty()) {
      shl::ShRgb sh{r.bands, r.lighting};
      shl::Require(shl::WriteImage(render, shl::Require(shl::RenderLatLong(sh, 256, layout))));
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
