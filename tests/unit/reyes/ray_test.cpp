// Ray tracing inside shrender (renderer/reyes/raytracing.h): occlusion() and
// gather() against closed forms, the scene built only when a shader traces.
#include <cmath>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>

#include "renderer/reyes/raytracing.h"
#include "renderer/reyes/renderer.h"
#include "ptc/ptcfile.h"
#include "renderer/ri/parser.h"
#include "tests/unit/reyes/raytest.h"
#include "tests/unit/reyes/reyestest.h"
#include "util/imageio.h"

namespace shl::reyes {
namespace {

using raytest::DiskFormFactor;
using raytest::WriteShader;

struct Frame {
  std::string error;
  Image image;
  FrameStats stats;
};

// Renders rib (one frame) and keeps the frame's statistics.
Frame Render(const std::string& rib) {
  static int counter = 0;
  const std::string out = TestDir() + "ray" + std::to_string(counter++) + ".tif";
  RendererConfig config;
  config.ribDir = TestDir();
  config.standardShaderPath = SHL_SOURCE_DIR "/shaders";
  config.displayOverride = out;
  Frame f;
  Renderer renderer(config);
  Status s = ri::ParseRibString(rib, renderer);
  if (!s.ok() || !renderer.Result().ok()) {
    f.error = s.ok() ? renderer.Result().message() : s.message();
    return f;
  }
  if (!renderer.Frames().empty()) f.stats = renderer.Frames().back().stats;
  auto img = ReadImage(out);
  if (!img) f.error = img.message();
  else f.image = std::move(*img);
  return f;
}

// An orthographic view up the +z axis of a 2 x 2 ground square at world
// z = 0 (camera z = 1), 9 x 9 pixels, one unjittered sample each: pixel
// (4 + k, 4) sees x = 2k/9.
std::string GroundView(const std::string& surface, const std::string& above) {
  return "Format 9 9 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\nPixelSamples 1 1\n"
         "PixelFilter \"box\" 1 1\nHider \"hidden\" \"jitter\" [0]\nShadingRate 0.25\nShadingInterpolation \"smooth\"\nTranslate 0 0 1\nWorldBegin\nAttribute \"visibility\" \"int trace\" [1]\n"
         "AttributeBegin\n" + surface + "\nPolygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]\nAttributeEnd\n" + above +
         "\nWorldEnd\n";
}

// An 8 x 8 view from the centre of a sphere of radius 4 (attributes
// `sphere`) of a polygon at z = 1 filling the view (attributes `polygon`).
std::string InsideSphere(const std::string& sphere, const std::string& polygon) {
  return "Format 8 8 1\nProjection \"perspective\" \"fov\" 30\nWorldBegin\nAttribute \"visibility\" \"int trace\" [1]\nAttributeBegin\n" + sphere +
         "\nSphere 4 -4 4 360\nAttributeEnd\n" + polygon + "\nPolygon \"P\" [-1 -1 1  1 -1 1  1 1 1  -1 1 1]\nWorldEnd\n";
}

TEST(Occlusion, ADiskAboveTheGroundOccludesItsFormFactor) {
  WriteShader("occl", "surface occl(float samples = 1024) { Ci = occlusion(P, normal(0, 0, 1), samples); Oi = 1; }\n");
  // The disk above the ground, seen from below: the ground hides it.
  const Frame f = Render(GroundView("Surface \"occl\"", "AttributeBegin\nTranslate 0 0 0.8\nDisk 0 1 360\nAttributeEnd"));
  ASSERT_EQ(f.error, "");
  EXPECT_GT(f.stats.rayTriangles, 0);
  for (int k = 0; k <= 4; ++k) {
    const double a = 2.0 * k / 9.0;
    // A polygonal disk of kTraceCells sides has a slightly smaller radius
    // on average (area ratio 0.989, -0.003 here); the image is 8-bit.
    EXPECT_NEAR(f.image.At(4 + k, 4)[0], DiskFormFactor(1, 0.8, a), 0.01) << "a = " << a;
  }
}

// A flat two-triangle ground seen at a low angle (the demo's camera): each
// triangle's patch has a collapsed edge, and its zero-area triangles in the
// ray scene once made Embree report hits along the shared diagonal, a dark
// seam in every AO image. Nothing above the ground: no occlusion anywhere.
TEST(Occlusion, AFlatTriangleMeshDoesNotOccludeItself) {
  WriteShader("occlflat", "surface occlflat() { Ci = occlusion(P, normalize(N), 64); Oi = 1; }\n");
  const Frame f = Render(
      "Format 80 60 1\nProjection \"perspective\" \"fov\" [40]\n"
      "Transform [1 0 0 0 0 0.991227901 -0.13216372 0 0 -0.13216372 -0.991227901 0 0 -3.9649116 30.7941468 1]\n"
      "WorldBegin\nAttribute \"visibility\" \"int trace\" [1]\nSurface \"occlflat\"\nPointsPolygons [3 3] [0 2 1 0 3 2]\n"
      "\"P\" [-20 0 -20 20 0 -20 20 0 20 -20 0 20] \"N\" [0 1 0 0 1 0 0 1 0 0 1 0]\nWorldEnd\n");
  ASSERT_EQ(f.error, "");
  float worst = 0;
  for (int y = 0; y < f.image.height; ++y)
    for (int x = 0; x < f.image.width; ++x) worst = std::max(worst, f.image.At(x, y)[0]);
  EXPECT_EQ(worst, 0.0f);
}

TEST(Occlusion, MaxdistConeangleAndTheUnoccludedHemisphere) {
  WriteShader("occlopts", R"(surface occlopts(float maxdist = 1e30; float cone = 1.5707963) {
    Ci = occlusion(P, normal(0, 0, 1), 256, "maxdist", maxdist, "coneangle", cone); Oi = 1; })");
  const std::string disk = "AttributeBegin\nTranslate 0 0 0.8\nDisk 0 1 360\nAttributeEnd";
  // Nothing above: no occlusion.
  Frame f = Render(GroundView("Surface \"occlopts\"", ""));
  ASSERT_EQ(f.error, "");
  EXPECT_EQ(f.image.At(4, 4)[0], 0.0f);
  // The disk beyond maxdist: no occlusion.
  f = Render(GroundView("Surface \"occlopts\" \"maxdist\" 0.5", disk));
  ASSERT_EQ(f.error, "");
  EXPECT_EQ(f.image.At(4, 4)[0], 0.0f);
  // A cone narrower than the disk's angular radius (atan(1/0.8) = 0.896): fully occluded.
  f = Render(GroundView("Surface \"occlopts\" \"cone\" 0.8", disk));
  ASSERT_EQ(f.error, "");
  EXPECT_EQ(f.image.At(4, 4)[0], 1.0f);
}

// The disk's front faces +z (away from the ground) unless ReverseOrientation.
TEST(Occlusion, HitsidesCountsOnlyTheNamedSideOfTheOccluders) {
  WriteShader("occlside", R"(surface occlside(string sides = "both") {
    Ci = occlusion(P, normal(0, 0, 1), 256, "hitsides", sides); Oi = 1; })");
  const std::string disk = "AttributeBegin\nTranslate 0 0 0.8\nDisk 0 1 360\nAttributeEnd";
  const std::string reversed = "AttributeBegin\nReverseOrientation\nTranslate 0 0 0.8\nDisk 0 1 360\nAttributeEnd";
  // A mirroring transformation turns "outside" too (as Dice does).
  const std::string mirrored = "AttributeBegin\nTranslate 0 0 0.8\nScale 1 1 -1\nDisk 0 1 360\nAttributeEnd";
  const double full = DiskFormFactor(1, 0.8, 0);
  struct Case {
    const char* sides;
    const std::string& geometry;
    double expected;
  } cases[] = {{"both", disk, full}, {"front", disk, 0}, {"back", disk, full}, {"front", reversed, full}, {"back", reversed, 0},
               {"front", mirrored, full}};
  for (const Case& c : cases) {
    const Frame f = Render(GroundView(std::string("Surface \"occlside\" \"sides\" \"") + c.sides + "\"", c.geometry));
    ASSERT_EQ(f.error, "");
    EXPECT_NEAR(f.image.At(4, 4)[0], c.expected, 0.01) << c.sides << " " << c.geometry;
  }
}

// Bad input: defined results, no crash.
TEST(Occlusion, ZeroSamplesNanNormalsAndHugeCountsGiveDefinedResults) {
  WriteShader("occlbad", R"(surface occlbad() {
    float zero = occlusion(P, normal(0, 0, 1), 0);
    float nan = occlusion(P, normal(0, 0, 0) / 0, 16);
    float many = occlusion(P, normal(0, 0, 1), 5000);
    Ci = color(zero, (nan >= 0 && nan <= 1) ? 1 : 0, many); Oi = 1; })");
  const Frame f = Render(GroundView("Surface \"occlbad\"", "AttributeBegin\nTranslate 0 0 0.8\nDisk 0 1 360\nAttributeEnd"));
  ASSERT_EQ(f.error, "");
  EXPECT_EQ(f.image.At(4, 4)[0], 0.0f);
  EXPECT_EQ(f.image.At(4, 4)[1], 1.0f);
  // More rays than one stream holds: traced in several, the same answer.
  EXPECT_NEAR(f.image.At(4, 4)[2], DiskFormFactor(1, 0.8, 0), 0.01);
  WriteShader("occlsides", R"(surface occlsides() { Ci = occlusion(P, N, 4, "hitsides", "sideways"); Oi = 1; })");
  // An unknown "hitsides": one error naming it, the shader's grids skipped,
  // and the frame fails (shrender exits 1).
  const Frame g = Render(GroundView("Surface \"occlsides\"", ""));
  EXPECT_NE(g.error.find("grid(s) left unshaded by shader errors"), std::string::npos) << g.error;
}

TEST(Occlusion, ThePointAtTheCentreOfAClosedSphereIsFullyOccluded) {
  WriteShader("occlfull", "surface occlfull() { Ci = occlusion(P, N, 64); Oi = 1; }\n");
  const Frame f = Render(InsideSphere("", "Surface \"occlfull\""));
  ASSERT_EQ(f.error, "");
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) ASSERT_EQ(f.image.At(x, y)[0], 1.0f) << x << "," << y;
}

TEST(RayScene, AFrameWithoutATracingShaderBuildsNothingAndInvisibleObjectsDoNotOcclude) {
  Frame f = Render(GroundView("", "AttributeBegin\nTranslate 0 0 0.8\nDisk 0 1 360\nAttributeEnd"));
  ASSERT_EQ(f.error, "");
  EXPECT_EQ(f.stats.rayTriangles, 0);
  WriteShader("occl", "surface occl(float samples = 1024) { Ci = occlusion(P, normal(0, 0, 1), samples); Oi = 1; }\n");
  f = Render(GroundView("Surface \"occl\"", "AttributeBegin\nAttribute \"visibility\" \"int trace\" [0]\n"
                                           "Translate 0 0 0.8\nDisk 0 1 360\nAttributeEnd"));
  ASSERT_EQ(f.error, "");
  EXPECT_EQ(f.image.At(4, 4)[0], 0.0f);
  // The ground itself: one quad, two triangles.
  EXPECT_EQ(f.stats.rayTriangles, 2);
}

// From inside a sphere of radius 4 around the eye: every gather ray hits,
// at the distance the ray's direction gives analytically, at a point on the
// sphere, and returns the hit object's colour.
TEST(Gather, RaysFromInsideASphereAllHitAtTheSphere) {
  WriteShader("gatherin", R"(surface gatherin() {
    float hits = 0, err = 0, radius = 0, l = 0;
    vector d = 0; point hp = 0; color c = 0;
    gather("", P, N, PI / 2, 32, "ray:length", l, "ray:direction", d, "primitive:P", hp, "surface:Ci", c) {
      hits += 1;
      vector u = normalize(d);
      float b = P . u;
      float exact = -b + sqrt(b * b - (P . P) + 16);
      err = max(err, abs(l - exact));
      radius = max(radius, abs(length(hp) - 4));
      radius = max(radius, abs(comp(c, 1) - 0.25));
    } else {
      hits -= 100;
    }
    Ci = color(hits / 32, err, radius); Oi = 1; })");
  const Frame f = Render(InsideSphere("Color [1 0.25 0]", "Surface \"gatherin\""));
  ASSERT_EQ(f.error, "");
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const float* p = f.image.At(x, y);
      ASSERT_EQ(p[0], 1.0f) << x << "," << y;
      // The sphere is kTraceCells x kTraceCells cells: chords within 1% of r.
      EXPECT_LT(p[1], 0.04f);
      EXPECT_LT(p[2], 0.04f);
    }
}

TEST(Gather, MissesTakeTheElseBranchWithTheirDirection) {
  WriteShader("gathermiss", R"(surface gathermiss() {
    float misses = 0, dots = 1;
    vector d = 0;
    gather("", P, normal(0, 0, 1), PI / 4, 16, "ray:direction", d, "maxdist", 0.5) {
      misses -= 100;
    } else {
      misses += 1;
      dots = min(dots, normalize(d) . vector(0, 0, 1));
    }
    Ci = color(misses / 16, dots, 0); Oi = 1; })");
  const Frame f = Render(GroundView("Surface \"gathermiss\"", "AttributeBegin\nTranslate 0 0 0.8\nDisk 0 1 360\nAttributeEnd"));
  ASSERT_EQ(f.error, "");
  EXPECT_EQ(f.image.At(4, 4)[0], 1.0f);
  // Every direction inside the cone of half-angle pi/4.
  EXPECT_GE(f.image.At(4, 4)[1], std::cos(std::numbers::pi / 4) - 1e-4);
}

// "surface:Ci" runs the hit object's own surface shader at the hit (with
// its lights); a gather inside that shader keeps the hit's Color. The
// polygon that gathers is invisible to rays, so every ray hits the sphere.
TEST(Gather, SurfaceCiIsTheHitObjectsShaderAtTheHit) {
  WriteShader("glow", R"(surface glow() {
    float inner = 0; color c = 0;
    gather("", P, N, PI / 2, 1, "surface:Ci", c) { inner = 1; }
    Ci = color(0.5, 0.75, comp(c, 2)) * (0.5 + 0.5 * inner) * (zcomp(P) < 0 ? 1 : 0.5); Oi = 1; })");
  WriteShader("gathersurf", R"(surface gathersurf() {
    float worst = 0, hits = 0; color c = 0; point hp = 0;
    gather("", P, N, PI / 2, 16, "surface:Ci", c, "primitive:P", hp) {
      hits += 1;
      color expected = color(0.5, 0.75, 0.125) * (zcomp(hp) < 0 ? 1 : 0.5);
      worst = max(worst, max(abs(comp(c, 0) - comp(expected, 0)), abs(comp(c, 1) - comp(expected, 1))));
      worst = max(worst, abs(comp(c, 2) - comp(expected, 2)));
    }
    Ci = color(hits / 16, worst, 0); Oi = 1; })");
  const Frame f = Render(InsideSphere("Color [1 0.25 0.125]\nSurface \"glow\"",
                                      "Attribute \"visibility\" \"int trace\" [0]\nSurface \"gathersurf\""));
  ASSERT_EQ(f.error, "");
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      ASSERT_EQ(f.image.At(x, y)[0], 1.0f) << x << "," << y;
      EXPECT_LT(f.image.At(x, y)[1], 0.01f) << x << "," << y;
    }
}

// The solid angle of a disk of radius r at height h whose axis passes at
// distance a from the point, by quadrature over the disk (h / d^3 dA).
double DiskSolidAngle(double r, double h, double a) {
  const int n = 400;
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double rho = r * (i + 0.5) / n, phi = 2 * std::numbers::pi * (j + 0.5) / n;
      const double x = rho * std::cos(phi) - a, y = rho * std::sin(phi);
      const double d2 = x * x + y * y + h * h;
      sum += h / (d2 * std::sqrt(d2)) * rho * (r / n) * (2 * std::numbers::pi / n);
    }
  return sum;
}

// The thesis' bake pass, unchanged, in shrender: gather() over the whole
// sphere, shProject through the shadeop DSO, bake3d of 16 coefficients. The
// DC coefficient of every point is 4 pi Y_0^0 times its unoccluded fraction
// of the sphere, and Ci shows that fraction.
TEST(ShBake, TheBakePassGivesEachPointItsUnoccludedFractionTimesTheConstantBasis) {
  const std::string cloud = TestDir() + "shbake.ptc";
  std::filesystem::remove(cloud);
  const Frame f = Render("Option \"searchpath\" \"shader\" [\"" SHL_DSO_DIR ":&\"]\n" +
                         GroundView("Surface \"shBake\" \"string Filename\" [\"" + cloud + "\"]",
                                    "AttributeBegin\nTranslate 0 0 0.8\nDisk 0 1 360\nAttributeEnd"));
  ASSERT_EQ(f.error, "");
  const double centre = 1 - DiskSolidAngle(1, 0.8, 0) / (4 * std::numbers::pi);
  EXPECT_NEAR(centre, 1 - 0.5 * (1 - 0.8 / std::sqrt(1.64)), 1e-4);  // the on-axis closed form
  EXPECT_NEAR(f.image.At(4, 4)[0], centre, 0.01);
  auto ptc = LoadPtc(cloud);
  ASSERT_TRUE(ptc.has_value()) << ptc.message();
  ASSERT_GT(ptc->size(), 50u);
  const int dc = ptc->ChannelIndex("coeff_00");
  ASSERT_GE(dc, 0);
  const double y00 = 0.28209479177387814;
  double worst = 0;
  int checked = 0;
  for (size_t i = 0; i < ptc->size(); i += 7) {
    const Vec3 p = ptc->positions[i];  // world space: the ground is z = 0
    ASSERT_NEAR(p.z, 0, 1e-4);
    const double a = std::hypot(p.x, p.y);
    const double visible = 1 - DiskSolidAngle(1, 0.8, a) / (4 * std::numbers::pi);
    const float got = ptc->channels[size_t(dc)][i];
    worst = std::max(worst, std::abs(got - 4 * std::numbers::pi * y00 * visible));
    ++checked;
  }
  EXPECT_GT(checked, 5);
  // 256 stratified rays per point and a 24-sided disk: within 1% of 4 pi Y00
  // (0.65% measured).
  EXPECT_LT(worst, 0.01 * 4 * std::numbers::pi * y00);
}

}  // namespace
}  // namespace shl::reyes
