// shrender: renders RIB files with the Reyes renderer of renderer/reyes/,
// like prman or aqsis: `shrender scene.rib`, or `-` for standard input.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "renderer/reyes/renderer.h"
#include "renderer/ri/frontend.h"
#include "tools/common/toolmain.h"

namespace {

namespace fs = std::filesystem;

// Standard shaders: compiled ones of the build or the installation first,
// then the sources (compiled on first use).
std::string StandardShaderPath() {
  std::string path;
  for (const char* d : {SHL_BUILD_SHADER_DIR, SHL_INSTALL_SHADER_DIR, SHL_SOURCE_SHADER_DIR,
                        SHL_INSTALL_SHADER_SOURCE_DIR}) {
    std::error_code ec;
    if (fs::is_directory(d, ec)) path += (path.empty() ? "" : ":") + std::string(d);
  }
  return path.empty() ? "." : path;
}

}  // namespace

int main(int argc, char** argv) {
  shl::Tool tool("shrender", "Render RIB files (ASCII, binary or gzip; '-' reads standard input)");
  std::vector<std::string> inputs;
  std::string res, displayOverride;
  std::vector<float> crop;
  auto& app = tool.app();
  app.add_option("inputs", inputs, "RIB files, or - for standard input")->required();
  app.add_option("--res", res, "override Format: WxH pixels");
  app.add_option("--crop", crop, "override CropWindow: x0 x1 y0 y1 (fractions of the image)")->expected(4);
  app.add_option("--display-override", displayOverride, "write the primary display to this file instead");
  bool stats = false;
  app.add_flag("--stats", stats, "print per-frame statistics (primitives, splits, grids, micropolygons, times)");
  return tool.Run(argc, argv, [&] {
    shl::reyes::RendererConfig config;
    config.standardShaderPath = StandardShaderPath();
    config.displayOverride = displayOverride;
    if (!res.empty()) {
      int w = 0, h = 0;
      char x = 0, extra = 0;
      std::istringstream in(res);
      if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> extra) || w <= 0 || h <= 0 || w > 65536 ||
          h > 65536)
        throw CLI::ValidationError("--res", "expected WxH with 1..65536 pixels per side, got '" + res + "'");
      config.xRes = w, config.yRes = h;
    }
    if (!crop.empty()) {
      if (!(crop[0] >= 0 && crop[0] < crop[1] && crop[1] <= 1 && crop[2] >= 0 && crop[2] < crop[3] && crop[3] <= 1))
        throw CLI::ValidationError("--crop", "expected 0 <= x0 < x1 <= 1 and 0 <= y0 < y1 <= 1");
      config.cropSet = true;
      std::copy(crop.begin(), crop.end(), config.crop);
    }
    int failures = 0;
    for (const std::string& input : inputs) {
      config.ribDir = input == "-" ? "." : fs::path(input).parent_path().string();
      if (config.ribDir.empty()) config.ribDir = ".";
      shl::ri::Frontend* parsing = nullptr;
      config.frameAllowed = [&parsing] { return parsing && parsing->ErrorCount() == 0; };
      shl::reyes::Renderer renderer(config);
      shl::ri::Frontend frontend(renderer);
      parsing = &frontend;
      frontend.ParseFile(input, shl::SourceLocation{});  // "-" streams standard input
      frontend.Finish();
      if (!frontend.Result().ok()) {
        // Each error was reported as it was found; more than one gets a count.
        if (frontend.ErrorCount() > 1)
          std::cerr << "shrender: " << input << ": " << frontend.ErrorCount() << " errors, nothing rendered\n";
        ++failures;
        continue;
      }
      if (!renderer.Result().ok()) {
        ++failures;
        continue;
      }
      if (renderer.Frames().empty()) {
        std::cerr << "shrender: " << input << ": no WorldBegin/WorldEnd, nothing rendered\n";
        ++failures;
        continue;
      }
      for (const auto& f : renderer.Frames()) {
        for (const std::string& w : f.written) tool.Summary("shrender: wrote %s\n", w.c_str());
        if (stats)  // asked for, so printed even with -q
          std::printf("shrender: frame %d: %lld primitives, %lld splits, %lld pieces culled, %lld grids shaded, "
                      "%lld micropolygons; render %.3f s, write %.3f s\n",
                      f.frame, (long long)f.primitives, (long long)f.splits, (long long)f.culled,
                      (long long)f.grids, (long long)f.micropolygons, f.renderSeconds, f.writeSeconds);
      }
    }
    return failures ? 1 : 0;
  });
}
