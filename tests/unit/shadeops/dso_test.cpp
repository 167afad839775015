// shadeop_sh.so loaded through the plugin host (iterator API) and through a
// minimal classic-only loader, compared with shadeops/sh computed directly.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>

#include "pointcloud.h"
#include "shadeop.h"
#include "shadeops/sh/basis.h"
#include "shadeops/sh/irradiance.h"
#include "shadeops/sh/projection.h"
#include "shadeops/sh/rotation.h"
#include "tests/unit/shadeops/testutil.h"

namespace shl::shadeop {
namespace {
using test::Arg;
using test::Type;

const std::string kDsoDir = SHL_DSO_DIR;
const std::array<uint8_t, 8> kMask = {1, 1, 0, 1, 0, 1, 1, 0};
constexpr float kUntouched = -999.0f;

// A few unit directions, including the poles.
std::vector<Vec3> Directions(int n) {
  std::vector<Vec3> d;
  for (int k = 0; k < n; ++k) {
    const double z = k == 0 ? 1.0 : k == 1 ? -1.0 : std::cos(0.7 * k + 0.3);
    const double phi = 2.1 * k + 0.2, s = std::sqrt(std::max(0.0, 1 - z * z));
    d.push_back(Vec3(float(s * std::cos(phi)), float(s * std::sin(phi)), float(z)));
  }
  return d;
}

struct Dso : ::testing::Test {
  Dso() : scoped(&handler), host({kDsoDir}) {
    Expected<Plugin*> p = host.LoadPlugin("shadeop_sh", {"shRelight.sl", 4, 1});
    EXPECT_TRUE(p) << p.message();
    if (p) plugins.push_back(*p);
  }
  Resolved Get(const char* name, std::vector<ArgType> types) {
    Expected<Resolved> r = host.Resolve(name, types, plugins);
    EXPECT_TRUE(r) << r.message();
    return r ? *r : Resolved{};
  }
  test::RecordingHandler handler;
  ScopedErrorHandler scoped;
  PluginHost host;
  std::vector<Plugin*> plugins;
};

TEST_F(Dso, ShadeopSHMatchesTheBasisOverAMaskedGrid) {
  Resolved f = Get("shadeop_SH", std::vector<ArgType>(4, Type(ValueType::Float)));
  ASSERT_TRUE(f.function);
  EXPECT_EQ(f.iface, Interface::Iterator);
  // All 16 (l, m) of 4 bands at 8 (theta, phi) each, grid of 8 with a mask.
  for (int l = 0; l <= 3; ++l)
    for (int m = -l; m <= l; ++m) {
      std::vector<float> r(8, kUntouched), lv(8, float(l)), mv(8, float(m)), th(8), ph(8);
      for (int k = 0; k < 8; ++k) {
        th[k] = 0.4f * k;
        ph[k] = 0.9f * k - 1.0f;
      }
      ASSERT_TRUE(host.Call(f, {8, kMask.data()},
                            std::vector<GridArg>{Arg(ValueType::Float, r.data(), true, true),
                                                 Arg(ValueType::Float, lv.data(), true),
                                                 Arg(ValueType::Float, mv.data(), true),
                                                 Arg(ValueType::Float, th.data(), true),
                                                 Arg(ValueType::Float, ph.data(), true)}));
      for (int k = 0; k < 8; ++k) {
        if (!kMask[k]) {
          EXPECT_EQ(r[k], kUntouched);
          continue;
        }
        EXPECT_NEAR(r[k], ShBasis(l, m, th[k], ph[k]), 2e-6) << l << " " << m << " " << k;
      }
    }
  // The sign convention, by hand: Y_1^1 = -sqrt(3/4pi) x at theta = pi/2, phi = 0.
  std::vector<float> r(1), one{1}, th{float(kPi / 2)}, ph{0};
  ASSERT_TRUE(host.Call(f, {1, nullptr},
                        std::vector<GridArg>{Arg(ValueType::Float, r.data(), false, true),
                                             Arg(ValueType::Float, one.data(), false),
                                             Arg(ValueType::Float, one.data(), false),
                                             Arg(ValueType::Float, th.data(), false),
                                             Arg(ValueType::Float, ph.data(), false)}));
  EXPECT_NEAR(r[0], -std::sqrt(3 / (4 * kPi)), 1e-6);
}

TEST_F(Dso, ShOcclusionAndShEvalReconstruct) {
  Resolved f = Get("shOcclusion", {Type(ValueType::Float, true, 16), Type(ValueType::Vector)});
  Resolved e = Get("shEval", {Type(ValueType::Float, true, 16), Type(ValueType::Vector)});
  ASSERT_TRUE(f.function && e.function);
  const int n = 8;
  std::vector<float> c(n * 16), light(n * 3), r(n, kUntouched), re(n, kUntouched);
  std::vector<Vec3> dirs = Directions(n);
  for (int q = 0; q < n; ++q) {
    for (int i = 0; i < 16; ++i) c[q * 16 + i] = std::sin(1.3f * i + q);
    // Not normalised on purpose: the shadeop normalises.
    for (int k = 0; k < 3; ++k) light[q * 3 + k] = 2.5f * dirs[q][k];
  }
  std::vector<GridArg> args = {Arg(ValueType::Float, r.data(), true, true),
                               Arg(ValueType::Float, c.data(), true, false, 16),
                               Arg(ValueType::Vector, light.data(), true)};
  ASSERT_TRUE(host.Call(f, {n, kMask.data()}, args));
  args[0].data = re.data();
  ASSERT_TRUE(host.Call(e, {n, kMask.data()}, args));
  for (int q = 0; q < n; ++q) {
    const float want = kMask[q] ? ShReconstruct(4, &c[q * 16], dirs[q]) : kUntouched;
    EXPECT_NEAR(r[q], want, 1e-5) << q;
    EXPECT_EQ(r[q], re[q]);
  }
}

TEST_F(Dso, ShEvalFillsTheBasisAndProjectAccumulates) {
  const int n = 4;
  std::vector<Vec3> dirs = Directions(n);
  std::vector<float> d(n * 3), y(n * 9, kUntouched);
  for (int q = 0; q < n; ++q)
    for (int k = 0; k < 3; ++k) d[q * 3 + k] = dirs[q][k];
  Resolved e = Get("shEval", {Type(ValueType::Vector), Type(ValueType::Float, true, 9, true)});
  EXPECT_EQ(e.prototype->result.type, ValueType::Void);
  ASSERT_TRUE(host.Call(e, {n, nullptr},
                        std::vector<GridArg>{Arg(ValueType::Void, nullptr, true),
                                             Arg(ValueType::Vector, d.data(), true),
                                             Arg(ValueType::Float, y.data(), true, true, 9)}));
  for (int q = 0; q < n; ++q) {
    float want[9];
    ShEvalGeneric(3, dirs[q], want);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(y[q * 9 + i], want[i], 1e-6);
  }

  // shProject over 64 sample directions, as a bake loop would call it (one
  // uniform direction per call, varying value), against ShProjectSamples.
  Resolved p = Get("shProject", {Type(ValueType::Float, true, 16, true), Type(ValueType::Vector, false),
                                 Type(ValueType::Float), Type(ValueType::Float, false)});
  ASSERT_TRUE(p.function);
  std::vector<Vec3> samples = Directions(64);
  const float weight = float(4 * kPi / 64);
  std::vector<float> acc(2 * 16, 0.0f);
  std::vector<float> values0, values1;
  for (size_t k = 0; k < samples.size(); ++k) {
    float value[2] = {samples[k].z > 0 ? 1.0f : 0.0f, 0.5f};
    values0.push_back(value[0]);
    values1.push_back(value[1]);
    float dir[3] = {samples[k].x, samples[k].y, samples[k].z};
    ASSERT_TRUE(host.Call(p, {2, nullptr},
                          std::vector<GridArg>{Arg(ValueType::Void, nullptr, true),
                                               Arg(ValueType::Float, acc.data(), true, true, 16),
                                               Arg(ValueType::Vector, dir, false),
                                               Arg(ValueType::Float, value, true),
                                               Arg(ValueType::Float, const_cast<float*>(&weight), false)}));
  }
  std::vector<float> want0(16), want1(16);
  ASSERT_TRUE(ShProjectSamples(4, samples, values0, weight, want0));
  ASSERT_TRUE(ShProjectSamples(4, samples, values1, weight, want1));
  for (int i = 0; i < 16; ++i) {
    EXPECT_NEAR(acc[i], want0[i], 1e-4) << i;
    EXPECT_NEAR(acc[16 + i], want1[i], 1e-4) << i;
  }
}

// shProject over a grid in one call, as shBake.sl's gather makes it (one
// call per sample, a varying direction per point): 37 points, so the DSO's
// batches of 16 end in a short one; every third point inactive, directions
// of any length (normalised), a zero and a NaN direction adding nothing.
// Each active point's coefficients are its start plus weight * Y_i(dir).
TEST_F(Dso, ShProjectOverAGridAddsEachActivePointsSampleToItsOwnCoefficients) {
  Resolved p = Get("shProject", {Type(ValueType::Float, true, 16, true), Type(ValueType::Vector),
                                 Type(ValueType::Float, false)});
  ASSERT_TRUE(p.function);
  const int n = 37;
  const std::vector<Vec3> unit = Directions(n);
  std::vector<uint8_t> mask(n);
  std::vector<float> c(size_t(n) * 16), dir(size_t(n) * 3);
  for (int q = 0; q < n; ++q) {
    mask[size_t(q)] = q % 3 != 2;
    for (int i = 0; i < 16; ++i) c[size_t(q) * 16 + size_t(i)] = 0.01f * float(q) - 0.002f * float(i);
    const float length = 0.5f + 0.25f * float(q % 5);
    for (int a = 0; a < 3; ++a) dir[size_t(q) * 3 + size_t(a)] = length * unit[size_t(q)][a];
  }
  for (int a = 0; a < 3; ++a) dir[3 * 4 + size_t(a)] = 0.0f;  // point 4: a zero direction
  dir[3 * 7] = std::nanf("");                                   // point 7: a NaN one
  const std::vector<float> start = c;
  float weight = 0.3f;
  ASSERT_TRUE(host.Call(p, {n, mask.data()},
                        std::vector<GridArg>{Arg(ValueType::Void, nullptr, true),
                                             Arg(ValueType::Float, c.data(), true, true, 16),
                                             Arg(ValueType::Vector, dir.data(), true),
                                             Arg(ValueType::Float, &weight, false)}));
  for (int q = 0; q < n; ++q) {
    float y[16];
    ShEvalGeneric(4, unit[size_t(q)], y);
    const bool adds = mask[size_t(q)] && q != 4 && q != 7;
    for (int i = 0; i < 16; ++i) {
      const size_t k = size_t(q) * 16 + size_t(i);
      if (!adds) EXPECT_EQ(c[k], start[k]) << q << " " << i;
      else EXPECT_NEAR(c[k], start[k] + weight * y[i], 1e-6) << q << " " << i;
    }
  }
}

TEST_F(Dso, ShRotateMatchesShRotation) {
  Resolved r = Get("shRotate", {Type(ValueType::Float, true, 16, true), Type(ValueType::Matrix, false)});
  ASSERT_TRUE(r.function);
  // RSL matrix (row-vector convention) of a rotation by 0.7 about z then 0.4 about x.
  const DMat3 rot = DMat3(glm::rotate(DMat4(1.0), 0.4, DVec3(1, 0, 0)) *
                          glm::rotate(DMat4(1.0), 0.7, DVec3(0, 0, 1)));
  float m[16] = {};
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) m[4 * row + col] = float(rot[row][col]);  // M = R^T
  m[15] = 1;
  std::vector<float> c(16), want(16);
  for (int i = 0; i < 16; ++i) c[i] = std::cos(0.9f * i);
  ShRotation(4, rot).Apply(c.data(), want.data());
  ASSERT_TRUE(host.Call(r, {1, nullptr},
                        std::vector<GridArg>{Arg(ValueType::Void, nullptr, false),
                                             Arg(ValueType::Float, c.data(), false, true, 16),
                                             Arg(ValueType::Matrix, m, false)}));
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(c[i], want[i], 1e-5) << i;
  // Meaning: the rotated coefficients evaluated at vtransform(M, w) equal the
  // originals at w.
  std::vector<float> orig(16);
  for (int i = 0; i < 16; ++i) orig[i] = std::cos(0.9f * i);
  const Vec3 w = glm::normalize(Vec3(0.3f, -0.5f, 0.8f));
  const Vec3 wB = Vec3(rot * DVec3(w));
  EXPECT_NEAR(ShReconstruct(4, c.data(), wB), ShReconstruct(4, orig.data(), w), 1e-5);
}

// RenderMan's left-handed camera seen from a right-handed world (meshtoptc's
// and RenderMan for Maya's world2eye) is a reflection: shRotate must still
// re-express the function in that space, not leave it unchanged.
TEST_F(Dso, ShRotateHandlesLeftHandedCameras) {
  Resolved r = Get("shRotate", {Type(ValueType::Float, true, 16, true), Type(ValueType::Matrix, false)});
  ASSERT_TRUE(r.function);
  // Column-vector form: a rotation followed by the mirror x -> -x, scaled by 2.
  const DMat3 rot = DMat3(glm::rotate(DMat4(1.0), 0.4, DVec3(1, 0, 0)) *
                          glm::rotate(DMat4(1.0), 0.7, DVec3(0, 0, 1)));
  const DMat3 mirror(DVec3(-1, 0, 0), DVec3(0, 1, 0), DVec3(0, 0, 1));
  const DMat3 a = mirror * rot;
  float m[16] = {};
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) m[4 * row + col] = 2.0f * float(a[row][col]);  // M = 2 A^T
  m[12] = 5, m[13] = -1, m[15] = 1;  // a translation, ignored for directions
  std::vector<float> c(16), orig(16);
  for (int i = 0; i < 16; ++i) orig[i] = c[i] = std::cos(0.9f * i);
  handler.messages.clear();
  ASSERT_TRUE(host.Call(r, {1, nullptr},
                        std::vector<GridArg>{Arg(ValueType::Void, nullptr, false),
                                             Arg(ValueType::Float, c.data(), false, true, 16),
                                             Arg(ValueType::Matrix, m, false)}));
  EXPECT_TRUE(handler.messages.empty()) << handler.messages[0];
  for (const Vec3& w : Directions(6)) {
    const Vec3 wB = Vec3(a * DVec3(w));
    EXPECT_NEAR(ShReconstruct(4, c.data(), wB), ShReconstruct(4, orig.data(), w), 1e-5);
  }
}

TEST_F(Dso, ShIrradianceMatchesConvolution) {
  Resolved f = Get("shIrradiance", {Type(ValueType::Float, false, 9), Type(ValueType::Normal)});
  ASSERT_TRUE(f.function);
  float lighting[9];
  for (int i = 0; i < 9; ++i) lighting[i] = 0.2f + 0.1f * i * (i % 2 ? -1 : 1);
  float e[9];
  ShConvolveIrradiance(3, lighting, e);
  std::vector<Vec3> dirs = Directions(4);
  std::vector<float> nrm(12), r(4, kUntouched);
  for (int q = 0; q < 4; ++q)
    for (int k = 0; k < 3; ++k) nrm[q * 3 + k] = dirs[q][k];
  ASSERT_TRUE(host.Call(f, {4, nullptr},
                        std::vector<GridArg>{Arg(ValueType::Float, r.data(), true, true),
                                             Arg(ValueType::Float, lighting, false, false, 9),
                                             Arg(ValueType::Normal, nrm.data(), true)}));
  for (int q = 0; q < 4; ++q) EXPECT_NEAR(r[q], ShReconstruct(3, e, dirs[q]), 1e-5) << q;
  // Constant radiance L = 1 (L_00 = sqrt(4pi)) gives irradiance pi everywhere.
  float constant[9] = {float(std::sqrt(4 * kPi))};
  ASSERT_TRUE(host.Call(f, {4, nullptr},
                        std::vector<GridArg>{Arg(ValueType::Float, r.data(), true, true),
                                             Arg(ValueType::Float, constant, false, false, 9),
                                             Arg(ValueType::Normal, nrm.data(), true)}));
  for (int q = 0; q < 4; ++q) EXPECT_NEAR(r[q], kPi, 1e-5);
}

// A point cloud with a known world2eye, as the bake pass writes it.
std::string WritePointCloud(const std::string& name, const float w2e[16]) {
  const auto dir = std::filesystem::temp_directory_path() / ("shl_dso_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  char type[] = "float", var[] = "unoccluded";
  char* types[] = {type};
  char* vars[] = {var};
  float w2n[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, format[3] = {64, 64, 1};
  PtcPointCloud out = PtcCreatePointCloudFile(path.c_str(), 1, types, vars, const_cast<float*>(w2e), w2n, format);
  EXPECT_TRUE(out);
  float p[3] = {0, 0, 0}, n[3] = {0, 0, 1}, v = 0.5f;
  EXPECT_EQ(PtcWriteDataPoint(out, p, n, 0.1f, &v), 1);
  PtcFinishPointCloudFile(out);
  return path;
}

TEST_F(Dso, GetWorld2EyeReadsThePointCloud) {
  float w2e[16];
  for (int i = 0; i < 16; ++i) w2e[i] = float(i) * 0.5f - 3.0f;
  const std::string path = WritePointCloud("bake.ptc", w2e);
  Resolved f = Get("getWorld2Eye", {Type(ValueType::String, false)});
  ASSERT_TRUE(f.function);
  EXPECT_EQ(f.prototype->result.detail, Detail::Uniform);
  const char* name = path.c_str();
  float m[16] = {};
  ASSERT_TRUE(host.Call(f, {8, kMask.data()},
                        std::vector<GridArg>{Arg(ValueType::Matrix, m, false, true),
                                             Arg(ValueType::String, &name, false)}));
  for (int i = 0; i < 16; ++i) EXPECT_EQ(m[i], w2e[i]) << i;

  // A missing file: identity and one warning at the shader position.
  const char* missing = "/nonexistent/bake.ptc";
  handler.messages.clear();
  for (int k = 0; k < 2; ++k)
    ASSERT_TRUE(host.Call(f, {1, nullptr},
                          std::vector<GridArg>{Arg(ValueType::Matrix, m, false, true),
                                               Arg(ValueType::String, &missing, false)},
                          {"shRelight.sl", 46, 22}));
  for (int i = 0; i < 16; ++i) EXPECT_EQ(m[i], i % 5 == 0 ? 1.0f : 0.0f);
  bool warned = false;
  for (const std::string& msg : handler.messages)
    warned |= msg.find("shRelight.sl:46:22: warning: plugin shadeop_sh.so: getWorld2Eye: cannot read") == 0;
  EXPECT_TRUE(warned) << (handler.messages.empty() ? "" : handler.messages[0]);
  int getWorldWarnings = 0;
  for (const std::string& msg : handler.messages)
    getWorldWarnings += msg.find("getWorld2Eye: cannot read") != std::string::npos;
  EXPECT_EQ(getWorldWarnings, 1);
  std::filesystem::remove_all(std::filesystem::path(path).parent_path());
}

// ------------------------------------------------- a classic-only renderer

// What a renderer that knows only the classic table does: dlopen the plugin,
// look up <name>_shadeops, read "type symbol (args)", dlsym the symbol and
// call it with argv = {result, args...}. Written independently of the host.
struct ClassicOnly {
  void* handle = nullptr;
  explicit ClassicOnly(const std::string& file) : handle(dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL)) {}
  ~ClassicOnly() {
    if (handle) dlclose(handle);
  }
  using Fn = int (*)(void*, int, void**);
  // The function of the first entry whose prototype starts with `result`.
  Fn Find(const std::string& slName, const std::string& result, std::string* proto) {
    auto* table = static_cast<SHADEOP_SPEC*>(dlsym(handle, (slName + "_shadeops").c_str()));
    if (!table) return nullptr;
    for (int i = 0; table[i].definition[0] != '\0'; ++i) {
      std::string def = table[i].definition;
      if (def.rfind(result + " ", 0) != 0) continue;
      size_t b = result.size() + 1, e = def.find_first_of(" (", b);
      *proto = def;
      return reinterpret_cast<Fn>(dlsym(handle, def.substr(b, e - b).c_str()));
    }
    return nullptr;
  }
};

TEST(DsoClassicOnly, ShadeopSHAndGetWorld2Eye) {
  ClassicOnly loader(kDsoDir + "/shadeop_sh.so");
  ASSERT_TRUE(loader.handle) << dlerror();
  std::string proto;
  ClassicOnly::Fn sh = loader.Find("shadeop_SH", "float", &proto);
  ASSERT_TRUE(sh);
  EXPECT_EQ(proto, "float shadeop_SH_f (float, float, float, float)");
  for (int l = 0; l <= 3; ++l)
    for (int m = -l; m <= l; ++m) {
      float r = 0, lf = float(l), mf = float(m), theta = 1.1f, phi = -2.3f;
      void* argv[] = {&r, &lf, &mf, &theta, &phi};
      EXPECT_EQ(sh(nullptr, 5, argv), 0);
      EXPECT_NEAR(r, ShBasis(l, m, theta, phi), 2e-6) << l << " " << m;
    }
  float bad = 0, l5 = 2, m5 = 3, t = 0, p = 0;  // |m| > l: not a basis function
  void* badArgs[] = {&bad, &l5, &m5, &t, &p};
  EXPECT_EQ(sh(nullptr, 5, badArgs), 0);
  EXPECT_EQ(bad, 0.0f);

  ClassicOnly::Fn w2e = loader.Find("getWorld2Eye", "matrix", &proto);
  ASSERT_TRUE(w2e);
  float want[16];
  for (int i = 0; i < 16; ++i) want[i] = 1.0f + i;
  const std::string path = WritePointCloud("classic.ptc", want);
  float m[16] = {};
  std::string buffer = path;
  STRING_DESC name{};
  name.s = buffer.data();
  name.buflen = int(buffer.size() + 1);
  void* argv[] = {m, &name};
  EXPECT_EQ(w2e(nullptr, 2, argv), 0);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(m[i], want[i]);
  std::filesystem::remove_all(std::filesystem::path(path).parent_path());

  // Through the host, the classic table is found Aqsis style (no directive).
  PluginHost host({kDsoDir});
  Expected<Resolved> r = host.Resolve("shEval", std::vector<ArgType>{Type(ValueType::Float),
                                                                     Type(ValueType::Float),
                                                                     Type(ValueType::Vector)},
                                      {});
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->iface, Interface::Classic);
  float out[2], lv[2] = {1, 2}, mv[2] = {0, -2}, dir[6] = {0, 0, 2, 0.6f, 0.8f, 0};
  ASSERT_TRUE(host.Call(*r, {2, nullptr},
                        std::vector<GridArg>{Arg(ValueType::Float, out, true, true),
                                             Arg(ValueType::Float, lv, true), Arg(ValueType::Float, mv, true),
                                             Arg(ValueType::Vector, dir, true)}));
  EXPECT_NEAR(out[0], std::sqrt(3 / (4 * kPi)), 1e-6);                     // Y_1^0 at +z
  float y[9];
  ShEvalGeneric(3, Vec3(0.6f, 0.8f, 0), y);
  EXPECT_NEAR(out[1], y[ShIndex(2, -2)], 1e-6);
}

}  // namespace
}  // namespace shl::shadeop

namespace shl::shadeop {
namespace {

TEST(ThesisStyle, AppendixC4ShapedPluginCompilesAndRuns) {
  test::RecordingHandler handler;
  ScopedErrorHandler scoped(&handler);
  PluginHost host({test::PluginDir()});
  Expected<Plugin*> p = host.LoadPlugin("/CINE/_GlobalScripts/RenderMan/thesisstyle");
  ASSERT_TRUE(p) << p.message();
  std::vector<Plugin*> ps{*p};
  Expected<Resolved> radial = host.Resolve(
      "radial", std::vector<ArgType>{test::Type(ValueType::Float), test::Type(ValueType::Float, false)}, ps);
  ASSERT_TRUE(radial) << radial.message();
  std::vector<float> r(8, kUntouched), x = {3, 1, 6, 1, 0, 1, 5, 1};
  float y = 4;
  ASSERT_TRUE(host.Call(*radial, {8, kMask.data()},
                        std::vector<GridArg>{test::Arg(ValueType::Float, r.data(), true, true),
                                             test::Arg(ValueType::Float, x.data(), true),
                                             test::Arg(ValueType::Float, &y, false)}));
  for (int k = 0; k < 8; ++k)
    EXPECT_EQ(r[k], kMask[k] ? std::sqrt(x[k] * x[k] + 16) : kUntouched) << k;

  float w2e[16];
  for (int i = 0; i < 16; ++i) w2e[i] = 0.25f * i;
  const std::string path = WritePointCloud("thesis.ptc", w2e);
  Expected<Resolved> cam =
      host.Resolve("cloudCamera", std::vector<ArgType>{test::Type(ValueType::String, false)}, ps);
  ASSERT_TRUE(cam) << cam.message();
  const char* name = path.c_str();
  float m[16] = {};
  ASSERT_TRUE(host.Call(*cam, {4, nullptr},
                        std::vector<GridArg>{test::Arg(ValueType::Matrix, m, false, true),
                                             test::Arg(ValueType::String, &name, false)}));
  for (int i = 0; i < 16; ++i) EXPECT_EQ(m[i], w2e[i]);
  std::filesystem::remove_all(std::filesystem::path(path).parent_path());
}

}  // namespace
}  // namespace shl::shadeop
