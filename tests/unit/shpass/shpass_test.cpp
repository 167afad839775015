// shpass end to end on a tiny scene: a 4 x 4 ground square (y = 0) under a
// 1 x 1 square at height 1, lit from straight above.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>
#include <tuple>

#include <gtest/gtest.h>

#include "ptc/ptccamera.h"
#include "ptc/ptcfile.h"
#include "tests/unit/tools/toolrun.h"
#include "util/imageio.h"

namespace shl {
namespace {

namespace fs = std::filesystem;
using tooltest::Outcome;

const std::string kBin = SHL_BINARY_DIR "/tools/";

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// The squares as RIB (normals up, so every point faces the light) and as
// OBJ (the occluders shbake traces).
const char* kGeometry = R"(AttributeBegin
Polygon "P" [-2 0 -2  2 0 -2  2 0 2  -2 0 2] "N" [0 1 0  0 1 0  0 1 0  0 1 0]
AttributeEnd
AttributeBegin
Polygon "P" [-0.5 1 -0.5  0.5 1 -0.5  0.5 1 0.5  -0.5 1 0.5] "N" [0 1 0  0 1 0  0 1 0  0 1 0]
AttributeEnd
)";
const char* kObj = R"(v -2 0 -2
v 2 0 -2
v 2 0 2
v -2 0 2
v -0.5 1 -0.5
v 0.5 1 -0.5
v 0.5 1 0.5
v -0.5 1 0.5
f 1 2 3
f 1 3 4
f 5 6 7
f 5 7 8
)";

// Camera and light of the pass file (the test projects world points with them).
const DVec3 kFrom(0, 5, -6), kAt(0, 0, 0), kUp(0, 1, 0);
const int kWidth = 64, kHeight = 48;
const double kFov = 50;

// The pass files' [scene]: the squares, that camera, files in out/.
const char* kTinyScene = R"([scene]
name = "tiny"
geometry = "tiny.rib"
output = "out"
resolution = [64, 48]
[scene.camera]
lookfrom = [0, 5, -6]
lookat = [0, 0, 0]
fov = 50
)";

// The SH chain, 256 rays a point.
const char* kShPasses = R"(
[pass.RenderSH]
samples = 16
bias = 0.01
[pass.BakeSHLighting]
[pass.MakeSH]
[pass.final]
)";

std::string PassFileText(const std::string& extra = "", const std::string& lightExtra = "") {
  return std::string(kTinyScene) + R"(
[[light]]
name = "key"
type = "distant"
from = [0, 10, 0]
to = [0, 0, 0]
coneangle = 30
)" + lightExtra + kShPasses + extra;
}

class ShPass : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tooltest::ProcessScratchDir("shpass") + ::testing::UnitTest::GetInstance()->current_test_info()->name() + "/";
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    WriteText(dir_ + "tiny.rib", kGeometry);
    WriteText(dir_ + "tiny.obj", kObj);
  }
  Outcome Shpass(const std::string& args) { return tooltest::RunIn(dir_, kBin + "shpass/shpass", args); }
  Outcome Tool(const std::string& name, const std::string& args) {
    return tooltest::RunIn(dir_, kBin + name + "/" + name, args);
  }
  std::string Out(const std::string& name) const { return dir_ + "out/" + name; }
  // Expects every one of lines in what `shpass plan ARGS` prints.
  void ExpectPlan(const std::string& args, std::initializer_list<std::string> lines) {
    const Outcome r = Shpass("plan " + args);
    EXPECT_EQ(r.code, 0) << r.err;
    for (const std::string& l : lines) EXPECT_NE(r.out.find(l), std::string::npos) << l << " in\n" << r.out;
  }
  // Writes text as tiny.toml and expects `shpass COMMAND tiny.toml` to fail
  // with one line naming the file and holding expect.
  void ExpectOneLineError(const std::string& command, const std::string& text, const std::string& expect) {
    WriteText(dir_ + "tiny.toml", text);
    const Outcome r = Shpass(command + " tiny.toml");
    EXPECT_EQ(r.code, 1) << expect;
    EXPECT_EQ(r.errLines(), 1) << r.err;
    EXPECT_NE(r.err.find("tiny.toml:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
  }
  // Files in out/ whose names say they are temporaries.
  int Temporaries() const {
    int n = 0;
    if (fs::is_directory(dir_ + "out"))
      for (const auto& e : fs::directory_iterator(dir_ + "out")) n += e.path().filename().string().find(".tmp") != std::string::npos;
    return n;
  }
  std::string dir_;
};

// Pixel value (red) of the image at a world point.
float At(const Image& image, const DVec3& world) {
  const PtcCamera cam = PtcCamera::LookAt(kFrom, kAt, kUp, kFov, kWidth, kHeight);
  DVec3 raster;
  EXPECT_TRUE(cam.Project(world, raster));
  const int x = int(raster.x), y = int(raster.y);
  EXPECT_TRUE(x >= 0 && y >= 0 && x < image.width && y < image.height) << x << " " << y;
  return image.At(std::clamp(x, 0, image.width - 1), std::clamp(y, 0, image.height - 1))[0];
}

// N.L of the ground at p for the light at (0, 10, 0) (shLight and aospot do
// not fall off with distance; matte is Kd diffuse()).
double Lambert(const DVec3& p) { return 10 / glm::length(DVec3(0, 10, 0) - p); }

// Cosine-weighted fraction of the hemisphere the 1 x 1 square at height 1
// covers seen from the point below its centre: four corner form factors.
double SquareFormFactorAtCentre() {
  const double a = 0.5, s = a / std::sqrt(1 + a * a);
  return 4 * (2 * s * std::atan(s)) / (2 * std::numbers::pi);
}

TEST_F(ShPass, TheSHPassesAgreeWithShbakeAndShrelightOnTheSamePoints) {
  WriteText(dir_ + "tiny.toml", PassFileText());
  Outcome r = Shpass("--threads 1 run tiny.toml");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"tiny.RenderSH.0001.ptc", "tiny.BakeSHLighting.key.0001.ptc", "tiny.MakeSH.key.0001.bkm",
                        "tiny.final.0001.tif", "tiny.RenderSH.0001.rib"})
    EXPECT_TRUE(fs::is_regular_file(Out(f))) << f;
  EXPECT_EQ(Temporaries(), 0);

  // shbake on RenderSH's own points with the same triangles: the same
  // coefficients up to the two bakes' sampling noise (256 rays each).
  const std::string sh = Out("tiny.RenderSH.0001.ptc");
  r = Tool("shbake", "-q " + sh + " ref.ptc --samples 256 --bands 4 --bias 0.01 --occluders tiny.obj");
  ASSERT_EQ(r.code, 0) << r.err;
  auto ours = LoadPtc(sh), ref = LoadPtc(dir_ + "ref.ptc");
  ASSERT_TRUE(ours.has_value() && ref.has_value());
  ASSERT_EQ(ours->size(), ref->size());
  ASSERT_GT(ours->size(), 50u);
  double worst = 0, sum = 0;
  int n = 0;
  for (int c = 0; c < 16; ++c) {
    char name[16];
    std::snprintf(name, sizeof name, "coeff_%02d", c);
    const int a = ours->ChannelIndex(name), b = ref->ChannelIndex(name);
    ASSERT_GE(a, 0);
    ASSERT_GE(b, 0);
    for (size_t i = 0; i < ours->size(); ++i) {
      const double d = std::abs(ours->channels[a][i] - ref->channels[b][i]);
      worst = std::max(worst, d);
      sum += d;
      ++n;
    }
  }
  // Against coeff_00 = 4 pi Y00 = 3.54 for a point that sees everything
  // (measured: mean 0.012, max 0.087).
  EXPECT_LT(sum / n, 0.02) << "mean";
  EXPECT_LT(worst, 0.15) << "max";

  // shrelight of that reference for the same distant light against
  // BakeSHLighting's "unoccluded", point by point (matched by position).
  r = Tool("shrelight", "-q ref.ptc relit.ptc --light dir:0,1,0");
  ASSERT_EQ(r.code, 0) << r.err;
  auto pass = LoadPtc(Out("tiny.BakeSHLighting.key.0001.ptc")), relit = LoadPtc(dir_ + "relit.ptc");
  ASSERT_TRUE(pass.has_value() && relit.has_value());
  std::map<std::tuple<float, float, float>, float> byPosition;
  const int u = relit->ChannelIndex("unoccluded");
  ASSERT_GE(u, 0);
  for (size_t i = 0; i < relit->size(); ++i)
    byPosition[{relit->positions[i].x, relit->positions[i].y, relit->positions[i].z}] = relit->channels[u][i];
  const int v = pass->ChannelIndex("unoccluded");
  ASSERT_GE(v, 0);
  double worstRelit = 0, sumRelit = 0, shadowed = 1;
  int matched = 0;
  for (size_t i = 0; i < pass->size(); ++i) {
    const Vec3 p = pass->positions[i];
    auto it = byPosition.find({p.x, p.y, p.z});
    if (it == byPosition.end()) continue;
    ++matched;
    const double d = std::abs(pass->channels[v][i] - it->second);
    worstRelit = std::max(worstRelit, d);
    sumRelit += d;
    if (std::abs(p.x) < 0.2 && std::abs(p.z) < 0.2 && p.y < 0.5) shadowed = std::min(shadowed, double(pass->channels[v][i]));
  }
  EXPECT_EQ(matched, int(pass->size()));
  // shRelight.sl reads the coefficients with texture3d, the disc-weighted
  // average of the neighbouring points (docs/sl-services.md), where
  // shrelight takes each point's own: they differ most at the shadow's edge
  // (measured: mean 0.039, max 0.17; on the very same coefficients 0.027
  // and 0.14, so most of it is the filter, not the bakes' noise).
  EXPECT_LT(sumRelit / std::max(matched, 1), 0.06);
  EXPECT_LT(worstRelit, 0.25);
  EXPECT_LT(shadowed, 0.5);  // under the square, straight towards the light (0.39)

  // The final image: lit ground at N.L, the shadow under the square dark.
  auto image = ReadImage(Out("tiny.final.0001.tif"));
  ASSERT_TRUE(image.has_value()) << image.message();
  const DVec3 lit(1.6, 0, 1.6), centre(0, 0, 0);
  EXPECT_NEAR(At(*image, lit), Lambert(lit), 0.06);
  EXPECT_LT(At(*image, centre), 0.4);
}

// --- shpass3: SH light sources (a lat-long map with its sun traced, SH
// coefficients) on the tiny scene, against closed forms and shrelight.

// The test's sky: radiance kSky everywhere but a sun disc of kSunDegrees
// (radius) towards kSunTowards whose texels add kSunIrradiance in all
// (irradiance at normal incidence); thesis layout, map +z = world +y.
constexpr double kSky = 0.06, kSunIrradiance = 0.5, kSunDegrees = 2;
const DVec3 kSunTowards = glm::normalize(DVec3(0, std::sin(glm::radians(70.0)), -std::cos(glm::radians(70.0))));

// The thesis layout's texel direction in map space (z up), and the map's
// directions in a y-up world (map x -> x, y -> -z, z -> y).
DVec3 MapTexelDirection(double x, double y, int w, int h) {
  const double phi = 2 * std::numbers::pi * x / w, theta = std::numbers::pi * y / h;
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}
DVec3 WorldFromMap(const DVec3& m) { return {m.x, m.z, -m.y}; }

Image SkyMap(bool withSun) {
  const int w = 256, h = 128;
  Image map;
  map.width = w, map.height = h, map.channels = 3;
  map.pixels.assign(size_t(w) * h * 3, float(kSky));
  if (!withSun) return map;
  std::vector<std::pair<int, int>> disc;
  double discSolidAngle = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (glm::dot(WorldFromMap(MapTexelDirection(x + 0.5, y + 0.5, w, h)), kSunTowards) >=
          std::cos(glm::radians(kSunDegrees))) {
        disc.push_back({x, y});
        const double t0 = std::numbers::pi * y / h, t1 = std::numbers::pi * (y + 1) / h;
        discSolidAngle += 2 * std::numbers::pi / w * (std::cos(t0) - std::cos(t1));
      }
  EXPECT_GT(disc.size(), 4u);
  for (auto [x, y] : disc)
    for (int c = 0; c < 3; ++c) map.pixels[(size_t(y) * w + x) * 3 + c] = float(kSky + kSunIrradiance / discSolidAngle);
  return map;
}

// Form factor from the ground point p (normal up) to the 1 x 1 square at
// height 1 (facing down): (1/pi) integral of cos cos / d^2 over the square,
// by the midpoint rule on 200 x 200 cells.
double SquareFormFactor(const DVec3& p) {
  const int n = 200;
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) {
      const DVec3 q(-0.5 + (i + 0.5) / n, 1, -0.5 + (k + 0.5) / n);
      const double d2 = glm::dot(q - p, q - p), h = q.y - p.y;
      sum += h * h / (d2 * d2) / (double(n) * n);
    }
  return sum / std::numbers::pi;
}

// Matches points by position; returns the mean and max |a - b| of channel
// (component 0) over the points of a, and how many matched.
struct CloudDifference {
  double mean = 0, max = 0;
  size_t matched = 0;
};
CloudDifference CompareClouds(const PtcCloud& a, const PtcCloud& b, const std::string& channel) {
  std::map<std::tuple<float, float, float>, float> byPosition;
  const int cb = b.ChannelIndex(channel), ca = a.ChannelIndex(channel);
  EXPECT_GE(ca, 0);
  EXPECT_GE(cb, 0);
  if (ca < 0 || cb < 0) return {};
  const size_t strideA = a.channels[ca].size() / std::max<size_t>(a.size(), 1);
  const size_t strideB = b.channels[cb].size() / std::max<size_t>(b.size(), 1);
  for (size_t i = 0; i < b.size(); ++i)
    byPosition[{b.positions[i].x, b.positions[i].y, b.positions[i].z}] = b.channels[cb][i * strideB];
  CloudDifference d;
  for (size_t i = 0; i < a.size(); ++i) {
    auto it = byPosition.find({a.positions[i].x, a.positions[i].y, a.positions[i].z});
    if (it == byPosition.end()) continue;
    const double e = std::abs(a.channels[ca][i * strideA] - it->second);
    d.mean += e, d.max = std::max(d.max, e), ++d.matched;
  }
  d.mean /= std::max<size_t>(d.matched, 1);
  return d;
}

// The value of a cloud's channel (component 0) at the point nearest to p.
float NearestValue(const PtcCloud& c, const std::string& channel, const DVec3& p) {
  const int ch = c.ChannelIndex(channel);
  EXPECT_GE(ch, 0);
  if (ch < 0 || c.size() == 0) return 0;
  const size_t stride = c.channels[ch].size() / c.size();
  size_t best = 0;
  double bestD = 1e30;
  for (size_t i = 0; i < c.size(); ++i) {
    const double d = glm::length(DVec3(c.positions[i]) - p);
    if (d < bestD) bestD = d, best = i;
  }
  return c.channels[ch][best * stride];
}

const std::string kEnvironmentPassFile = std::string(kTinyScene) + R"(
[[light]]
name = "sky"
type = "latlong"
map = "sky.exr"
up = "y"
trace_sun = true
[[light]]
name = "fill"
type = "sh"
map = "fill.json"
)" + kShPasses;

TEST_F(ShPass, SHLightSourcesAgreeWithShrelightAndTheClosedForms) {
  ASSERT_TRUE(WriteImage(dir_ + "sky.exr", SkyMap(true)).ok());
  ASSERT_TRUE(WriteImage(dir_ + "uniform.exr", SkyMap(false)).ok());
  // The uniform sky as shenv writes it: L_00 = 4 pi Y_00 kSky = 2 sqrt(pi) kSky.
  const double l00 = 2 * std::sqrt(std::numbers::pi) * kSky;
  WriteText(dir_ + "fill.json", "{\"bands\":1,\"coefficients\":[[" + std::to_string(l00) + "," + std::to_string(l00) +
                                    "," + std::to_string(l00) + "]]}");
  WriteText(dir_ + "tiny.toml", kEnvironmentPassFile);
  Outcome r = Shpass("--threads 1 run tiny.toml");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string rib = Shpass("rib tiny.toml --pass final").out;
  EXPECT_NE(rib.find("LightSource \"shEnvLight\""), std::string::npos) << rib;
  EXPECT_NE(rib.find("LightSource \"shSunLight\""), std::string::npos) << rib;
  // The sun's shadow rays take a hit's opacity from its shader (a cut-out
  // keeps its transparent shadow), not from its Opacity attribute.
  EXPECT_EQ(rib.find("transmissionhitmode"), std::string::npos) << rib;
  EXPECT_NE(Shpass("rib tiny.toml --pass RenderSH").out.find("\"float Diffuse\" [1]"), std::string::npos);

  // The point-cloud path on RenderSH's own points: shbake's diffuse
  // transfer with the same triangles, relit by shrelight with the residual
  // sky (the map without its sun: uniform) for the clouds, and with the
  // whole map and its sun traced for the final image.
  const std::string sh = Out("tiny.RenderSH.0001.ptc");
  r = Tool("shbake", "-q " + sh + " ref.ptc --samples 256 --bands 4 --bias 0.01 --transfer diffuse --occluders tiny.obj");
  ASSERT_EQ(r.code, 0) << r.err;
  r = Tool("shrelight", "-q ref.ptc residual.ptc --light env:uniform.exr --map-up y");
  ASSERT_EQ(r.code, 0) << r.err;
  r = Tool("shrelight", "-q ref.ptc hybrid.ptc --light env:sky.exr --map-up y --trace-sun --occluders tiny.obj "
                        "--transfer diffuse");
  ASSERT_EQ(r.code, 0) << r.err;
  auto residual = LoadPtc(dir_ + "residual.ptc"), hybrid = LoadPtc(dir_ + "hybrid.ptc");
  ASSERT_TRUE(residual.has_value() && hybrid.has_value());
  for (const char* light : {"sky", "fill"}) {
    auto pass = LoadPtc(Out(std::string("tiny.BakeSHLighting.") + light + ".0001.ptc"));
    ASSERT_TRUE(pass.has_value()) << light;
    const CloudDifference d = CompareClouds(*pass, *residual, "irradiance");
    EXPECT_EQ(d.matched, pass->size()) << light;
    // Against pi kSky = 0.188 for a point that sees the whole sky (measured:
    // mean 0.0024, max 0.0081: the two bakes' noise and texture3d's filter).
    EXPECT_LT(d.mean, 0.006) << light;
    EXPECT_LT(d.max, 0.025) << light;
  }

  // The final image: both lights' sky, pi kSky (1 - form factor of the
  // square) each, plus the sun at N.L where the square does not shadow it.
  auto image = ReadImage(Out("tiny.final.0001.tif"));
  ASSERT_TRUE(image.has_value()) << image.message();
  const double sunCosine = kSunTowards.y;
  const DVec3 lit(1.4, 0, 1.4), shadowed(0, 0, std::cos(glm::radians(70.0)) / std::sin(glm::radians(70.0)));
  const double skyLit = std::numbers::pi * kSky * (1 - SquareFormFactor(lit));
  const double skyShadowed = std::numbers::pi * kSky * (1 - SquareFormFactor(shadowed));
  // Measured: lit 0.843 (closed form 0.841, shrelight 0.840), in the
  // shadow 0.318 (0.299 and 0.299: the brick map's filter averages the sky
  // under the square with its less occluded surroundings).
  EXPECT_NEAR(At(*image, lit), 2 * skyLit + kSunIrradiance * sunCosine, 0.03);
  EXPECT_NEAR(At(*image, shadowed), 2 * skyShadowed, 0.03);
  // And shrelight's hybrid there, with the fill's sky added.
  EXPECT_NEAR(At(*image, lit), NearestValue(*hybrid, "irradiance", lit) + skyLit, 0.03);
  EXPECT_NEAR(At(*image, shadowed), NearestValue(*hybrid, "irradiance", shadowed) + skyShadowed, 0.03);

  // A changed map remakes the relight, its brick map and the image, not the bake.
  ASSERT_TRUE(WriteImage(dir_ + "sky.exr", SkyMap(false)).ok());
  ExpectPlan("tiny.toml", {"skip   RenderSH frame 1", "run    BakeSHLighting sky frame 1", "skip   BakeSHLighting fill frame 1",
                           "run    final frame 1"});
}

// --- shpass4: the final pass' float image and its default filter radius.
// A uniform sky ten times the test's (irradiance pi 0.6 = 1.88 where nothing
// occludes: above what an 8-bit image holds), the whole sky through SH.
TEST_F(ShPass, TheFinalPassWritesFloatImagesAndFiltersAtItsMicropolygonSize) {
  Image bright = SkyMap(false);
  for (float& v : bright.pixels) v *= 10;
  ASSERT_TRUE(WriteImage(dir_ + "bright.exr", bright).ok());
  WriteText(dir_ + "tiny.toml", std::string(kTinyScene) + R"(
[[light]]
name = "sky"
type = "latlong"
map = "bright.exr"
up = "y"
[pass.RenderSH]
samples = 16
shadingrate = 1
[pass.BakeSHLighting]
[pass.MakeSH]
maxerror = 0
[pass.final]
format = "exr"
[pass.finalWide]
kind = "final"
format = "exr"
filterradius = 0.5
)");
  const Outcome r = Shpass("--threads 1 run tiny.toml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(Out("tiny.final.0001.tif")));
  // The default radius: half a pixel's footprint at the look-at distance
  // (shading rate 1), 0.0759 here.
  const double distance = glm::length(kAt - kFrom);
  const double radius = 0.5 * 2 * distance * std::tan(glm::radians(kFov / 2)) / kHeight;
  const std::string rib = Shpass("rib tiny.toml --pass final").out;
  const size_t at = rib.find("\"float shFilterRadius\" [");
  ASSERT_NE(at, std::string::npos) << rib;
  EXPECT_NEAR(std::stod(rib.substr(at + 24)), radius, 1e-6);
  EXPECT_NE(rib.find("Quantize \"rgba\" 0 0 0 0"), std::string::npos) << rib;

  auto image = ReadImage(Out("tiny.final.0001.exr")), wide = ReadImage(Out("tiny.finalWide.0001.exr"));
  ASSERT_TRUE(image.has_value()) << image.message();
  ASSERT_TRUE(wide.has_value()) << wide.message();
  // Unclipped: the lit ground at the closed form (1.86, measured 1.861).
  const double sky = std::numbers::pi * 10 * kSky;
  const DVec3 lit(1.4, 0, 1.4);
  EXPECT_NEAR(At(*image, lit), sky * (1 - SquareFormFactor(lit)), 0.03);
  // Across the square's soft shadow (x from -1.5 to 1.5 under its centre
  // line) against the closed form: the default radius reads the bake's
  // finest level (measured RMS 0.017, at most 0.028 at the centre), 0.5
  // world units a level blurred over half the square (RMS 0.034; the
  // centre 0.072 too bright).
  double sumDefault = 0, sumWide = 0, maxDefault = 0;
  int n = 0;
  for (double x = -1.5; x <= 1.5; x += 0.25, ++n) {
    const DVec3 p(x, 0, 0);
    const double exact = sky * (1 - SquareFormFactor(p));
    const double d = At(*image, p) - exact, w = At(*wide, p) - exact;
    sumDefault += d * d, sumWide += w * w, maxDefault = std::max(maxDefault, std::abs(d));
  }
  const double rmsDefault = std::sqrt(sumDefault / n), rmsWide = std::sqrt(sumWide / n);
  EXPECT_LT(maxDefault, 0.045);
  EXPECT_LT(rmsDefault, 0.025);
  EXPECT_LT(rmsDefault, 0.75 * rmsWide) << rmsDefault << " " << rmsWide;
  EXPECT_GT(At(*wide, DVec3(0, 0, 0)) - At(*image, DVec3(0, 0, 0)), 0.025);

  // format is a beauty pass' key only.
  ExpectOneLineError("plan", std::string(kTinyScene) + "[pass.RenderSH]\nformat = \"exr\"\n", "unknown key 'pass.RenderSH.format'");
  ExpectOneLineError("plan", std::string(kTinyScene) + "[pass.AO]\nformat = \"png\"\n", "format");
}

// --- shpass5: trace_sun defaults to "auto": a map whose brightest cone
// holds kDominantLightShare of its light has that sun traced, a map
// without one goes whole through SH; true and false force either.
// The test sky's sun: 0.5 of irradiance against 4 pi 0.06 of sky, a share
// of 0.5 / (0.5 + 0.754) = 0.40 (the final RIB prints it).
TEST_F(ShPass, TraceSunAutoTracesOnlyADominantSun) {
  ASSERT_TRUE(WriteImage(dir_ + "sky.exr", SkyMap(true)).ok());
  ASSERT_TRUE(WriteImage(dir_ + "uniform.exr", SkyMap(false)).ok());
  const auto finalRib = [&](const std::string& map, const std::string& extra) {
    WriteText(dir_ + "tiny.toml", std::string(kTinyScene) + "[[light]]\nname = \"sky\"\ntype = \"latlong\"\nmap = \"" +
                                      map + "\"\nup = \"y\"\n" + extra + kShPasses);
    const Outcome r = Shpass("rib tiny.toml --pass final");
    EXPECT_EQ(r.code, 0) << r.err;
    return r.out;
  };
  // The number of shSunLight, and their summed irradiance (red).
  double summed = 0;
  const auto suns = [&summed](const std::string& rib) {
    size_t n = 0;
    summed = 0;
    for (size_t at = rib.find("LightSource \"shSunLight\""); at != std::string::npos;
         at = rib.find("LightSource \"shSunLight\"", at + 1)) {
      const size_t c = rib.find("\"color lightcolor\" [", at);
      if (c != std::string::npos) summed += std::stod(rib.substr(c + 20));
      ++n;
    }
    return n;
  };
  // One light a direction of the sun's 16 samples (the 2-degree disc
  // covers a few texels), carrying the sun's whole irradiance.
  const std::string automatic = finalRib("sky.exr", "");
  EXPECT_GE(suns(automatic), 2u) << automatic;
  EXPECT_LE(suns(automatic), 16u) << automatic;
  EXPECT_NEAR(summed, kSunIrradiance, 0.01 * kSunIrradiance) << automatic;
  const size_t at = automatic.find("cone holds ");
  ASSERT_NE(at, std::string::npos) << automatic;
  EXPECT_NEAR(std::stod(automatic.substr(at + 11)), 100 * kSunIrradiance / (kSunIrradiance + 4 * std::numbers::pi * kSky), 1.5);
  EXPECT_EQ(finalRib("sky.exr", "trace_sun = \"auto\"\n"), automatic);
  EXPECT_EQ(suns(finalRib("sky.exr", "trace_sun = false\n")), 0u);
  const std::string uniform = finalRib("uniform.exr", "");
  EXPECT_EQ(suns(uniform), 0u) << uniform;
  EXPECT_NE(uniform.find("no dominant sun"), std::string::npos) << uniform;
  // Forced: traced even though there is nothing to trace (one light of no intensity).
  EXPECT_GE(suns(finalRib("uniform.exr", "trace_sun = true\n")), 1u);
  ExpectOneLineError("plan", std::string(kTinyScene) + "[[light]]\nname = \"sky\"\ntype = \"latlong\"\nmap = \"sky.exr\"\n" +
                                 "trace_sun = \"maybe\"\n" + kShPasses,
                     "light.trace_sun: expected true, false or \"auto\"");
}

TEST_F(ShPass, BadSHLightSourcesAreOneLineNamingTheFile) {
  Image square;
  square.width = square.height = 8, square.channels = 3;
  square.pixels.assign(8 * 8 * 3, 1.0f);
  ASSERT_TRUE(WriteImage(dir_ + "square.exr", square).ok());
  const std::string sky = "[[light]]\nname = \"sky\"\ntype = \"latlong\"\n";
  struct Case {
    std::string text, expect;
  };
  const Case cases[] = {
      {PassFileText("", sky + "map = \"missing.exr\"\n"), "missing.exr: no such file"},
      {PassFileText("", sky + "map = \"square.exr\"\n"), "square.exr: 8x8 is not a lat-long map"},
      {PassFileText("", sky + "map = \"square.exr\"\nlayout = \"mercator\"\n"),
       "light.layout: 'mercator' is not one of thesis, blender"},
      {PassFileText("", sky + "map = \"square.exr\"\nwindow = \"box\"\n"),
       "light.window: 'box' is not one of none, hanning, lanczos"},
      {PassFileText("", sky + "map = \"square.exr\"\nsun_cone = 90\n"), "light.sun_cone: 90 is outside"},
      {PassFileText("", "[[light]]\nname = \"c\"\ntype = \"sh\"\nmap = \"square.exr\"\ntrace_sun = true\n"),
       "unknown key 'light.trace_sun'"},
      {PassFileText("", sky), "a latlong light needs map"},
      {[] {
         std::string t = PassFileText();
         return t.insert(t.find("[pass.RenderSH]\n") + 16, "transfer = \"diffuse\"\n");
       }(),
       "needs pass 'RenderSH' to bake transfer = \"visibility\""},
  };
  for (const Case& c : cases) ExpectOneLineError("plan", c.text, c.expect);
}

TEST_F(ShPass, PassesAreRemadeOnlyWhenTheirInputsOrParametersChange) {
  WriteText(dir_ + "tiny.toml", PassFileText());
  ASSERT_EQ(Shpass("run tiny.toml").code, 0);
  Outcome r = Shpass("plan tiny.toml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("run "), std::string::npos) << r.out;
  r = Shpass("run tiny.toml");
  EXPECT_NE(r.out.find("0 jobs run"), std::string::npos) << r.out;

  // Brighter light: only the final pass reads the intensity.
  WriteText(dir_ + "tiny.toml", PassFileText("", "intensity = 2\n"));
  ExpectPlan("tiny.toml", {"skip   RenderSH frame 1", "skip   BakeSHLighting key frame 1", "run    final frame 1",
                           "parameters changed"});
  r = Shpass("run tiny.toml");
  EXPECT_NE(r.out.find("1 job run"), std::string::npos) << r.out;

  // New geometry: everything downstream of it.
  fs::last_write_time(dir_ + "tiny.rib", fs::file_time_type::clock::now() + std::chrono::seconds(5));
  ExpectPlan("tiny.toml", {"run    RenderSH frame 1", "tiny.rib is newer than", "run    MakeSH key frame 1"});
  // --reuse keeps the bake; the relight and what follows still see new geometry.
  ExpectPlan("tiny.toml --reuse RenderSH", {"skip   RenderSH frame 1                         reused"});
  // --pass: only that pass and what it reads.
  ExpectPlan("tiny.toml --pass RenderSH", {"skip   final frame 1                            not asked for"});
  fs::last_write_time(dir_ + "tiny.rib", fs::file_time_type::clock::now() - std::chrono::seconds(60));
  ExpectPlan("tiny.toml --force MakeSH",
             {"run    MakeSH key frame 1                       forced", "run    final frame 1", "skip   BakeSHLighting"});
  // rib: the pass' RIB names the final files, never temporaries.
  r = Shpass("rib tiny.toml --pass final");
  EXPECT_NE(r.out.find("LightSource \"shLight\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tiny.final.0001.tif"), std::string::npos);
  EXPECT_EQ(r.out.find(".tmp"), std::string::npos);
}

TEST_F(ShPass, FramesNameTheirGeometryAndFiles) {
  std::string text = PassFileText();
  text.replace(text.find("geometry = \"tiny.rib\""), 21, "geometry = \"tiny.$FRAME.rib\"\nframes = [1, 2]");
  WriteText(dir_ + "tiny.toml", text);
  Outcome r = Shpass("plan tiny.toml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("tiny.0001.rib: no such file"), std::string::npos) << r.err;
  WriteText(dir_ + "tiny.0001.rib", kGeometry);
  WriteText(dir_ + "tiny.0002.rib", kGeometry);
  ExpectPlan("tiny.toml", {"run    RenderSH frame 1", "run    final frame 2", "tiny.final.0002.tif is missing"});
  r = Shpass("plan tiny.toml --frames 2");
  EXPECT_EQ(r.out.find("frame 1"), std::string::npos) << r.out;
  r = Shpass("rib tiny.toml --pass RenderSH --frames 2");
  EXPECT_NE(r.out.find("FrameBegin 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tiny.0002.rib"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tiny.RenderSH.0002.ptc"), std::string::npos) << r.out;
  r = Shpass("plan tiny.toml --frames 2-3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("outside the scene's frames 1-2"), std::string::npos) << r.err;
}

TEST_F(ShPass, AnInterruptedRunKeepsFinishedPassesAndLeavesNoTemporaries) {
  WriteText(dir_ + "tiny.toml", PassFileText());
  ASSERT_EQ(Shpass("run tiny.toml --pass RenderSH").code, 0);
  // A renderer that hangs: shpass and it are interrupted (Ctrl-C reaches
  // the process group) while the relight runs.
  WriteText(dir_ + "hang.sh", "#!/bin/sh\ntouch \"$PWD/started\"\nexec sleep 30\n");
  fs::permissions(dir_ + "hang.sh", fs::perms::owner_all);
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    if (chdir(dir_.c_str()) != 0) _exit(126);
    setenv("SHPASS_SHRENDER", (dir_ + "hang.sh").c_str(), 1);
    execl((kBin + "shpass/shpass").c_str(), "shpass", "-q", "run", "tiny.toml", static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 300 && !fs::exists(dir_ + "started"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(fs::exists(dir_ + "started"));
  kill(-pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) != 0));
  EXPECT_TRUE(fs::is_regular_file(Out("tiny.RenderSH.0001.ptc")));
  EXPECT_FALSE(fs::exists(Out("tiny.BakeSHLighting.key.0001.ptc")));
  EXPECT_EQ(Temporaries(), 0);
  // The rerun continues after the bake.
  Outcome r = Shpass("run tiny.toml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("RenderSH frame 1:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 jobs run"), std::string::npos) << r.out;
}

// A SIGTERM to shpass alone (not its process group) ends its job too.
TEST_F(ShPass, AJobDiesWithShpass) {
  WriteText(dir_ + "tiny.toml", PassFileText());
  WriteText(dir_ + "hang.sh", "#!/bin/sh\necho $$ > \"$PWD/job.pid\"\nexec sleep 30\n");
  fs::permissions(dir_ + "hang.sh", fs::perms::owner_all);
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(dir_.c_str()) != 0) _exit(126);
    setenv("SHPASS_SHRENDER", (dir_ + "hang.sh").c_str(), 1);
    execl((kBin + "shpass/shpass").c_str(), "shpass", "-q", "run", "tiny.toml", static_cast<char*>(nullptr));
    _exit(127);
  }
  pid_t job = 0;
  for (int i = 0; i < 300 && job <= 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::ifstream in(dir_ + "job.pid");
    if (!(in >> job)) job = 0;
  }
  ASSERT_GT(job, 0);
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  // Gone, or a zombie waiting for a reaper.
  auto alive = [&] {
    std::ifstream stat("/proc/" + std::to_string(job) + "/stat");
    std::string pidField, comm, state;
    return stat >> pidField >> comm >> state && state != "Z";
  };
  for (int i = 0; i < 100 && alive(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(alive()) << "the job (pid " << job << ") outlived shpass";
  if (alive()) kill(job, SIGKILL);
  EXPECT_EQ(Temporaries(), 0);
}

TEST_F(ShPass, TheBaselinePassesShadowLikeTheirClosedForms) {
  WriteText(dir_ + "tiny.toml", PassFileText("[pass.AO]\nsamples = 256\n[pass.ShadowMap]\nmapsize = 256\n"));
  Outcome r = Shpass("run tiny.toml --pass AO --pass ShadowMap");
  ASSERT_EQ(r.code, 0) << r.err;
  const DVec3 lit(1.6, 0, 1.6), centre(0, 0, 0);
  auto ao = ReadImage(Out("tiny.AO.0001.tif"));
  ASSERT_TRUE(ao.has_value()) << ao.message();
  EXPECT_NEAR(At(*ao, centre), 1 - SquareFormFactorAtCentre(), 0.05);  // 0.761
  EXPECT_NEAR(At(*ao, lit), Lambert(lit), 0.06);
  auto shadow = ReadImage(Out("tiny.ShadowMap.0001.tif"));
  ASSERT_TRUE(shadow.has_value()) << shadow.message();
  EXPECT_LT(At(*shadow, centre), 0.02);
  EXPECT_NEAR(At(*shadow, lit), Lambert(lit), 0.06);
  EXPECT_TRUE(fs::is_regular_file(Out("tiny.ShadowMap.key.0001.shd")));
  r = Shpass("rib tiny.toml --pass ShadowMap");
  EXPECT_NE(r.out.find("MakeShadow"), std::string::npos);
}

// PointAO and AreaLight: their RIB (the renderer side lands with issue 13).
TEST_F(ShPass, ThePointBasedAndAreaLightPassesWriteTheirRib) {
  WriteText(dir_ + "tiny.toml", PassFileText("[pass.PointAO]\n[pass.AreaLight]\nsamples = 9\n"));
  Outcome r = Shpass("rib tiny.toml --pass PointAO");
  ASSERT_EQ(r.code, 0) << r.err;
  // The _area bake, then the beauty pass reading that cloud point-based.
  const size_t bake = r.out.find("Surface \"bake_area\" \"string filename\"");
  const size_t beauty = r.out.find("\"float pointbased\" [1] \"string filename\"");
  ASSERT_NE(bake, std::string::npos) << r.out;
  ASSERT_NE(beauty, std::string::npos) << r.out;
  EXPECT_LT(bake, beauty);
  EXPECT_NE(r.out.find("tiny.PointAO-area.0001.ptc", beauty), std::string::npos);
  // The _area bake runs at RenderSH's shading rate (10) unless
  // areashadingrate says otherwise; the beauty pass keeps its own (1).
  const size_t bakeRate = r.out.rfind("ShadingRate ", bake), beautyRate = r.out.rfind("ShadingRate ", beauty);
  ASSERT_NE(bakeRate, std::string::npos);
  EXPECT_EQ(r.out.compare(bakeRate, 14, "ShadingRate 10"), 0) << r.out;
  ASSERT_GT(beautyRate, bake);
  EXPECT_EQ(r.out.substr(beautyRate, 14), "ShadingRate 1\n") << r.out;
  WriteText(dir_ + "rate.toml", PassFileText("[pass.PointAO]\nareashadingrate = 4\n"));
  Outcome rated = Shpass("rib rate.toml --pass PointAO");
  ASSERT_EQ(rated.code, 0) << rated.err;
  EXPECT_NE(rated.out.find("ShadingRate 4\nHider \"null\""), std::string::npos) << rated.out;
  r = Shpass("rib tiny.toml --pass AreaLight");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("AreaLightSource \"arealight\" 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"integer nsamples\" [9]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Disk 0 0.5 360"), std::string::npos) << r.out;
  // Shadow rays take a hit's opacity from its shader (run without lights
  // where its Oi cannot depend on them), not from its Opacity attribute.
  EXPECT_EQ(r.out.find("transmissionhitmode"), std::string::npos) << r.out;
  ExpectPlan("tiny.toml --pass PointAO", {"run    PointAO area frame 1", "run    PointAO frame 1"});
  // A key of PointAO alone (this rewrites tiny.toml: last).
  ExpectOneLineError("plan", std::string(kTinyScene) + "[pass.AO]\nareashadingrate = 4\n",
                     "unknown key 'pass.AO.areashadingrate'");
}

// The area light, rendered: a 0.5-radius disk 10 units above the target, so
// nearly a point light; its intensity is scaled by the distance to the
// target squared (as the depth-map pass' shadowspot), so the lit ground is
// at N.L times (10 / distance)^2, and its samples are shadowed: the 1 x 1
// square at height 1 hides the whole disk from the point under its centre.
// (Unscaled and unshadowed, the thesis-sized scenes came out about 1/900 as
// bright as the other techniques and without a shadow.)
TEST_F(ShPass, TheAreaLightPassLightsLikeTheOthersAndShadows) {
  WriteText(dir_ + "tiny.toml", PassFileText("[pass.AreaLight]\nsamples = 16\n"));
  Outcome r = Shpass("run tiny.toml --pass AreaLight");
  ASSERT_EQ(r.code, 0) << r.err;
  auto image = ReadImage(Out("tiny.AreaLight.0001.tif"));
  ASSERT_TRUE(image.has_value()) << image.message();
  const DVec3 lit(1.6, 0, 1.6), centre(0, 0, 0);
  const double falloff = 100 / glm::dot(DVec3(0, 10, 0) - lit, DVec3(0, 10, 0) - lit);
  EXPECT_NEAR(At(*image, lit), Lambert(lit) * falloff, 0.05);  // 0.93
  EXPECT_LT(At(*image, centre), 0.02);
}

TEST_F(ShPass, BadPassFilesAreOneLineNamingTheFileAndNothingIsWritten) {
  struct Case {
    std::string text, expect;
  };
  const Case cases[] = {
      {PassFileText("[pass.extra]\nkind = \"final\"\nshadingrat = 1\n"), "unknown key 'pass.extra.shadingrat'"},
      {PassFileText("[pass.odd]\nkind = \"Wavelet\"\n"), "unknown kind 'Wavelet'"},
      {PassFileText("[pass.a]\nkind = \"AO\"\nafter = [\"b\"]\n[pass.b]\nkind = \"AO\"\nafter = [\"a\"]\n"), "cycle"},
      {PassFileText("[pass.x]\nkind = \"MakeSH\"\ninput = \"RenderSH\"\n"), "needs a BakeSHLighting pass"},
      {"[scene]\ngeometry = \"missing.rib\"\n[pass.RenderSH]\n", "missing.rib: no such file"},
      {"[scene\n", "tiny.toml:1:"},
  };
  for (const Case& c : cases) {
    ExpectOneLineError("run", c.text, c.expect);
    EXPECT_FALSE(fs::exists(dir_ + "out"));
  }
  // The output folder cannot be made: a file stands where it would be.
  WriteText(dir_ + "tiny.toml", PassFileText());
  WriteText(dir_ + "out", "");
  Outcome r = Shpass("run tiny.toml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("cannot be written"), std::string::npos) << r.err;
  fs::remove(dir_ + "out");
  // The renderer fails on the first pass: nothing kept, later passes not started.
  WriteText(dir_ + "tiny.rib", "Polygon \"P\" [0 0 0 1 0 0 1 1\n");
  r = Shpass("run tiny.toml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("shpass: " ), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("RenderSH frame 1: shrender failed"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Out("tiny.RenderSH.0001.ptc")));
  EXPECT_FALSE(fs::exists(Out("tiny.BakeSHLighting.key.0001.ptc")));
  EXPECT_EQ(Temporaries(), 0);
}

}  // namespace
}  // namespace shl
