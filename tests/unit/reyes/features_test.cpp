// Issue 12 leftovers: Perspective as the camera transform, Attribute
// "cull", Blobby, DisplayChannel parameters, texture cache statistics.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "ptc/ptcfile.h"
#include "renderer/reyes/blobby.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

RendererConfig DirectConfig() {
  RendererConfig c;
  c.ribDir = TestDir();
  c.standardShaderPath = SHL_SOURCE_DIR "/shaders";
  return c;
}

// A 64x64 unquantized frame with a box filter and samples at the strata centres.
const char* kFrame = "Format 64 64 1\nQuantize \"rgba\" 0 0 0 0\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\n"
                     "Hider \"hidden\" \"jitter\" 0\n";

// Perspective fov as the first camera transform is Projection "perspective" "fov": the same image, pixel for pixel.
TEST(Features, PerspectiveAsTheCameraTransformIsAPerspectiveProjection) {
  const std::string world = "Translate 0.3 -0.2 5\nWorldBegin\nSurface \"matte\"\nLightSource \"distantlight\" 1\n"
                            "Sphere 1 -1 1 360\nTranslate 1 1 2\nSphere 1 -1 1 360\nWorldEnd\n";
  Rendered viaProjection = RenderRib(std::string(kFrame) + "Projection \"perspective\" \"fov\" 40\n" + world);
  Rendered viaTransform = RenderRib(std::string(kFrame) + "Projection \"orthographic\"\nPerspective 40\n" + world);
  Rendered bare = RenderRib(std::string(kFrame) + "Perspective 40\n" + world);
  ASSERT_TRUE(viaProjection.error.empty()) << viaProjection.error;
  ASSERT_TRUE(viaTransform.error.empty()) << viaTransform.error;
  ASSERT_TRUE(bare.error.empty()) << bare.error;
  double covered = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 4; ++c) {
        ASSERT_EQ(viaProjection.image.At(x, y)[c], viaTransform.image.At(x, y)[c]) << x << "," << y;
        ASSERT_EQ(viaProjection.image.At(x, y)[c], bare.image.At(x, y)[c]) << x << "," << y;
        if (c == 3) covered += viaProjection.image.At(x, y)[c];
      }
  // The near sphere at distance d = |(0.3, -0.2, 5)| subtends a disc of
  // radius tan(asin(1/d)) / tan(20 deg) * 32 pixels (its silhouette cone
  // cut by the image plane is an ellipse off-axis; the area is within 5%).
  const double d = std::sqrt(0.09 + 0.04 + 25), r = std::tan(std::asin(1 / d)) / std::tan(20 * kPi / 180) * 32;
  EXPECT_GT(covered, kPi * r * r * 0.99);
}

TEST(Features, PerspectiveAfterOtherCameraTransformsIsIgnored) {
  // Orthographic: a unit sphere covers pi r^2 of a [-2,2] window, r = 16 pixels.
  Rendered r = RenderRib(std::string(kFrame) + "ScreenWindow -2 2 -2 2\nTranslate 0 0 5\nPerspective 40\n"
                         "WorldBegin\nSurface \"constant\"\nSphere 1 -1 1 360\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(ChannelSum(r.image, 3), kPi * 16 * 16, 4);
}

// The number of points a bake pass wrote (0 when it wrote no file).
size_t BakedPoints(const std::string& path) {
  if (!std::filesystem::exists(path)) return 0;
  auto cloud = LoadPtc(path);
  EXPECT_TRUE(cloud.has_value()) << cloud.message();
  return cloud ? cloud->size() : 0;
}

// Renders a square at z = 2 in front of a baking square at z = 4 (and a
// one-sided baking disc facing away), with the given Attribute "cull" on
// the baking objects; returns the points baked.
size_t BakeBehind(const std::string& cull, const std::string& name, int64_t* occluded) {
  const std::string baked = TestDir() + name + ".ptc";
  std::filesystem::remove(baked);
  std::ofstream(TestDir() + "bakes.sl") << "surface bakes(string f = \"\") { float r = 1; bake3d(f, \"\", P, N, \"r\", r); Ci = 1; Oi = 1; }\n";
  const std::string rib = std::string(kFrame) + "Projection \"orthographic\"\nDisplay \"" + TestDir() + name +
                          ".tif\" \"file\" \"rgba\"\nWorldBegin\n"
                          "AttributeBegin\nSurface \"constant\"\nPolygon \"P\" [-1 -1 2  1 -1 2  1 1 2  -1 1 2]\nAttributeEnd\n"
                          "AttributeBegin\n" + cull + "Surface \"bakes\" \"string f\" \"" + baked + "\"\n" +
                          "Polygon \"P\" [-0.5 -0.5 4  0.5 -0.5 4  0.5 0.5 4  -0.5 0.5 4]\n"
                          "AttributeEnd\nWorldEnd\n";
  Renderer renderer(DirectConfig());
  EXPECT_TRUE(ri::ParseRibString(rib, renderer).ok());
  EXPECT_TRUE(renderer.Result().ok()) << renderer.Result().message();
  *occluded = renderer.Frames().empty() ? -1 : renderer.Frames()[0].occluded;
  return BakedPoints(baked);
}

TEST(Features, CullHiddenZeroShadesHiddenGrids) {
  int64_t occludedCulled = 0, occludedKept = 0;
  EXPECT_EQ(BakeBehind("", "culled", &occludedCulled), 0u);  // wholly hidden: never shaded
  EXPECT_GT(occludedCulled, 0);
  const size_t kept = BakeBehind("Attribute \"cull\" \"hidden\" [0]\n", "kept", &occludedKept);
  EXPECT_EQ(occludedKept, 0);
  // The square is 16x16 pixels at ShadingRate 1: at least its 256 micropolygons' points.
  EXPECT_GE(kept, 256u);
}

// A one-sided disc facing away from the camera (its normal +z, the eye at -z... turned round):
size_t BakeBackfacing(const std::string& cull, const std::string& name) {
  const std::string baked = TestDir() + name + ".ptc";
  std::filesystem::remove(baked);
  std::ofstream(TestDir() + "bakes.sl") << "surface bakes(string f = \"\") { float r = 1; bake3d(f, \"\", P, N, \"r\", r); Ci = 1; Oi = 1; }\n";
  const std::string rib = std::string(kFrame) + "Projection \"orthographic\"\nDisplay \"" + TestDir() + name +
                          ".tif\" \"file\" \"rgba\"\nWorldBegin\nSides 1\n" + cull + "Surface \"bakes\" \"string f\" \"" +
                          baked + "\"\nTranslate 0 0 3\nDisk 0 0.5 360\nReverseOrientation\nTranslate 0 0 1\nDisk 0 0.5 360\nWorldEnd\n";
  Renderer renderer(DirectConfig());
  EXPECT_TRUE(ri::ParseRibString(rib, renderer).ok());
  EXPECT_TRUE(renderer.Result().ok()) << renderer.Result().message();
  return BakedPoints(baked);
}

TEST(Features, CullBackfacingZeroShadesBackfacingGrids) {
  const size_t culled = BakeBackfacing("", "backculled");
  const size_t kept = BakeBackfacing("Attribute \"cull\" \"int backfacing\" [0]\n", "backkept");
  // One of the two discs faces the camera and bakes either way; the other
  // only with backfacing 0, as many points again.
  EXPECT_GT(culled, 100u);
  EXPECT_EQ(kept, 2 * culled);
}

}  // namespace
}  // namespace shl::reyes

namespace shl::reyes {
namespace {

// Orthographic 64x64 of [-2, 2]^2 (16 pixels a unit), constant shading.
std::string BlobbyFrame() {
  return std::string(kFrame) + "Projection \"orthographic\"\nScreenWindow -2 2 -2 2\nTranslate 0 0 5\n"
         "WorldBegin\nSurface \"constant\"\n";
}

// The ellipsoid matrix of a sphere blob of field radius s at (x, y, z).
std::string BlobMatrix(double s, double x, double y, double z) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%g 0 0 0  0 %g 0 0  0 0 %g 0  %g %g %g 1 ", s, s, s, x, y, z);
  return buf;
}

TEST(Features, BlobbySphereCoversItsDisc) {
  // One ellipsoid of matrix scale 2: the surface is the sphere of radius 1 (the field's half radius).
  Rendered r = RenderRib(BlobbyFrame() + "Blobby 1 [1001 0] [" + BlobMatrix(2, 0, 0, 0) + "] [\"\"]\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(ChannelSum(r.image, 3), kPi * 16 * 16, 0.01 * kPi * 16 * 16);
  EXPECT_EQ(r.image.At(32, 32)[3], 1.f);
  EXPECT_EQ(r.image.At(32, 49)[3], 0.f);
}

// Where, along the x axis, the sum of two blobs of field radius s centred
// at -c and c falls to the threshold: the surface's outer end.
double OuterEnd(double s, double c) {
  auto field = [&](double x) {
    double f = 0;
    for (double centre : {-c, c}) {
      const double r2 = (x - centre) * (x - centre) / (s * s);
      if (r2 < 1) f += (1 - r2) * (1 - r2) * (1 - r2);
    }
    return f;
  };
  double lo = c, hi = c + s;  // inside at the centre, outside at the field's edge
  for (int k = 0; k < 60; ++k) (field(0.5 * (lo + hi)) > BlobbyField::kThreshold ? lo : hi) = 0.5 * (lo + hi);
  return lo;
}

TEST(Features, BlobbyOperationsCombineFields) {
  // Added, two blobs 1.2 apart merge, and reach beyond their lone radius 0.75.
  const std::string two = BlobMatrix(1.5, -0.6, 0, 0) + BlobMatrix(1.5, 0.6, 0, 0);
  Rendered added = RenderRib(BlobbyFrame() + "Blobby 2 [1001 0 1001 16 0 2 0 1] [" + two + "] [\"\"]\nWorldEnd\n");
  Rendered biggest = RenderRib(BlobbyFrame() + "Blobby 2 [1001 0 1001 16 2 2 0 1] [" + two + "] [\"\"]\nWorldEnd\n");
  // Subtracted: the second carves the first.
  Rendered carved = RenderRib(BlobbyFrame() + "Blobby 2 [1001 0 1001 16 5 0 1] [" + BlobMatrix(2, 0, 0, 0) +
                              BlobMatrix(1.2, 1, 0, 0) + "] [\"\"]\nWorldEnd\n");
  for (const Rendered* r : {&added, &biggest, &carved}) ASSERT_TRUE(r->error.empty()) << r->error;
  // The covered length of the centre rows, in units.
  auto rowLength = [](const Image& img) {
    double covered = 0;
    for (int x = 0; x < 64; ++x) covered += 0.5 * (img.At(x, 31)[3] + img.At(x, 32)[3]);
    return covered / 16;
  };
  // The rows are 1/32 unit off the axis: the surface there is nearer by about y^2 / (2 R).
  EXPECT_NEAR(rowLength(added.image), 2 * OuterEnd(1.5, 0.6), 0.06);
  // max: the union of the two lone spheres of radius 0.75.
  EXPECT_NEAR(rowLength(biggest.image), 2 * (0.6 + 0.75), 0.06);
  EXPECT_GT(ChannelSum(added.image, 3), ChannelSum(biggest.image, 3));
  // The carved sphere: its centre still covered, its right side (x = 0.9) dented away.
  EXPECT_EQ(carved.image.At(32, 32)[3], 1.f);
  EXPECT_EQ(carved.image.At(32 + 14, 32)[3], 0.f);
  EXPECT_EQ(carved.image.At(32 - 14, 32)[3], 1.f);
}

TEST(Features, BlobbyVertexVariablesBlendByField) {
  // Two separate blobs, red and green: each keeps its own colour.
  Rendered r = RenderRib(BlobbyFrame() + "Blobby 2 [1001 0 1001 16 0 2 0 1] [" + BlobMatrix(1, -1, 0, 0) +
                         BlobMatrix(1, 1, 0, 0) + "] [\"\"] \"Cs\" [1 0 0  0 1 0]\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(r.image.At(16, 32)[0], 1, 1e-5);
  EXPECT_NEAR(r.image.At(16, 32)[1], 0, 1e-5);
  EXPECT_NEAR(r.image.At(48, 32)[1], 1, 1e-5);
  EXPECT_NEAR(r.image.At(48, 32)[0], 0, 1e-5);
}

TEST(Features, BadBlobbyIsSkippedWithAWarning) {
  // An operand that is not an earlier instruction; then a good one renders.
  Rendered r = RenderRib(BlobbyFrame() + "Blobby 1 [1001 0 0 2 0 5] [" + BlobMatrix(2, 0, 0, 0) +
                         "] [\"\"]\nBlobby 1 [1001 0] [" + BlobMatrix(2, 0, 0, 0) + "] [\"\"]\nWorldEnd\n");
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_NEAR(ChannelSum(r.image, 3), kPi * 16 * 16, 0.01 * kPi * 16 * 16);
}

}  // namespace
}  // namespace shl::reyes

namespace shl::reyes {
namespace {

// A square over the left half of an orthographic [-1,1]^2 view at 32x32,
// its shader writing myvar = 0.3 + 0.4 * s (s across the square).
std::string ChannelScene(const std::string& channel, const std::string& frameFilter) {
  std::ofstream(TestDir() + "myvar.sl") << "surface myvar(output varying float myvar = 0)\n"
                                            "{ myvar = 0.3 + 0.4 * s; Ci = 1; Oi = 1; }\n";
  return "Format 32 32 1\nQuantize \"rgba\" 0 0 0 0\nProjection \"orthographic\"\nPixelSamples 2 2\n"
         "Hider \"hidden\" \"jitter\" 0\nPixelFilter " + frameFilter + "\n" + channel +
         "Display \"channels.tif\" \"file\" \"rgba,myvar\"\nWorldBegin\nSurface \"myvar\"\n"
         "Polygon \"P\" [-1 -1 1  0 -1 1  0 1 1  -1 1 1]\nWorldEnd\n";
}

TEST(Features, DisplayChannelQuantizesItsOwnChannel) {
  Rendered plain = RenderRib(ChannelScene("DisplayChannel \"float myvar\"\n", "\"box\" 1 1"));
  Rendered quantized =
      RenderRib(ChannelScene("DisplayChannel \"float myvar\" \"quantize\" [0 255 0 255] \"dither\" [0]\n", "\"box\" 1 1"));
  ASSERT_TRUE(plain.error.empty()) << plain.error;
  ASSERT_TRUE(quantized.error.empty()) << quantized.error;
  ASSERT_EQ(quantized.image.channels, 5);
  int differ = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 16; ++x) {
      const float v = plain.image.At(x, y)[4], q = quantized.image.At(x, y)[4];
      EXPECT_FLOAT_EQ(q, std::round(v * 255) / 255) << x << "," << y;  // rounded, no dither
      differ += v != q;
      EXPECT_EQ(plain.image.At(x, y)[0], quantized.image.At(x, y)[0]);  // colour stays float
    }
  EXPECT_GT(differ, 0);
}

TEST(Features, DisplayChannelFiltersWithItsOwnFilter) {
  // The frame filters with a wide gaussian; myvar with a 1x1 box: at the
  // square's edge (x = 16) the colour bleeds over, myvar does not.
  Rendered r = RenderRib(ChannelScene(
      "DisplayChannel \"float myvar\" \"string filter\" \"box\" \"float[2] filterwidth\" [1 1]\n", "\"gaussian\" 4 4"));
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_GT(r.image.At(16, 16)[0], 0.05f);  // colour beyond the edge
  EXPECT_EQ(r.image.At(16, 16)[4], 0.f);
  // Inside: a box of one pixel is the mean of the pixel's samples, myvar linear in s: its value at the centre.
  EXPECT_NEAR(r.image.At(4, 16)[4], 0.3 + 0.4 * (4.5 / 16), 1e-5);
}

TEST(Features, DisplayChannelWithABadFilterIsIgnored) {
  // The channel is not declared then, so the display naming it is skipped with a warning: the frame still renders.
  RendererConfig c = DirectConfig();
  Renderer renderer(c);
  ASSERT_TRUE(ri::ParseRibString(ChannelScene("DisplayChannel \"float myvar\" \"string filter\" \"nosuch\"\n", "\"box\" 1 1"),
                                 renderer)
                  .ok());
  EXPECT_TRUE(renderer.Result().ok());
  ASSERT_EQ(renderer.Frames().size(), 1u);
}

}  // namespace
}  // namespace shl::reyes

namespace shl::reyes {
namespace {

TEST(Features, FrameStatisticsCountTheTextureCache) {
  // A 64x64 picture made into a texture (4 tiles of 64x64 at level 0 and
  // the coarser levels), read by a square that fills the frame.
  const std::string picture = TestDir() + "stats_picture.tif", tex = TestDir() + "stats.tx";
  Image img(128, 128, 3);
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x)
      for (int c = 0; c < 3; ++c) img.At(x, y)[c] = float((x / 16 + y / 16) % 2);
  ASSERT_TRUE(WriteImage(picture, img).ok());
  const std::string rib = "MakeTexture \"" + picture + "\" \"" + tex + "\" \"periodic\" \"periodic\" \"box\" 1 1\n" +
                          std::string(kFrame) + "Projection \"orthographic\"\nDisplay \"" + TestDir() +
                          "stats.tif\" \"file\" \"rgba\"\nWorldBegin\nSurface \"paintedplastic\" \"texturename\" \"" + tex +
                          "\"\nPolygon \"P\" [-1 -1 1  1 -1 1  1 1 1  -1 1 1]\nWorldEnd\n";
  Renderer renderer(DirectConfig());
  ASSERT_TRUE(ri::ParseRibString(rib, renderer).ok());
  ASSERT_TRUE(renderer.Result().ok()) << renderer.Result().message();
  ASSERT_EQ(renderer.Frames().size(), 1u);
  const FrameStats& s = renderer.Frames()[0].stats;
  EXPECT_EQ(s.textureFiles, 1);
  EXPECT_GE(s.textureTiles, 1);
  EXPECT_GT(s.textureBytesRead, 0);
  EXPECT_GE(s.textureMemory, s.textureBytesRead > 0 ? 1 : 0);
  EXPECT_GE(s.textureSeconds, 0);
}

}  // namespace
}  // namespace shl::reyes
