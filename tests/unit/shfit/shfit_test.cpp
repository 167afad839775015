// Inverse lighting: recover known SH lighting from synthetic images.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "shadeops/sh/basis.h"
#include "shadeops/sh/fit.h"
#include "shadeops/sh/irradiance.h"
#include "util/imageio.h"

namespace shl {
namespace {

// Known lighting, positive everywhere on the sphere.
std::vector<Vec3> TrueLighting() {
  return {{3.0f, 2.5f, 2.0f},    {0.30f, -0.2f, 0.1f},  {0.50f, 0.4f, 0.6f},
          {-0.20f, 0.1f, -0.3f}, {0.10f, -0.05f, 0.08f}, {-0.08f, 0.06f, 0.1f},
          {0.12f, 0.1f, -0.1f},  {0.05f, -0.1f, 0.07f},  {-0.1f, 0.08f, 0.05f}};
}

// A grey ball photographed in its camera frame but lit by lighting given in
// the z-up map frame: the normal n (camera frame) sees the map direction
// cameraToMap * n. Shaded with the 4x4 quadratic form of eq. 31 (a code path
// independent of the fitter's per-coefficient model).
Image RenderBallUnderMapLight(int size, double albedo, const std::vector<Vec3>& mapLighting,
                              const DMat3& cameraToMap) {
  Image img(size, size, 3, 0.f);
  ShIrradianceMatricesRgb m = ShIrradianceMatrices(mapLighting.data());
  const double c = size / 2.0, r = size / 2.0 - 2;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double nx = (x + 0.5 - c) / r, ny = -(y + 0.5 - c) / r;
      if (nx * nx + ny * ny >= 1) continue;
      const DVec3 n = cameraToMap * DVec3(nx, ny, std::sqrt(1 - nx * nx - ny * ny));
      Vec3 e = ShIrradiance(m, Vec3(n));
      float* p = img.At(x, y);
      for (int k = 0; k < 3; ++k) p[k] = float(albedo / kPi * e[k]);
    }
  return img;
}

// A ball lit by lighting given in its own camera frame.
Image RenderBall(int size, double albedo, const std::vector<Vec3>& lighting) {
  return RenderBallUnderMapLight(size, albedo, lighting, DMat3(1.0));
}

// The tolerance of the recovery tests: 2% of the coefficient, with a floor
// at 2% of 0.2 times the dominant (DC) term for the small ones.
double Tolerance(const std::vector<Vec3>& truth, int i, int c) {
  return 0.02 * std::max(std::abs(truth[i][c]), 0.2f * truth[0][c]);
}

TEST(ShFit, FrameToMapFollowsShrelightConventions) {
  // --map-up y: +y is the zenith, +x stays, +z (to the viewer) is map -y.
  const DMat3 y0 = ShFitFrameToMap(ShUpAxis::Y, 0);
  const DVec3 up = y0 * DVec3(0, 1, 0), right = y0 * DVec3(1, 0, 0), toViewer = y0 * DVec3(0, 0, 1);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(up[k], k == 2 ? 1 : 0, 1e-15);
    EXPECT_NEAR(right[k], k == 0 ? 1 : 0, 1e-15);
    EXPECT_NEAR(toViewer[k], k == 1 ? -1 : 0, 1e-15);
  }
  // Turning by 90 degrees counter-clockwise: the camera then faces map -x.
  const DVec3 facing = ShFitFrameToMap(ShUpAxis::Y, 90) * DVec3(0, 0, -1);
  EXPECT_NEAR(facing.x, -1, 1e-15);
  EXPECT_NEAR(facing.y, 0, 1e-15);
  // --map-up z: only the turn.
  const DVec3 x = ShFitFrameToMap(ShUpAxis::Z, 90) * DVec3(1, 0, 0);
  EXPECT_NEAR(x.x, 0, 1e-15);
  EXPECT_NEAR(x.y, 1, 1e-15);
  // The same as shrelight's map -> world matrix for --map-up y, transposed.
  const DMat3 worldFromMap(DVec3(1, 0, 0), DVec3(0, 0, -1), DVec3(0, 1, 0));
  const DMat3 diff = y0 - glm::transpose(worldFromMap);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(diff[i][j], 0.0);
}

// A ball rendered under known map-frame lighting and fitted, then rotated
// into the map frame, gives back the map-frame coefficients within 2%.
TEST(ShFit, MapFrameRecoversMapLightingWithin2Percent) {
  const auto truth = TrueLighting();
  struct Case { ShUpAxis up; double degrees; };
  for (const Case k : {Case{ShUpAxis::Y, 0}, Case{ShUpAxis::Y, 30}, Case{ShUpAxis::Z, -75}}) {
    const DMat3 toMap = ShFitFrameToMap(k.up, k.degrees);
    const Image img = RenderBallUnderMapLight(128, 0.8, truth, toMap);
    auto obs = ObservationsFromBall(img, 64, 64, 62);
    ASSERT_TRUE(obs) << obs.message();
    ShFitOptions options;
    options.albedo = 0.8;
    auto fit = ShFitLighting(*obs, options);
    ASSERT_TRUE(fit) << fit.message();
    ASSERT_TRUE(ShFitRotateLighting(*fit, toMap).ok());
    for (int i = 0; i < 9; ++i)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(fit->lighting[i][c], truth[i][c], Tolerance(truth, i, c))
            << "coefficient " << i << " channel " << c << " rotate " << k.degrees;
  }
  ShFitResult bad;
  bad.bands = 3;
  bad.lighting.assign(9, Vec3(1.f));
  EXPECT_FALSE(ShFitRotateLighting(bad, DMat3(2.0)).ok());
  bad.lighting.resize(4);
  EXPECT_FALSE(ShFitRotateLighting(bad, DMat3(1.0)).ok());
}

TEST(ShFit, PredictMatchesBruteForceIrradiance) {
  // B(n) = rho/pi * integral of L(w) max(n.w, 0) dw, by midpoint quadrature.
  auto L = TrueLighting();
  const int nt = 200, np = 400;
  for (Vec3 n : {Vec3(0, 0, 1), glm::normalize(Vec3(0.3f, -0.5f, 0.8f)), Vec3(-1, 0, 0)}) {
    DVec3 sum(0);
    std::vector<double> y(9);
    for (int i = 0; i < nt; ++i) {
      const double theta = (i + 0.5) * kPi / nt;
      for (int j = 0; j < np; ++j) {
        const double phi = (j + 0.5) * 2 * kPi / np;
        DVec3 w = DirectionFromSpherical(theta, phi);
        const double cosine = glm::dot(w, DVec3(n));
        if (cosine <= 0) continue;
        ShEvalGeneric(3, w, y.data());
        DVec3 radiance(0);
        for (int k = 0; k < 9; ++k) radiance += y[k] * DVec3(L[k]);
        sum += radiance * cosine * std::sin(theta) * (kPi / nt) * (2 * kPi / np);
      }
    }
    // Bands above 2 of max(cos,0) are dropped by the model; the lighting has
    // none, so prediction and quadrature agree up to quadrature error.
    Vec3 predicted = ShFitPredict(3, L, 0.8, n);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(predicted[k], 0.8 / kPi * sum[k], 2e-4) << k;
  }
}

TEST(ShFit, BallGeometry) {
  Image img(11, 11, 3, 1.f);
  auto obs = ObservationsFromBall(img, 5.5, 5.5, 5.0);
  ASSERT_TRUE(obs) << obs.message();
  bool sawCentre = false;
  for (const auto& o : *obs) {
    EXPECT_NEAR(glm::length(o.normal), 1.f, 1e-5);
    EXPECT_GE(o.normal.z, 0.f);
    if (glm::length(Vec2(o.normal)) < 1e-6) sawCentre = true;
  }
  EXPECT_TRUE(sawCentre);
  EXPECT_FALSE(ObservationsFromBall(img, 5.5, 5.5, 9.0));
  Image grey(11, 11, 1, 1.f);
  EXPECT_FALSE(ObservationsFromBall(grey, 5.5, 5.5, 5.0));
}

TEST(ShFit, RecoversNineCoefficientsWithin2Percent) {
  auto truth = TrueLighting();
  const double albedo = 0.7;
  Image img = RenderBall(160, albedo, truth);
  // Noise and specular highlights the robust loss must ignore.
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.f, 0.005f);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      float* p = img.At(x, y);
      if (p[0] == 0) continue;
      for (int k = 0; k < 3; ++k) p[k] *= 1 + noise(rng);
      const int dx = x - 100, dy = y - 55;
      if (dx * dx + dy * dy < 36)
        for (int k = 0; k < 3; ++k) p[k] += 5.f;  // a highlight blob
    }
  auto obs = ObservationsFromBall(img, 80, 80, 78);
  ASSERT_TRUE(obs) << obs.message();
  ShFitOptions options;
  options.albedo = albedo;
  auto fit = ShFitLighting(*obs, options);
  ASSERT_TRUE(fit) << fit.message();
  ASSERT_EQ(fit->lighting.size(), 9u);
  for (int i = 0; i < 9; ++i)
    for (int c = 0; c < 3; ++c) {
      // 2% of the coefficient, with a floor at 2% of the dominant (DC) term
      // for the small ones.
      const double tol = 0.02 * std::max(std::abs(truth[i][c]), 0.2f * truth[0][c]);
      EXPECT_NEAR(fit->lighting[i][c], truth[i][c], tol) << "coefficient " << i << " channel " << c;
    }

  // Without the robust loss the highlight pulls the solution far off.
  options.robustScale = 0;
  auto plain = ShFitLighting(*obs, options);
  ASSERT_TRUE(plain);
  double worst = 0;
  for (int i = 0; i < 9; ++i)
    worst = std::max(worst, double(std::abs(plain->lighting[i].r - truth[i].r)));
  EXPECT_GT(worst, 0.02 * truth[0].r);
}

TEST(ShFit, NormalMapInput) {
  auto truth = TrueLighting();
  Image beauty = RenderBall(64, 1.0, truth);
  Image normals(64, 64, 3, 0.f);
  const double c = 32, r = 30;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const double nx = (x + 0.5 - c) / r, ny = -(y + 0.5 - c) / r;
      if (nx * nx + ny * ny >= 1) continue;
      float* p = normals.At(x, y);
      p[0] = float(nx), p[1] = float(ny), p[2] = float(std::sqrt(1 - nx * nx - ny * ny));
    }
  auto obs = ObservationsFromNormalMap(beauty, normals, false);
  ASSERT_TRUE(obs) << obs.message();
  auto fit = ShFitLighting(*obs);
  ASSERT_TRUE(fit) << fit.message();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(fit->lighting[i].g, truth[i].g, 0.01 * truth[0].g) << i;
  Image small(8, 8, 3);
  EXPECT_FALSE(ObservationsFromNormalMap(beauty, small, false));
}

TEST(ShFit, RejectsBadInput) {
  std::vector<ShFitObservation> few(5, {Vec3(0, 0, 1), Vec3(1), 1.f});
  auto r = ShFitLighting(few);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("need at least 9"), std::string::npos) << r.message();
  ShFitOptions bad;
  bad.albedo = 0;
  EXPECT_FALSE(ShFitLighting(few, bad));
  bad = {};
  bad.bands = 0;
  EXPECT_FALSE(ShFitLighting(few, bad));
}

// A ball of radiance 3e38 needs lighting beyond the float range: an error,
// not inf in the JSON.
TEST(ShFit, LightingBeyondFloatRangeIsAnError) {
  Image img(32, 32, 3, 3e38f);
  auto obs = ObservationsFromBall(img, 16, 16, 14);
  ASSERT_TRUE(obs) << obs.message();
  auto fit = ShFitLighting(*obs);
  ASSERT_FALSE(fit);
  EXPECT_NE(fit.message().find("beyond the float range"), std::string::npos) << fit.message();
}

TEST(ShFitTool, BallToJson) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("shfit_tool_" + std::to_string(getpid()));
  fs::create_directories(dir);
  auto truth = TrueLighting();
  ASSERT_TRUE(WriteImage((dir / "ball.exr").string(), RenderBall(96, 1.0, truth)).ok());
  const std::string exe = std::string(SHL_BINARY_DIR) + "/tools/shfit/shfit";
  const std::string json = (dir / "light.json").string();
  std::string cmd = exe + " -q --ball " + (dir / "ball.exr").string() + " --center 48,48 --radius 46 -o " +
                    json + " --render " + (dir / "light.exr").string() + " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(json);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("\"bands\": 3"), std::string::npos) << text.str();
  // The default frame is the camera's, and the JSON says so.
  EXPECT_NE(text.str().find("\"frame\": \"camera\""), std::string::npos) << text.str();
  // The first coefficient's red value is printed first after "coefficients".
  const size_t at = text.str().find('[', text.str().find("coefficients"));
  const size_t open = text.str().find('[', at + 1);
  const double l00r = std::stod(text.str().substr(open + 1));
  EXPECT_NEAR(l00r, truth[0].r, 0.02 * truth[0].r);
  auto rendered = ReadImage((dir / "light.exr").string());
  ASSERT_TRUE(rendered) << rendered.message();
  EXPECT_EQ(rendered->width, 256);
  // A file name with a quote and a backslash stays valid JSON in "source".
  fs::copy_file(dir / "ball.exr", dir / "q\"b\\.exr");
  const std::string quoted = (dir / "quoted.json").string();
  cmd = exe + " -q --ball '" + (dir / "q\"b\\.exr").string() + "' --center 48,48 --radius 46 -o " + quoted +
        " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream qin(quoted);
  std::stringstream qtext;
  qtext << qin.rdbuf();
  EXPECT_NE(qtext.str().find("q\\\"b\\\\.exr\","), std::string::npos) << qtext.str();
  // Bad input: a missing file gives exit code 1 and no output file.
  const std::string missing = (dir / "none.json").string();
  cmd = exe + " --ball " + (dir / "nope.exr").string() + " --center 1,1 --radius 3 -o " + missing +
        " 2>/dev/null";
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 1);
  EXPECT_FALSE(fs::exists(missing));
  // A --render that cannot be written leaves no JSON either.
  cmd = exe + " -q --ball " + (dir / "ball.exr").string() + " --center 48,48 --radius 46 -o " + missing +
        " --render /nonexistent/dir/light.exr 2>/dev/null";
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 1);
  EXPECT_FALSE(fs::exists(missing));
  fs::remove_all(dir);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The numbers of the "coefficients" array, in order.
std::vector<double> JsonCoefficients(const std::string& text) {
  std::vector<double> v;
  const char* p = text.c_str() + text.find("coefficients");
  while (*p) {
    if ((*p >= '0' && *p <= '9') || *p == '-') {
      char* end;
      v.push_back(std::strtod(p, &end));
      p = end;
    } else {
      ++p;
    }
  }
  return v;
}

TEST(ShFitTool, MapFrameJsonHasTheMapFrameCoefficients) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("shfit_frame_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const auto truth = TrueLighting();
  const DMat3 toMap = ShFitFrameToMap(ShUpAxis::Y, 30);
  const std::string ball = (dir / "ball.exr").string();
  ASSERT_TRUE(WriteImage(ball, RenderBallUnderMapLight(128, 1.0, truth, toMap)).ok());
  const std::string exe = std::string(SHL_BINARY_DIR) + "/tools/shfit/shfit";
  const std::string json = (dir / "light.json").string();
  std::string cmd = exe + " -q --ball " + ball + " --center 64,64 --radius 62 --frame map --rotate 30 -o " +
                    json + " --render " + (dir / "light.exr").string() + " --layout blender 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string text = ReadText(json);
  EXPECT_NE(text.find("\"frame\": \"map\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"map_up\": \"y\""), std::string::npos) << text;
  const std::vector<double> c = JsonCoefficients(text);
  ASSERT_EQ(c.size(), 27u) << text;
  for (int i = 0; i < 9; ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(c[i * 3 + k], truth[i][k], Tolerance(truth, i, k)) << "coefficient " << i << " channel " << k;

  // Bad frame options: usage errors (exit 2), nothing written. (Each run costs a process
  // start with Ceres and OpenImageIO: keep few.)
  const std::string none = (dir / "none.json").string();
  for (const char* bad : {"--frame world", "--rotate 10"}) {
    cmd = exe + " -q --ball " + ball + " --center 64,64 --radius 62 -o " + none + " " + bad + " 2>/dev/null";
    EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 2) << bad;
    EXPECT_FALSE(fs::exists(none)) << bad;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shl
