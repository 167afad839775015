// Test helpers for null-hider bakes (RenderSH, BakeSHLighting) of a small
// triangle mesh.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "renderer/reyes/renderer.h"
#include "renderer/ri/parser.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {

// A PointsPolygons mesh of nx x ny squares, two triangles each, (a, b, c)
// and (a, c, d) counter-clockwise from a square's corner a = (i, j), over
// (nx + 1) x (ny + 1) points numbered row by row (i fastest). P and N hold the points' "P" and "N" values (RIB numbers); extra appends
// parameters.
inline std::string TriangleGridMesh(int nx, int ny, const std::string& P, const std::string& N,
                                    const std::string& extra = "") {
  std::string counts, idx;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
      counts += "3 3 ";
      for (int k : {a, b, c, a, c, d}) idx += std::to_string(k) + " ";
    }
  return "PointsPolygons [" + counts + "] [" + idx + "] \"P\" [" + P + "] \"N\" [" + N + "]" + extra + "\n";
}

// Renders rib (shaders from the test folder and the source tree), which
// must succeed, and returns its last frame's report (grids shaded).
inline FrameReport RenderForReport(const std::string& rib) {
  RendererConfig config;
  config.ribDir = TestDir();
  config.standardShaderPath = SHL_SOURCE_DIR "/shaders";
  Renderer renderer(config);
  EXPECT_TRUE(ri::ParseRibString(rib, renderer).ok());
  EXPECT_TRUE(renderer.Result().ok()) << renderer.Result().message();
  return renderer.Frames().empty() ? FrameReport{} : renderer.Frames().back();
}

}  // namespace shl::reyes
