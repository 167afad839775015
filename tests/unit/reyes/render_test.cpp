// The renderer against closed forms: coverage of analytic shapes, Lambertian
// shading under a distant light, compositing order, determinism.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ptc/ptcfile.h"
#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/sl/services_testutil.h"

namespace shl::reyes {
namespace {

// Orthographic 64x64 view of [-2,2]^2: one pixel is 1/16 x 1/16 units.
std::string Ortho(const std::string& filter = "PixelFilter \"box\" 1 1") {
  return "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -2 2 -2 2\n"
         "PixelSamples 4 4\n" + filter + "\n";
}

TEST(Render, UnitDiskCoversPiR2PixelsWithEveryFilter) {
  const char* filters[] = {"\"box\" 1 1",         "\"gaussian\" 2 2", "\"triangle\" 2 2", "\"catmull-rom\" 4 4",
                           "\"sinc\" 4 4",       "\"mitchell\" 4 4", "\"separable-catmull-rom\" 4 4",
                           "\"blackman-harris\" 3 3", "\"disk\" 2 2"};
  for (const char* f : filters) {
    Rendered r = RenderRib(Ortho(std::string("PixelFilter ") + f) +
                           "WorldBegin\nSurface \"constant\"\nTranslate 0 0 1\nDisk 0 1 360\nWorldEnd\n");
    ASSERT_TRUE(r.error.empty()) << r.error;
    ASSERT_EQ(r.image.width, 64);
    // pi r^2 / (1/16)^2 pixels; the filters redistribute but keep the total.
    EXPECT_NEAR(Sum(r.image, 3), kPi * 256, kPi * 256 * 0.005) << f;
    EXPECT_NEAR(Sum(r.image, 0), kPi * 256, kPi * 256 * 0.005) << f;
    EXPECT_NEAR(r.image.At(32, 32)[0], 1.0, 1e-5) << f;  // inside: exactly the colour
    EXPECT_EQ(r.image.At(0, 0)[3], 0.f) << f;
  }
}

TEST(Render, PolygonsPatchesAndPartialSpheresCoverTheirProjectedArea) {
  struct Case {
    const char* geometry;
    double area;  // in scene units^2
  } cases[] = {
      {"Polygon \"P\" [-0.5 -0.5 1  0.5 -0.5 1  0.5 0.5 1  -0.5 0.5 1]", 1.0},
      {"Polygon \"P\" [0 0 1  1 0 1  0 1 1]", 0.5},
      {"Polygon \"P\" [1 0 1  0.309 0.951 1  -0.809 0.588 1  -0.809 -0.588 1  0.309 -0.951 1]",
       2.5 * std::sin(2 * kPi / 5)},  // regular pentagon of circumradius 1
      {"PointsPolygons [3 3] [0 1 2 0 2 3] \"P\" [0 0 1  1 0 1  1 1 1  0 1 1]", 1.0},
      {"Patch \"bilinear\" \"P\" [0 0 1  1.5 0 1  0 1 1  1.5 1 1]", 1.5},
      // z from 0 to 1, theta 0..180: projects onto the half disk y >= 0.
      {"Translate 0 0 3\nSphere 1 0 1 180", kPi / 2},
      {"Translate 0 0 3\nSphere 1 -1 1 360", kPi},
      {"Translate 0 0 3\nRotate 90 1 0 0\nCylinder 0.5 -1 1 360", 2.0},  // a 1x2 rectangle seen side-on
      {"Translate 0 0 3\nDisk 0 1 90", kPi / 4},
      {"Translate 0 0 3\nCone 1 1 360", kPi},
      {"Translate 0 0 3\nParaboloid 1 0 1 360", kPi},
      {"Translate 0 0 3\nTorus 1 0.25 0 360 360", kPi * (1.25 * 1.25 - 0.75 * 0.75)},
      {"Translate 0 0 3\nHyperboloid 0.5 0 0  1 0 0.5 360", 0.75 * kPi},  // an annulus 0.5..1
  };
  for (const Case& c : cases) {
    Rendered r = RenderRib(Ortho() + "WorldBegin\nSurface \"constant\"\n" + c.geometry + "\nWorldEnd\n");
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_NEAR(Sum(r.image, 3) / 256, c.area, 0.01 * c.area + 0.01) << c.geometry;
  }
}

// Matte (Kd 0.9, no ambient) under one distant light: Ci = Kd * N.L at the
// pixel centres, with the sphere's normals from its closed form.
TEST(Render, MatteSphereUnderDistantLightIsKdNDotL) {
  const std::string rib =
      "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nScreenWindow -1.25 1.25 -1.25 1.25\n"
      "PixelSamples 4 4\nPixelFilter \"box\" 1 1\nWorldBegin\nShadingInterpolation \"smooth\"\n"
      "LightSource \"distantlight\" 1 \"from\" [0 0 0] \"to\" [1 -1 2]\n"
      "Surface \"matte\" \"Ka\" 0 \"Kd\" 0.9\nTranslate 0 0 5\nSphere 1 -1 1 360\nWorldEnd\n";
  Rendered r = RenderRib(rib);
  ASSERT_TRUE(r.error.empty()) << r.error;
  const DVec3 toLight = glm::normalize(DVec3(-1, 1, -2));
  int checked = 0;
  double worst = 0;
  for (int py = 0; py < 64; ++py)
    for (int px = 0; px < 64; ++px) {
      const double x = -1.25 + 2.5 * (px + 0.5) / 64, y = 1.25 - 2.5 * (py + 0.5) / 64;
      const double rr = x * x + y * y;
      if (rr > 1.2 * 1.2) {
        EXPECT_EQ(r.image.At(px, py)[3], 0.f);
        continue;
      }
      if (rr > 0.85 * 0.85) continue;  // the silhouette mixes in the background
      const DVec3 n(x, y, -std::sqrt(1 - rr));
      const double expected = 0.9 * std::max(0.0, glm::dot(n, toLight));
      worst = std::max(worst, std::abs(r.image.At(px, py)[0] - expected));
      ++checked;
    }
  EXPECT_GT(checked, 1400);
  EXPECT_LT(worst, 0.01);
}

TEST(Render, TransparentSurfacesCompositeInDepthOrderWhateverTheRibOrder) {
  const std::string red = "AttributeBegin\nColor [1 0 0]\nOpacity [0.5 0.5 0.5]\nPolygon \"P\" [-1 -1 1  1 -1 1  1 1 1  -1 1 1]\nAttributeEnd\n";
  const std::string green = "AttributeBegin\nColor [0 1 0]\nOpacity [0.5 0.5 0.5]\nPolygon \"P\" [-1 -1 2  1 -1 2  1 1 2  -1 1 2]\nAttributeEnd\n";
  for (const std::string& body : {red + green, green + red}) {
    Rendered r = RenderRib(Ortho() + "WorldBegin\nSurface \"constant\"\n" + body + "WorldEnd\n");
    ASSERT_TRUE(r.error.empty()) << r.error;
    const float* p = r.image.At(32, 32);
    // Front red: 0.5 * red over 0.5 * 0.5 * green; alpha 1 - 0.5 * 0.5.
    EXPECT_NEAR(p[0], 0.5, 1e-5);
    EXPECT_NEAR(p[1], 0.25, 1e-5);
    EXPECT_NEAR(p[2], 0.0, 1e-5);
    EXPECT_NEAR(p[3], 0.75, 1e-5);
  }
}

const char* kLitScene =
    "Format 96 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 40\nPixelSamples 3 3\n"
    "Option \"limits\" \"bucketsize\" [8 8]\nTranslate 0 0 4\nWorldBegin\n"
    "LightSource \"pointlight\" 1 \"from\" [2 2 -3] \"intensity\" 12\nLightSource \"ambientlight\" 2 \"intensity\" 0.1\n"
    "Surface \"plastic\"\nColor [1 0.5 0.2]\nSphere 1 -1 1 360\n"
    "Translate 1.2 0.3 -1\nOpacity [0.5 0.5 0.5]\nSphere 0.5 -0.5 0.5 300\n"
    "Surface \"matte\"\nPolygon \"P\" [-3 -1 -2  3 -1 -2  3 -1 3  -3 -1 3]\nWorldEnd\n";

TEST(Render, ImagesAreBitIdenticalForAnyNumberOfThreads) {
  Rendered one = RenderRib(kLitScene, 1);
  Rendered two = RenderRib(kLitScene, 2);
  ASSERT_TRUE(one.error.empty()) << one.error;
  ASSERT_TRUE(two.error.empty()) << two.error;
  EXPECT_GT(Sum(one.image, 3), 1000);
  EXPECT_EQ(one.image.pixels, two.image.pixels);
}

// RGBA values of a crop that differ from the full image's at offset (x0, y0).
int DifferentSamples(const Image& part, const Image& full, int x0, int y0) {
  int different = 0;
  for (int y = 0; y < part.height; ++y)
    for (int x = 0; x < part.width; ++x)
      for (int c = 0; c < 4; ++c) different += part.At(x, y)[c] != full.At(x + x0, y + y0)[c];
  return different;
}

TEST(Render, ACropWindowRendersExactlyThosePixelsOfTheFullImage) {
  Rendered full = RenderRib(kLitScene);
  RendererConfig crop;
  crop.cropSet = true;
  const float window[4] = {0.25f, 0.75f, 0.5f, 1.0f};
  std::copy(window, window + 4, crop.crop);
  Rendered part = RenderRib(kLitScene, 0, &crop);
  ASSERT_TRUE(full.error.empty()) << full.error;
  ASSERT_TRUE(part.error.empty()) << part.error;
  ASSERT_EQ(part.image.width, 48);
  ASSERT_EQ(part.image.height, 32);
  EXPECT_EQ(DifferentSamples(part.image, full.image, 24, 32), 0);
}

// random() is seeded by the grid (primitive index and split path), the point
// and its call count, not by a per-thread generator: grids shaded by any
// thread in any order, and crops that dice the same grids, give the same
// values (with a per-thread seed 31.6% of the pixels differed).
TEST(Render, RandomShadersAreBitIdenticalForAnyThreadsAndCrop) {
  std::ofstream(TestDir() + "rnd.sl") << "surface rnd() { Ci = color random(); Oi = 1; }\n";
  const std::string rib = Ortho() + "WorldBegin\nSurface \"rnd\"\nTranslate 0 0 3\nSphere 1.5 -1.5 1.5 360\n"
                          "Polygon \"P\" [-2 -2 1  0 -2 1  0 0 1  -2 0 1]\nWorldEnd\n";
  Rendered one = RenderRib(rib, 1);
  Rendered two = RenderRib(rib, 2);
  Rendered again = RenderRib(rib, 2);
  RendererConfig crop;
  crop.cropSet = true;
  const float window[4] = {0.25f, 0.75f, 0.5f, 1.0f};
  std::copy(window, window + 4, crop.crop);
  Rendered part = RenderRib(rib, 2, &crop);
  for (const Rendered* r : {&one, &two, &again, &part}) ASSERT_TRUE(r->error.empty()) << r->error;
  EXPECT_EQ(one.image.pixels, two.image.pixels);
  EXPECT_EQ(one.image.pixels, again.image.pixels);
  // Really random: the red channel of covered pixels spreads over [0,1).
  double lo = 1, hi = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      if (one.image.At(x, y)[3] > 0.99f) lo = std::min<double>(lo, one.image.At(x, y)[0]), hi = std::max<double>(hi, one.image.At(x, y)[0]);
  EXPECT_LT(lo, 0.3);
  EXPECT_GT(hi, 0.7);
  ASSERT_EQ(part.image.width, 32);
  ASSERT_EQ(part.image.height, 32);
  EXPECT_EQ(DifferentSamples(part.image, one.image, 16, 32), 0);
}

// Depth quantized with dither: the dither follows the pixel of the full
// image, so a crop's depth is the full image's.
TEST(Render, ACropWindowDithersDepthAsTheFullImage) {
  const std::string scene =
      "Display \"d.tif\" \"file\" \"rgbaz\"\nQuantize \"z\" 255 0 255 0.5\n" + Ortho() +
      "WorldBegin\nSurface \"constant\"\nPolygon \"P\" [-2 -2 0.5  2 -2 0.5  2 2 0.5  -2 2 0.5]\nWorldEnd\n";
  Rendered full = RenderRib(scene);
  RendererConfig crop;
  crop.cropSet = true;
  const float window[4] = {0.25f, 0.75f, 0.5f, 1.0f};
  std::copy(window, window + 4, crop.crop);
  Rendered part = RenderRib(scene, 0, &crop);
  ASSERT_TRUE(full.error.empty()) << full.error;
  ASSERT_TRUE(part.error.empty()) << part.error;
  ASSERT_EQ(part.image.channels, 5);
  ASSERT_EQ(part.image.width, 32);
  int different = 0, levels[2] = {0, 0};
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const float z = part.image.At(x, y)[4];
      different += z != full.image.At(x + 16, y + 32)[4];
      levels[z > 0.5f] += 1;
    }
  EXPECT_EQ(different, 0);
  EXPECT_GT(levels[0], 0);  // 127.5 dithers to both 127 and 128
  EXPECT_GT(levels[1], 0);
}

// 40 x 0.2f is 8.0000001 in floating point: the crop starts at pixel 8, not 9.
TEST(Render, CropWindowEdgesAreTheWholePixelsTheFractionsName) {
  Rendered r = RenderRib("Format 40 40 1\nCropWindow 0.2 0.6 0 0.2\nWorldBegin\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.image.width, 16);  // pixels 8 .. 23
  EXPECT_EQ(r.image.height, 8);  // rows 0 .. 7
}

TEST(Render, AMissingSurfaceShaderFallsBackToTheDefaultSurface) {
  Rendered r = RenderRib(Ortho() + "WorldBegin\nSurface \"noSuchShader\"\nTranslate 0 0 1\nDisk 0 1 360\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(Sum(r.image, 3), kPi * 256, kPi * 256 * 0.005);
  // defaultsurface facing the eye: Ka + Kd = 1.
  EXPECT_NEAR(r.image.At(32, 32)[0], 1.0, 1e-4);
}

// Micropolygons of half a pixel put their edges through the unjittered
// sample at each pixel centre: with inclusive edge tests the two to four
// micropolygons meeting there all counted it (alpha 0.9375 for opacity 0.5).
TEST(Render, ASampleOnSharedMicropolygonEdgesIsCountedOnce) {
  Rendered r = RenderRib(
      "Format 16 16 1\nPixelSamples 1 1\nPixelFilter \"box\" 1 1\nHider \"hidden\" \"jitter\" 0\n"
      "Quantize \"rgba\" 0 0 0 0\nScreenWindow 0 16 0 16\nProjection \"orthographic\"\nWorldBegin\n"
      "ShadingRate 0.25\nSurface \"constant\"\nOpacity 0.5 0.5 0.5\nPolygon \"P\" [0 0 1  16 0 1  16 16 1  0 16 1]\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      ASSERT_FLOAT_EQ(r.image.At(x, y)[3], 0.5f) << x << "," << y;
      ASSERT_FLOAT_EQ(r.image.At(x, y)[0], 0.5f) << x << "," << y;
    }
}

// Exposure brightens colour; alpha is coverage and is only quantized.
TEST(Render, ExposureAndQuantizeShapeTheStoredValues) {
  Rendered r = RenderRib(
      "Format 16 16 1\nQuantize \"rgba\" 255 0 255 0\nExposure 2 1\nProjection \"orthographic\"\nWorldBegin\n"
      "Surface \"constant\"\nColor [0.4 0.6 1.4]\nOpacity 0.5 0.5 0.5\nPolygon \"P\" [-2 -2 1  2 -2 1  2 2 1  -2 2 1]\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  const float* p = r.image.At(8, 8);
  EXPECT_FLOAT_EQ(p[0], 102.f / 255);  // round(2 * 0.4 * 0.5 * 255): gain times the premultiplied colour
  EXPECT_FLOAT_EQ(p[1], 153.f / 255);
  EXPECT_FLOAT_EQ(p[2], 1.f);          // clamped at max
  EXPECT_FLOAT_EQ(p[3], 128.f / 255);  // round(0.5 * 255), not brightened
}

// min above max would clamp into an empty range: refused, the default kept.
TEST(Render, AQuantizeMinAboveMaxIsIgnoredWithAWarning) {
  sl::testing::Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered r = RenderRib(
      "Format 16 16 1\nQuantize \"rgba\" 255 255 0 0\nProjection \"orthographic\"\nWorldBegin\n"
      "Surface \"constant\"\nColor [0.2 0.3 0.7]\nPolygon \"P\" [-2 -2 1  2 -2 1  2 2 1  -2 2 1]\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(rec.messages.size(), 1u);
  EXPECT_NE(rec.messages[0].find("Quantize \"rgba\": min 255 is above max 0, ignored"), std::string::npos) << rec.messages[0];
  EXPECT_NEAR(r.image.At(8, 8)[0], 0.2f, 0.5f / 255 + 1e-6f);  // the default 255 0 255 0.5
}

TEST(Render, Bake3dWritesEachGridPointOnceAtTheEndOfTheFrame) {
  const std::string cloud = TestDir() + "baked.ptc";
  std::filesystem::remove(cloud);
  std::ofstream(TestDir() + "baker.sl") << "surface baker(string file = \"\") {\n"
                                           "  float ok = bake3d(file, \"\", P, N, \"Cs\", Cs);\n"
                                           "  Oi = Os; Ci = Cs * ok;\n}\n";
  Rendered r = RenderRib(Ortho() + "WorldBegin\nSurface \"baker\" \"string file\" \"" + cloud +
                         "\"\nColor [0.25 0.5 1]\nPolygon \"P\" [-1 -1 1  1 -1 1  1 1 1  -1 1 1]\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(r.image.At(32, 32)[2], 1.0, 1e-5);  // bake3d returned 1
  auto c = LoadPtc(cloud);
  ASSERT_TRUE(c) << c.message();
  // A 2x2 square at 16 pixels per unit, shading rate 1: 32x32 micropolygons
  // in four grids of 17x17 points (the shared edges twice), each grid shaded
  // and baked once however many of the 16x16 buckets it reaches.
  EXPECT_EQ(c->size(), 4u * 17u * 17u);
  for (size_t i = 0; i < c->size(); ++i) ASSERT_NEAR(c->positions[i].z, 1.0f, 1e-5f);
}

using sl::testing::Recorder;

// Renders rib, expecting it to succeed without a warning.
Rendered RenderWithoutWarnings(const std::string& rib) {
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered r = RenderRib(rib);
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(rec.messages.empty()) << rec.messages[0];
  return r;
}

// A floor from behind the camera to z = 10: pieces crossing the eye plane
// outside the view are culled, the rest eye-split until they are in front.
TEST(Render, GeometryThroughTheEyePlaneIsEyeSplitNotDropped) {
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Rendered r = RenderRib(
      "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 90\nPixelFilter \"box\" 1 1\n"
      "PixelSamples 4 4\nWorldBegin\nSurface \"constant\"\n"
      "Polygon \"P\" [-10 -1 -10  10 -1 -10  10 -1 10  -10 -1 10]\nWorldEnd\n");
  ASSERT_FALSE(r.image.pixels.empty());
  // The far edge is at screen y = -1/10: raster row 35.2; the sides leave
  // the view before z = 10 (|x| = 10 > z), so every row below it is full.
  EXPECT_NEAR(Sum(r.image, 3), 64 * (64 - 35.2), 64 * 0.5);
  EXPECT_EQ(r.image.At(32, 33)[3], 0.f);
  EXPECT_EQ(r.image.At(0, 63)[3], 1.f);
}

// A floor through the eye's own depth (the camera at its middle): cut at
// parameter midpoints, the piece in front kept starting at depth 0 and was
// dropped after ten splits with all the foreground. Cut where the depth
// crosses a little in front of the eye, the front piece is wholly in front.
TEST(Render, AFloorAroundTheEyeCoversTheLowerHalfOfTheImage) {
  Rendered r = RenderWithoutWarnings(
      "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 40\nPixelFilter \"box\" 1 1\nWorldBegin\n"
      "Surface \"constant\"\nPolygon \"P\" [-1000 -1 -1000  1000 -1 -1000  1000 -1 1000  -1000 -1 1000]\nWorldEnd\n");
  ASSERT_FALSE(r.image.pixels.empty());
  // Horizon at screen y = -1/1000: raster row 32.09; the floor leaves the
  // bottom of the view at z = 1 / tan(20 deg), well inside it.
  for (int x = 0; x < 64; ++x) {
    EXPECT_EQ(r.image.At(x, 31)[3], 0.f) << x;
    for (int y = 33; y < 64; ++y) ASSERT_NEAR(r.image.At(x, y)[3], 1.f, 1e-6) << x << "," << y;
  }
}

// The eye at the centre of a sphere: the pieces around its equator straddle
// the eye plane outside the view; cutting them only at the depth left
// slivers (the bound's bulge pad) that were dropped with a warning.
TEST(Render, TheEyeInsideASphereSeesItAllWithoutWarnings) {
  Rendered r = RenderWithoutWarnings("Format 32 32 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 40\n"
                                     "WorldBegin\nSurface \"constant\"\nSphere 3 -3 3 360\nWorldEnd\n");
  ASSERT_FALSE(r.image.pixels.empty());
  EXPECT_NEAR(Sum(r.image, 3), 32 * 32, 1e-3);
}

// A floor from just in front of the eye to the horizon: one dicing rate for
// all of it would be set by its nearest part (millions of micropolygons far
// away), and a padded bound would reach behind the eye.
TEST(Render, AFloorFromTheEyeToTheHorizonIsSplitIntoRatesOfItsOwn) {
  Rendered r = RenderWithoutWarnings(
      "Format 128 128 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 90\nWorldBegin\n"
      "Surface \"constant\"\nPolygon \"P\" [-100 -0.1 0.05  100 -0.1 0.05  100 -0.1 100  -100 -0.1 100]\nWorldEnd\n");
  ASSERT_FALSE(r.image.pixels.empty());
  // Horizon at screen y = -0.1 / 100: raster row 64.06.
  EXPECT_EQ(r.image.At(10, 62)[3], 0.f);
  EXPECT_NEAR(r.image.At(10, 66)[3], 1.f, 1e-6);
  EXPECT_NEAR(r.image.At(120, 127)[3], 1.f, 1e-6);
}

// Sides 1 hides micropolygons facing away; ReverseOrientation turns the
// sphere's normals inwards, so only its far half remains (seen from inside).
TEST(Render, SidesAndOrientationChooseTheVisibleHalfOfASphere) {
  auto centreDepth = [](const std::string& attributes) {
    Rendered r = RenderRib("Display \"d.tif\" \"file\" \"rgbaz\"\n" + Ortho() + "WorldBegin\nSurface \"constant\"\nTranslate 0 0 5\n" +
                           attributes + "\nSphere 1 -1 1 360\nWorldEnd\n");
    EXPECT_TRUE(r.error.empty()) << r.error;
    EXPECT_EQ(r.image.channels, 5);
    EXPECT_NEAR(Sum(r.image, 3) / 256, kPi, 0.01 * kPi) << attributes;
    return r.image.channels == 5 ? r.image.At(32, 32)[4] : 0.f;
  };
  EXPECT_NEAR(centreDepth(""), 4.0, 0.01);
  EXPECT_NEAR(centreDepth("Sides 1"), 4.0, 0.01);
  EXPECT_NEAR(centreDepth("Sides 1\nReverseOrientation"), 6.0, 0.01);
  EXPECT_NEAR(centreDepth("Sides 1\nOrientation \"inside\""), 6.0, 0.01);
  // A mirror flips the handedness, and "outside" follows it: the normals
  // still point out of the sphere (RISpec's Orientation).
  EXPECT_NEAR(centreDepth("Sides 1\nScale 1 1 -1"), 4.0, 0.01);
  EXPECT_NEAR(centreDepth("Sides 1\nScale 1 1 -1\nReverseOrientation"), 6.0, 0.01);
}

// The same square at the same camera-space place, seen through a plain and
// through a mirroring camera (a right-handed world): "lh" and "rh" name a
// handedness whatever the transformation, so they see the same in both;
// "outside" and "inside" follow the transformation's handedness.
TEST(Render, OrientationLhAndRhAreAbsoluteOutsideAndInsideRelative) {
  auto covered = [](const std::string& camera, const std::string& orientation) {
    Rendered r = RenderRib("Format 16 16 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" 40\n" + camera +
                           "\nWorldBegin\nSides 1\n" + orientation +
                           "\nSurface \"constant\"\nPolygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]\nWorldEnd\n");
    EXPECT_TRUE(r.error.empty()) << r.error;
    return r.image.width == 16 && r.image.At(8, 8)[3] == 1.f;
  };
  const std::string plain = "Translate 0 0 5", mirror = "Scale 1 1 -1\nTranslate 0 0 -5";
  for (const char* o : {"Orientation \"lh\"", "Orientation \"rh\"", "Orientation \"lh\"\nReverseOrientation"})
    EXPECT_EQ(covered(plain, o), covered(mirror, o)) << o;
  EXPECT_NE(covered(plain, "Orientation \"lh\""), covered(plain, "Orientation \"rh\""));
  EXPECT_NE(covered(plain, "Orientation \"lh\""), covered(plain, "Orientation \"lh\"\nReverseOrientation"));
  EXPECT_EQ(covered(plain, "Orientation \"lh\""), covered(plain, "Orientation \"outside\""));
  for (const char* o : {"Orientation \"outside\"", "Orientation \"inside\""})
    EXPECT_NE(covered(plain, o), covered(mirror, o)) << o;
}

// A field of view of 0 sees nothing and 180 or more mirrors the image:
// each is ignored with a warning, the default 90 used.
TEST(Render, AFieldOfViewOutside0To180IsIgnoredWithAWarning) {
  auto render = [](const std::string& fov, std::vector<std::string>* messages) {
    Recorder rec;
    ScopedErrorHandler scope(&rec);
    Rendered r = RenderRib("Format 16 16 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"perspective\" \"fov\" " + fov +
                           "\nWorldBegin\nSurface \"constant\"\nTranslate 0.5 0.25 3\nSphere 1 -1 1 360\nWorldEnd\n");
    EXPECT_TRUE(r.error.empty()) << r.error;
    *messages = rec.messages;
    return r.image.pixels;
  };
  std::vector<std::string> messages;
  const std::vector<float> reference = render("90", &messages);
  EXPECT_TRUE(messages.empty());
  for (const char* fov : {"0", "180", "-40", "200"}) {
    EXPECT_EQ(render(fov, &messages), reference) << fov;
    ASSERT_EQ(messages.size(), 1u) << fov;
    EXPECT_NE(messages[0].find(std::string("\"fov\" ") + fov + " is not between 0 and 180, using 90"), std::string::npos)
        << messages[0];
  }
}

TEST(Render, AbsurdFormatsFailTheFrame) {
  Rendered r = RenderRib("Format 1000000 1000000 1\nWorldBegin\nWorldEnd\n");
  EXPECT_NE(r.error.find("Format 1000000 1000000"), std::string::npos) << r.error;
}

TEST(Render, AbsurdSampleCountsFailTheFrameBeforeAllocating) {
  Rendered r = RenderRib("Format 64 64 1\nPixelSamples 64 64\nPixelFilter \"gaussian\" 64 64\nWorldBegin\nWorldEnd\n");
  EXPECT_NE(r.error.find("samples per bucket"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace shl::reyes
