// Test helpers: render a RIB string through reyes::Renderer into a float
// TIFF and read it back.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "renderer/reyes/renderer.h"
#include "renderer/ri/parser.h"
#include "tests/unit/scratch.h"
#include "util/imageio.h"
#include "util/parallel.h"

namespace shl::reyes {

// One folder per process: several builds may run these tests at once.
inline std::string TestDir() { return test::ProcessScratchDir("reyes"); }

struct Rendered {
  std::string error;  // parse or render failure
  Image image;
};

// The sum of one channel over the image (coverage in pixels for alpha).
inline double Sum(const Image& img, int channel) {
  double s = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) s += img.At(x, y)[channel];
  return s;
}

// Renders rib with the standard shaders of the source tree; the primary
// display goes to a float TIFF that is read back; report, if given, gets
// the last frame's report (its statistics).
inline Rendered RenderRib(const std::string& rib, int threads = 0, const RendererConfig* base = nullptr,
                          FrameReport* report = nullptr) {
  static int counter = 0;
  const std::string out = TestDir() + "render" + std::to_string(counter++) + ".tif";
  RendererConfig config = base ? *base : RendererConfig{};
  config.ribDir = TestDir();
  config.standardShaderPath = SHL_SOURCE_DIR "/shaders";
  config.displayOverride = out;
  Rendered r;
  ThreadLimit limit(threads);
  Renderer renderer(config);
  Status s = ri::ParseRibString(rib, renderer);
  if (!s.ok()) {
    r.error = s.message();
    return r;
  }
  if (!renderer.Result().ok()) {
    r.error = renderer.Result().message();
    return r;
  }
  if (report && !renderer.Frames().empty()) *report = renderer.Frames().back();
  auto img = ReadImage(out);
  if (!img) r.error = img.message();
  else r.image = std::move(*img);
  std::filesystem::remove(out);
  return r;
}

// The sum of one channel over the image (coverage in pixels for alpha).
inline double ChannelSum(const Image& img, int channel) {
  double s = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) s += img.At(x, y)[channel];
  return s;
}

}  // namespace shl::reyes
