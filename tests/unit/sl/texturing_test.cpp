// texture(), environment() and shadow() on small grids against analytic
// values: a linear ramp, a constant colour, a checker, a direction-coded
// lat-long map and a half-occluded depth map, all generated here.
#include <cmath>

#include <gtest/gtest.h>

#include "renderer/sl/texturing.h"
#include "services_testutil.h"
#include "util/imageio.h"
#include "util/texture.h"

namespace shl::sl {
namespace {

using testing::Grid;
using testing::Recorder;
using testing::RunOnGrid;
using testing::ScratchDir;
using testing::StGrid;

// R = s and G = t at texel centres (a linear ramp), B = 0.25 everywhere.
Image Ramp(int w, int h) {
  Image img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = img.At(x, y);
      p[0] = (x + 0.5f) / w, p[1] = (y + 0.5f) / h, p[2] = 0.25f;
    }
  return img;
}

const char* kRampShader =
    "surface t(string name = \"\"; output varying color c = 0; output varying float g = 0;"
    "          output varying float b = 0) {"
    " c = color texture(name, s, t); g = float texture(name[1], s, t); b = float texture(name[2], s, t); }";

void ExpectRamp(const Shader& sh, const Grid& g, float tol) {
  for (int i = 0; i < g.n(); ++i) {
    const float* c = sh.Value("c") + 3 * i;
    EXPECT_NEAR(c[0], g.s[i], tol) << i;
    EXPECT_NEAR(c[1], g.t[i], tol) << i;
    EXPECT_NEAR(c[2], 0.25f, tol) << i;
    EXPECT_NEAR(sh.Value("g")[i], g.t[i], tol) << i;  // channel 1
    EXPECT_NEAR(sh.Value("b")[i], 0.25f, tol) << i;   // channel 2
  }
}

TEST(Texturing, LinearRampFromAPlainExr) {
  ScratchDir dir;
  const std::string file = dir / "ramp.exr";
  ASSERT_TRUE(WriteImage(file, Ramp(64, 32)).ok());
  Grid g = StGrid(5, 4, 0.1f, 0.9f, 0.2f, 0.8f);
  auto sh = RunOnGrid(kRampShader, g, {{"name", file}});
  ASSERT_TRUE(sh);
  ExpectRamp(*sh, g, 2e-3f);  // half-float texels
}

TEST(Texturing, LinearRampFromAMipMappedTexture) {
  ScratchDir dir;
  const std::string file = dir / "ramp.tx";
  ASSERT_TRUE(MakeTexture(Ramp(128, 64), file, "clamp").ok());
  auto tex = TextureFile::Open(file);
  ASSERT_TRUE(tex) << tex.message();
  EXPECT_EQ(tex->channels(), 3);
  EXPECT_EQ(tex->width(), 128);
  // A coarse grid: footprints of ~0.2 select coarse MIP levels, which still
  // hold the same linear ramp away from the borders.
  Grid g = StGrid(4, 4, 0.3f, 0.7f, 0.3f, 0.7f);
  auto sh = RunOnGrid(kRampShader, g, {{"name", file}});
  ASSERT_TRUE(sh);
  ExpectRamp(*sh, g, 1e-3f);
}

TEST(Texturing, ImplicitStAndFourCornerForms) {
  ScratchDir dir;
  const std::string file = dir / "ramp.tx";
  ASSERT_TRUE(MakeTexture(Ramp(64, 64), file).ok());
  Grid g = StGrid(3, 3, 0.25f, 0.75f, 0.3f, 0.6f);
  auto sh = RunOnGrid(
      "surface t(string name = \"\"; output varying color a = 0; output varying color q = 0) {"
      " a = color texture(name);"
      " float d = 0.02;"
      " q = color texture(name, s, t, s + d, t, s, t + d, s + d, t + d); }",
      g, {{"name", file}});
  ASSERT_TRUE(sh);
  for (int i = 0; i < g.n(); ++i) {
    EXPECT_NEAR(sh->Value("a")[3 * i], g.s[i], 1e-3f);
    EXPECT_NEAR(sh->Value("a")[3 * i + 1], g.t[i], 1e-3f);
    EXPECT_NEAR(sh->Value("q")[3 * i], g.s[i] + 0.01f, 1e-3f);  // the quad's centre
    EXPECT_NEAR(sh->Value("q")[3 * i + 1], g.t[i] + 0.01f, 1e-3f);
  }
}

TEST(Texturing, ConstantColourAndFill) {
  ScratchDir dir;
  const std::string file = dir / "const.exr";
  Image img(8, 8, 3);
  for (int k = 0; k < 64; ++k) img.pixels[3 * k] = 0.5f, img.pixels[3 * k + 1] = 0.25f, img.pixels[3 * k + 2] = 2.f;
  ASSERT_TRUE(WriteImage(file, img).ok());
  Grid g = StGrid(3, 2, 0.f, 1.f, 0.f, 1.f);
  auto sh = RunOnGrid(
      "surface t(string name = \"\"; output varying color c = 0; output varying float f = 0) {"
      " c = color texture(name, s, t, \"wrap\", \"clamp\"); f = float texture(name[5], s, t, \"fill\", 0.75); }",
      g, {{"name", file}});
  ASSERT_TRUE(sh);
  for (int i = 0; i < g.n(); ++i) {
    EXPECT_NEAR(sh->Value("c")[3 * i], 0.5f, 1e-4f);
    EXPECT_NEAR(sh->Value("c")[3 * i + 1], 0.25f, 1e-4f);
    EXPECT_NEAR(sh->Value("c")[3 * i + 2], 2.f, 1e-4f);
    EXPECT_FLOAT_EQ(sh->Value("f")[i], 0.75f);  // no channel 5: the fill value
  }
}

TEST(Texturing, CheckerPointSamplesAndBlur) {
  ScratchDir dir;
  const std::string file = dir / "checker.tx";
  Image img(64, 64, 1);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) img.At(x, y)[0] = float(((x / 8) + (y / 8)) % 2);
  ASSERT_TRUE(MakeTexture(img, file, "periodic").ok());
  // Check centres: square (i, j) has centre ((i + 0.5) / 8, (j + 0.5) / 8).
  Grid g;
  g.u = 4, g.v = 1;
  g.topology = false;
  for (int k = 0; k < 4; ++k) {
    g.s.push_back((k + 0.5f) / 8);
    g.t.push_back((2 * k + 0.5f) / 8);
  }
  auto sh = RunOnGrid(
      "surface t(string name = \"\"; output varying float pt = 0; output varying float b = 0) {"
      " pt = float texture(name, s, t, \"filter\", \"closest\");"
      " b = float texture(name, s, t, \"blur\", 1); }",
      g, {{"name", file}});
  ASSERT_TRUE(sh);
  for (int k = 0; k < 4; ++k) {
    EXPECT_FLOAT_EQ(sh->Value("pt")[k], float((k + 2 * k) % 2)) << k;
    EXPECT_NEAR(sh->Value("b")[k], 0.5f, 0.05f) << k;  // blurred over the whole map
  }
}

TEST(Texturing, MissingTextureWarnsOnceAndGivesZero) {
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Grid g = StGrid(2, 2, 0.f, 1.f, 0.f, 1.f);
  const char* src =
      "surface t(string name = \"\"; output varying color c = 1) { c = color texture(name, s, t); }";
  for (int run = 0; run < 2; ++run) {
    auto sh = RunOnGrid(src, g, {{"name", "/nonexistent/missing.tx"}});
    ASSERT_TRUE(sh);
    for (int i = 0; i < 12; ++i) EXPECT_EQ(sh->Value("c")[i], 0.f);
  }
  ASSERT_EQ(rec.messages.size(), 1u);
  EXPECT_EQ(rec.messages[0].rfind("texture: /nonexistent/missing.tx: ", 0), 0u) << rec.messages[0];
  EXPECT_EQ(rec.messages[0].find('\n'), std::string::npos);
}

TEST(Texturing, BadOptionsAreRunTimeErrors) {
  Grid g = StGrid(2, 1, 0.f, 1.f, 0.f, 0.f);
  std::string error;
  EXPECT_FALSE(RunOnGrid("surface t() { float f = texture(\"x.tx\", s, t, \"blurr\", 1); }", g, {}, &error));
  EXPECT_EQ(error, "t.sl:1:25: texture: unknown option \"blurr\"");
  EXPECT_FALSE(RunOnGrid("surface t() { float f = texture(\"x.tx\", s, t, \"blur\", \"a\"); }", g, {}, &error));
  EXPECT_NE(error.find("option \"blur\" takes a float"), std::string::npos) << error;
  EXPECT_FALSE(RunOnGrid("surface t() { float f = texture(\"x.tx\", s, t, \"filter\", \"sinc2\"); }", g, {}, &error));
  EXPECT_NE(error.find("unknown filter \"sinc2\""), std::string::npos) << error;
}

TEST(Texturing, ChannelSuffix) {
  std::string file;
  int ch = -1;
  SplitTextureChannel("a.tx[12]", file, ch);
  EXPECT_EQ(file, "a.tx");
  EXPECT_EQ(ch, 12);
  SplitTextureChannel("a.tx", file, ch);
  EXPECT_EQ(file, "a.tx");
  EXPECT_EQ(ch, 0);
  SplitTextureChannel("a[x]", file, ch);
  EXPECT_EQ(file, "a[x]");
  SplitTextureChannel("[]", file, ch);
  EXPECT_EQ(file, "[]");
  // A literal name with a constant channel folds to the suffixed name.
  auto p = CompileShader("c.sl", "surface c() { float f = texture(\"x.tx\"[2], s, t); }");
  ASSERT_TRUE(p) << p.message();
  bool found = false;
  for (const Reg& r : p->regs)
    for (const std::string& v : r.sinit) found = found || v == "x.tx[2]";
  EXPECT_TRUE(found);
  EXPECT_FALSE(CompileShader("c.sl", "surface c() { float f = texture(\"x.tx\"[s], s, t); }"));
}

// ---- environment -----------------------------------------------------------

Vec3 LatLongTexelDirection(int x, int y, int w, int h) {
  float lon = float(2 * kPi) * (x + 0.5f) / w, colat = float(kPi) * (y + 0.5f) / h;
  return {std::sin(colat) * std::cos(lon), std::sin(colat) * std::sin(lon), std::cos(colat)};
}

TEST(Texturing, LatLongConventionIsRenderMans) {
  float s, t;
  LatLongFromDirection({1, 0, 0}, s, t);
  EXPECT_FLOAT_EQ(s, 0);
  EXPECT_FLOAT_EQ(t, 0.5f);
  LatLongFromDirection({0, 2, 0}, s, t);
  EXPECT_FLOAT_EQ(s, 0.25f);
  EXPECT_FLOAT_EQ(t, 0.5f);
  LatLongFromDirection({0, -1, 0}, s, t);
  EXPECT_FLOAT_EQ(s, 0.75f);
  LatLongFromDirection({0, 0, 1}, s, t);
  EXPECT_FLOAT_EQ(t, 0);  // north pole = top row
  LatLongFromDirection({0, 0, -3}, s, t);
  EXPECT_FLOAT_EQ(t, 1);
}

TEST(Texturing, EnvironmentReturnsTheDirectionCodedInTheMap) {
  ScratchDir dir;
  const std::string file = dir / "dirs.tx";
  const int w = 128, h = 64;
  Image img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Vec3 d = LatLongTexelDirection(x, y, w, h);
      float* p = img.At(x, y);
      p[0] = d.x, p[1] = d.y, p[2] = d.z;
    }
  ASSERT_TRUE(MakeTexture(img, file, "periodic").ok());
  const std::vector<Vec3> dirs = {{1, 0, 0}, {0, 1, 0}, {-1, -1, 0.5f}, {0.3f, -0.2f, -0.9f}, {-1, 0.01f, 0}};
  Grid g;
  g.u = int(dirs.size()), g.v = 1;
  g.topology = false;
  for (const Vec3& d : dirs) g.N.insert(g.N.end(), {d.x, d.y, d.z});
  auto sh = RunOnGrid(
      "surface t(string name = \"\"; output varying color c = 0; output varying color q = 0) {"
      " vector D = vector N; c = color environment(name, D);"
      " q = color environment(name, D, D, D, D); }",
      g, {{"name", file}});
  ASSERT_TRUE(sh);
  for (size_t k = 0; k < dirs.size(); ++k) {
    Vec3 want = glm::normalize(dirs[k]);
    for (int q = 0; q < 3; ++q) {
      EXPECT_NEAR(sh->Value("c")[3 * k + q], want[q], 0.03f) << k << " " << q;
      EXPECT_NEAR(sh->Value("q")[3 * k + q], want[q], 0.03f) << k << " " << q;
    }
  }
}

// ---- shadow ----------------------------------------------------------------

// A light at the origin looking down +z with an orthographic projection of
// [-2, 2]^2 onto the screen; an occluder at depth 5 covers x < 0.
std::string HalfOccludedDepthMap(const ScratchDir& dir) {
  DepthMap m;
  m.depth = Image(32, 32, 1, 1e30f);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 16; ++x) m.depth.At(x, y)[0] = 5.f;
  m.worldToCamera = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  m.worldToScreen = {0.5f, 0, 0, 0, 0, 0.5f, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  const std::string file = dir / "shadow.exr";
  EXPECT_TRUE(WriteDepthMap(file, m).ok());
  return file;
}

TEST(Texturing, DepthMapRoundTrip) {
  ScratchDir dir;
  auto m = ReadDepthMap(HalfOccludedDepthMap(dir));
  ASSERT_TRUE(m) << m.message();
  EXPECT_EQ(m->depth.width, 32);
  EXPECT_EQ(m->depth.At(3, 3)[0], 5.f);
  EXPECT_EQ(m->worldToScreen[0], 0.5f);
  EXPECT_EQ(m->worldToScreen[15], 1.f);
  ScratchDir other("other");
  ASSERT_TRUE(WriteImage(other / "plain.exr", Image(4, 4, 1)).ok());
  EXPECT_EQ(ReadDepthMap(other / "plain.exr").message(),
            other / "plain.exr" + ": not a depth map (no worldtocamera/worldtoscreen matrices)");
}

TEST(Texturing, ShadowOfAHalfOccludedMap) {
  ScratchDir dir;
  const std::string file = HalfOccludedDepthMap(dir);
  Grid g;
  g.u = 5, g.v = 1;
  g.topology = false;
  // Behind the occluder on the left, behind nothing on the right, on the
  // shadow edge, in front of the occluder, and outside the map.
  const std::vector<Vec3> pts = {{-1, 0.3f, 10}, {1, -0.4f, 10}, {0, 0, 10}, {-1, 0, 3}, {-5, 0, 10}};
  const std::vector<float> want = {1, 0, 0.5f, 0, 0};
  for (const Vec3& p : pts) g.P.insert(g.P.end(), {p.x, p.y, p.z});
  auto sh = RunOnGrid(
      "surface t(string name = \"\"; output varying float f = -1; output varying color c = -1;"
      "          output varying float q = -1) {"
      " f = shadow(name, P); c = color shadow(name, P, \"bias\", 0.1);"
      " vector d = vector(0.01, 0, 0); q = shadow(name, P - d, P + d, P - d, P + d); }",
      g, {{"name", file}});
  ASSERT_TRUE(sh);
  for (size_t k = 0; k < pts.size(); ++k) {
    EXPECT_NEAR(sh->Value("f")[k], want[k], 1e-5f) << k;
    EXPECT_NEAR(sh->Value("c")[3 * k + 1], want[k], 1e-5f) << k;
    EXPECT_NEAR(sh->Value("q")[k], want[k], 1e-5f) << k;
  }
}

TEST(Texturing, ShadowBlurSoftensTheEdge) {
  ScratchDir dir;
  const std::string file = HalfOccludedDepthMap(dir);
  // Points across the edge at x = -0.5 .. 0.5 (s = 0.375 .. 0.625).
  Grid g;
  g.u = 5, g.v = 1;
  for (int k = 0; k < 5; ++k) g.P.insert(g.P.end(), {-0.5f + 0.25f * k, 0, 10});
  auto sh = RunOnGrid(
      "surface t(string name = \"\"; output varying float f = -1) {"
      " f = shadow(name, P, \"blur\", 0.5, \"samples\", 256); }",
      g, {{"name", file}});
  ASSERT_TRUE(sh);
  // The filter box spans the grid step in s (0.0625) plus the blur (0.5):
  // the occluded fraction (s < 0.5) falls linearly across it.
  const float hs = 0.5f * (0.0625f + 0.5f);
  for (int k = 0; k < 5; ++k) {
    float sp = 0.375f + 0.0625f * k;
    EXPECT_NEAR(sh->Value("f")[k], (0.5f - sp + hs) / (2 * hs), 0.05f) << k;
  }
}

}  // namespace
}  // namespace shl::sl

namespace shl::sl {
namespace {

// A renderer whose every named space is the camera space.
class FlatHost : public ShadingHost {
 public:
  bool SpaceToCurrent(const std::string&, Matrix16& m) override {
    m = Matrix16{};
    return true;
  }
};

// shaders/shadowspot.sl: the spotlight's light is cut where the depth map
// has an occluder between the light and the point.
TEST(Texturing, ShadowspotLightIsShadowed) {
  ScratchDir dir;
  const std::string map = HalfOccludedDepthMap(dir);
  auto p = CompileFile(std::string(SHL_SOURCE_DIR) + "/shaders/shadowspot.sl");
  ASSERT_TRUE(p.ok()) << p.FirstError();
  Shader light(std::make_shared<Program>(p.shaders[0]));
  FlatHost host;
  light.SetHost(&host);
  light.SetGrid(2);
  ASSERT_TRUE(light.SetParameter("shadowname", map).ok());
  LightList lights;
  lights.Add(&light);
  // Two surface points at depth 10 inside the 30 degree cone: x < 0 is behind
  // the occluder at depth 5.
  const float P[6] = {-1, 0, 10, 1, 0, 10};
  IlluminanceQuery q;
  q.n = 2;
  q.P = P;
  std::vector<LightSample> out;
  ASSERT_TRUE(lights.Illuminate(q, out).ok());
  ASSERT_EQ(out.size(), 1u);
  // Unshadowed: cos^2 / d^2 with d^2 = 101, cos = 10 / sqrt(101).
  const float lit = (100.f / 101.f) / 101.f;
  EXPECT_NEAR(out[0].Cl[0], 0.f, 1e-6f);
  EXPECT_NEAR(out[0].Cl[3], lit, 1e-6f);
}

}  // namespace
}  // namespace shl::sl
