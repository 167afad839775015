// shrender: renders RIB files with the Reyes renderer of renderer/reyes/,
// like prman or aqsis: `shrender scene.rib`, or `-` for standard input.
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "renderer/reyes/renderer.h"
#include "renderer/ri/frontend.h"
#include "renderer/ri/writer.h"
#include "tools/common/toolmain.h"
#include "util/progress.h"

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

// --frames A-B or N: the frames (FrameBegin numbers) to render.
shl::reyes::FrameSelection ParseFrames(const std::string& text) {
  shl::reyes::FrameSelection f;
  const size_t dash = text.find('-', 1);
  auto number = [&](const std::string& part, int* out) {
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(part.c_str(), &end, 10);
    if (part.empty() || *end != '\0' || errno || v < INT_MIN || v > INT_MAX) return false;
    *out = int(v);
    return true;
  };
  const bool ok = dash == std::string::npos
                      ? number(text, &f.first) && number(text, &f.last)
                      : number(text.substr(0, dash), &f.first) && number(text.substr(dash + 1), &f.last);
  if (!ok || f.first > f.last)
    throw shl::UsageError("--frames: expected A-B (A <= B) or N, got '" + text + "'");
  return f;
}

// Takes the Option requests of a RIB snippet, typed by the front end's
// dictionary like the file's own.
class OptionRecorder final : public shl::ri::GenericTarget {
 public:
  std::vector<shl::reyes::OptionOverride> options;
  void Request(const shl::ri::RiRequest& r) override {
    if (r.id == shl::ri::RequestId::Option && !r.args.empty()) options.push_back({r.args[0].s, r.params});
  }
};

// -D category:name=value[,value...]: Option "category" "name" [values].
// Values that read as numbers are numbers, others strings; the name may
// carry a type ("user:float gain=2") as an inline declaration would.
shl::reyes::OptionOverride ParseDefine(const std::string& text) {
  const size_t colon = text.find(':'), equals = text.find('=');
  if (colon == std::string::npos || equals == std::string::npos || colon == 0 || colon + 1 >= equals)
    throw shl::UsageError("-D: expected category:name=value (for example limits:bucketsize=32,32), got '" + text + "'");
  std::string rib = "Option " + shl::ri::QuotedRibString(text.substr(0, colon)) + " " + shl::ri::QuotedRibString(text.substr(colon + 1, equals - colon - 1)) + " [";
  std::string values = text.substr(equals + 1);
  for (char& c : values)
    if (c == ',') c = ' ';
  std::istringstream in(values);
  std::string v;
  int count = 0;
  while (in >> v) {
    char* end = nullptr;
    (void)std::strtod(v.c_str(), &end);
    rib += " " + (*end == '\0' ? v : shl::ri::QuotedRibString(v));
    ++count;
  }
  if (count == 0) throw shl::UsageError("-D " + text + ": no value");
  rib += " ]\n";
  OptionRecorder recorder;
  shl::ri::Frontend frontend(recorder);
  frontend.ParseBuffer(rib, "-D " + text);  // problems are reported with this name
  frontend.Finish();
  if (frontend.ErrorCount() > 0 || recorder.options.size() != 1)
    throw shl::UsageError("-D " + text + ": not a valid RIB option");
  return recorder.options[0];
}

std::string Megabytes(int64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MB", double(bytes) / (1 << 20));
  return buf;
}

// The end-of-frame statistics: counts, wall time per stage, thread time per
// phase of the hider, peak memory.
void PrintStats(const shl::reyes::FrameReport& f) {
  const shl::reyes::FrameStats& s = f.stats;
  std::printf("shrender: frame %d: %lld primitives, %lld splits, %lld pieces culled, %lld grids shaded, "
              "%lld micropolygons, %lld samples, %lld fragments\n",
              f.frame, (long long)f.primitives, (long long)f.splits, (long long)f.culled, (long long)f.grids,
              (long long)f.micropolygons, (long long)s.samples, (long long)s.fragments);
  std::printf("shrender: frame %d: wall: parse %.3f s, render %.3f s, write %.3f s; peak memory %s\n", f.frame,
              s.parseSeconds, s.renderSeconds, s.writeSeconds, Megabytes(s.peakBytes).c_str());
  std::printf("shrender: frame %d: threads: bound/split %.3f s, dice %.3f s, shade %.3f s, sample %.3f s, "
              "filter %.3f s\n",
              f.frame, s.splitSeconds, s.diceSeconds, s.shadeSeconds, s.sampleSeconds, s.filterSeconds);
  if (s.rayTriangles > 0)
    std::printf("shrender: frame %d: ray tracing: %lld triangles, built in %.3f s, %s; %lld rays traced\n", f.frame,
                (long long)s.rayTriangles, s.rayBuildSeconds, Megabytes(s.rayBytes).c_str(), (long long)s.rays);
  if (s.rayInstances > 0)
    std::printf("shrender: frame %d: ray tracing: %lld object instances of %lld prototypes (their triangles once)\n",
                f.frame, (long long)s.rayInstances, (long long)s.rayPrototypes);
  if (s.textureMemory > 0)
    std::printf("shrender: frame %d: textures: %lld files opened, %lld tiles read (%s) in %.3f s; cache holds %s\n",
                f.frame, (long long)s.textureFiles, (long long)s.textureTiles, Megabytes(s.textureBytesRead).c_str(),
                s.textureSeconds, Megabytes(s.textureMemory).c_str());
  std::fflush(stdout);
}

// Percent of a frame's buckets on stderr, on a terminal only (ProgressBar
// draws nothing into pipes and files, nor with -q).
class FrameProgress {
 public:
  void operator()(int frame, int64_t done, int64_t total) {
    if (done == 0) {  // before the first bucket, on the parsing thread
      bar_ = std::make_unique<shl::ProgressBar>("frame " + std::to_string(frame), uint64_t(total));
      return;
    }
    if (bar_) bar_->Update(uint64_t(done));
  }
  void End() { bar_.reset(); }

 private:
  std::unique_ptr<shl::ProgressBar> bar_;
};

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
  app.add_option("--display-override", displayOverride, "write the primary display to this file instead (not depth maps of shadow passes)");
  std::string outputDir;
  app.add_option("--output-dir", outputDir,
                 "write displays with relative names under this folder (a farm tile's files; see docs/farm.md)");
  bool exrFloat = false;
  app.add_flag("--exr-float", exrFloat,
               "write EXR displays as 32-bit float, never half (farm tiles: the merge picks half or float for the "
               "whole frame)");
  bool stats = false;
  app.add_flag("--stats", stats,
               "print per-frame statistics (counts, time per phase, peak memory); also Option \"statistics\" "
               "\"endofframe\" [1]");
  std::string frames;
  app.add_option("--frames", frames, "render only frames A-B (or N) of FrameBegin's numbers");
  std::vector<std::string> defines;
  app.add_option("-D", defines, "override a RIB option: category:name=value[,value] (-D limits:bucketsize=32,32)")
      ->allow_extra_args(false);
  return tool.Run(argc, argv, [&] {
    shl::reyes::RendererConfig config;
    if (!frames.empty()) config.frames = ParseFrames(frames);
    for (const std::string& d : defines) config.optionOverrides.push_back(ParseDefine(d));
    FrameProgress progress;
    config.progress = [&progress](int frame, int64_t done, int64_t total) { progress(frame, done, total); };
    config.standardShaderPath = StandardShaderPath();
    config.displayOverride = displayOverride;
    config.outputDir = outputDir;
    config.exrFullFloat = exrFloat;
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
      progress.End();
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
      if (renderer.Frames().empty() && renderer.SkippedFrames() > 0) {
        std::cerr << "shrender: " << input << ": no frame in --frames " << frames << ", nothing rendered\n";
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
        if (stats || f.stats.endOfFrame > 0) PrintStats(f);  // asked for, so printed even with -q
      }
    }
    return failures ? 1 : 0;
  });
}
