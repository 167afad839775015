// Shader instances reused across grids (renderer/reyes/shaderpool.h): a
// reused instance must shade as a new one would, so nothing a grid bound
// (a primitive variable, an output parameter the shader changed) reaches
// the next grid, and two lights of one program are two instances.
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

void WriteShader(const std::string& name, const std::string& source) {
  std::ofstream(TestDir() + name + ".sl") << source;
}

// A 32x32 orthographic float image over [-1, 1]^2: one thread, so one
// thread's pool serves every grid, many small grids (ShadingRate and bucket
// size), two squares side by side with attrs of their own.
std::string Scene(const std::string& left, const std::string& right, const std::string& lights = "",
                  const std::string& rightVars = "") {
  return "Format 32 32 1\nProjection \"orthographic\"\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\n"
         "Quantize \"rgba\" 0 0 0 0\nShadingRate 0.5\nOption \"limits\" \"bucketsize\" [8 8] \"gridsize\" [16]\n"
         "WorldBegin\n" + lights +
         "AttributeBegin\n" + left + "Polygon \"P\" [-1 -1 1  0 -1 1  0 1 1  -1 1 1]\nAttributeEnd\n"
         "AttributeBegin\n" + right + "Polygon \"P\" [0 -1 1  1 -1 1  1 1 1  0 1 1] " + rightVars + "\nAttributeEnd\nWorldEnd\n";
}

// Pixels whose box filter lies inside one square: x in [2, 13] or [18, 29].
void ExpectHalves(const Image& img, const float left[3], const float right[3]) {
  for (int y = 2; y < 30; ++y)
    for (int x = 2; x < 30; ++x) {
      if (x >= 14 && x < 18) continue;
      const float* want = x < 16 ? left : right;
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(img.At(x, y)[c], want[c], 1e-6f) << "pixel " << x << ", " << y << " channel " << c;
    }
}

TEST(ShaderReuse, NothingOfAGridReachesTheNext) {
  // k is an output the shader changes: a reused instance that kept it would
  // shade 1.25 instead of 0.75; tint is bound on the left square only.
  WriteShader("reusetint",
              "surface reusetint(color tint = color(1, 0, 0); output varying float k = 0.25) {\n"
              "  k += 0.5;\n  Oi = 1;\n  Ci = tint * k;\n}\n");
  const Rendered r = RenderRib(Scene("Surface \"reusetint\" \"color tint\" [0 1 0]\n", "Surface \"reusetint\"\n"), 1);
  ASSERT_TRUE(r.error.empty()) << r.error;
  const float left[3] = {0, 0.75f, 0}, right[3] = {0.75f, 0, 0};
  ExpectHalves(r.image, left, right);
  // A primitive variable binds tint on the right square only.
  const Rendered pv = RenderRib(Scene("Surface \"reusetint\"\n", "Surface \"reusetint\"\n", "",
                                      "\"constant color tint\" [0 0 1]"), 1);
  ASSERT_TRUE(pv.error.empty()) << pv.error;
  const float blue[3] = {0, 0, 0.75f};
  ExpectHalves(pv.image, right, blue);
}

TEST(ShaderReuse, TwoLightsOfOneProgramAreTwoInstances) {
  WriteShader("reuselambert", "surface reuselambert() { Oi = 1; Ci = diffuse(normalize(N)); }\n");
  // Both lights shine towards the camera, along N (N.L = 1): 0.5 + 0.25 on the left,
  // where both are on; 0.5 on the right, where light 2 is off.
  const std::string lights =
      "LightSource \"distantlight\" 1 \"intensity\" 0.5 \"from\" [0 0 1] \"to\" [0 0 0]\n"
      "LightSource \"distantlight\" 2 \"intensity\" 0.25 \"from\" [0 0 1] \"to\" [0 0 0]\n";
  const Rendered r = RenderRib(Scene("Surface \"reuselambert\"\n", "Illuminate 2 0\nSurface \"reuselambert\"\n", lights), 1);
  ASSERT_TRUE(r.error.empty()) << r.error;
  const float left[3] = {0.75f, 0.75f, 0.75f}, right[3] = {0.5f, 0.5f, 0.5f};
  ExpectHalves(r.image, left, right);
}

}  // namespace
}  // namespace shl::reyes
