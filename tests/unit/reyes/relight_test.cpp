// A null-hider frame (a BakeSHLighting pass) whose surface runs a light
// loop shades a polygon mesh's vertices once (meshvertices.h) when every
// light that reaches it shades point by point, and bakes what dicing each
// face alone bakes; a light that reads neighbours (derivatives, a shadow
// map's filter) or an area light keeps the faces alone.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "ptc/ptcfile.h"
#include "renderer/reyes/renderer.h"
#include "renderer/ri/parser.h"
#include "tests/unit/reyes/reyestest.h"
#include "tests/unit/reyes/meshbake.h"

namespace shl::reyes {
namespace {

constexpr int kNx = 12, kNy = 10;
constexpr double kSide = 1.0 / 64;  // a face is a fifth of a micropolygon's side at ShadingRate 10
constexpr int kFaces = 2 * kNx * kNy;

// The mesh point (i, j): a square grid on a gentle bowl, z = 1 + 2 (x^2 + y^2),
// so that N.L and the distance to a light change from vertex to vertex.
std::array<double, 3> MeshPoint(int i, int j) {
  const double x = (i - 0.5 * kNx) * kSide, y = (j - 0.5 * kNy) * kSide;
  return {x, y, 1 + 2 * (x * x + y * y)};
}
// Its normal, towards the camera (at the origin, looking down +z).
std::array<double, 3> MeshNormal(int i, int j) {
  const auto [x, y, z] = MeshPoint(i, j);
  const double nx = 4 * x, ny = 4 * y, nz = -1, len = std::sqrt(nx * nx + ny * ny + nz * nz);
  (void)z;
  return {nx / len, ny / len, nz / len};
}

// Two triangles (a, b, c) and (a, c, d) per square, "P" and "N" per
// vertex; `extra` appends parameters.
std::string Mesh(const std::string& extra = "") {
  std::string P, N;
  char buf[128];
  for (int j = 0; j <= kNy; ++j)
    for (int i = 0; i <= kNx; ++i) {
      const auto p = MeshPoint(i, j), n = MeshNormal(i, j);
      std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g ", p[0], p[1], p[2]);
      P += buf;
      std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g ", n[0], n[1], n[2]);
      N += buf;
    }
  return TriangleGridMesh(kNx, kNy, P, N, extra);
}

// A per-face uniform variable: faces that cannot share their vertices, so
// each is diced alone (the old way of shading a light loop).
std::string FacesAlone() {
  std::string zeros;
  for (int f = 0; f < kFaces; ++f) zeros += "0 ";
  return " \"uniform float dummy\" [" + zeros + "]";
}

void WriteShader(const std::string& name, const std::string& source) {
  std::ofstream(TestDir() + name + ".sl") << source;
}

// The surface: the sum over the lights of Cl's red times the cosine,
// baked per face ("interpolate") into TestDir()/file.ptc.
std::string LitBake(const std::string& file, const std::string& body = "e += comp(Cl, 0) * (normalize(L) . Nn);") {
  return "surface " + file + "() {\n  normal Nn = normalize(N);\n  float e = 0;\n  illuminance(P, Nn, PI / 2) {\n    " +
         body + "\n  }\n  bake3d(\"" + TestDir() + file + ".ptc\", \"e\", P, N, \"e\", e, \"interpolate\", 1);\n" +
         "  Ci = e;\n  Oi = 1;\n}\n";
}

// Renders a null-hider frame of the mesh lit by `lights` (RIB lines) with
// the surface of RIB line `surface` and returns the frame's report.
FrameReport RenderNullWith(const std::string& surface, const std::string& lights, const std::string& extra = "") {
  const std::string rib =
      "Option \"searchpath\" \"shader\" [\"" SHL_DSO_DIR ":&\"]\n"  // shadeop_sh for the SH shaders
      "Format 64 48 1\nScreenWindow -1 1 -0.75 0.75\nProjection \"orthographic\"\nShadingRate 10\n"
      "Hider \"null\"\nWorldBegin\n" +
      lights + surface + "\n" + Mesh(extra) + "WorldEnd\n";
  return RenderForReport(rib);
}

// The same with surface `file`, written from source.
FrameReport RenderNull(const std::string& file, const std::string& source, const std::string& lights,
                       const std::string& extra = "") {
  WriteShader(file, source);
  return RenderNullWith("Surface \"" + file + "\"", lights, extra);
}

using Position = std::tuple<float, float, float>;

// The cloud's channel (component 0) by position.
std::map<Position, float> Load(const std::string& path, const std::string& channel) {
  auto cloud = LoadPtc(path);
  EXPECT_TRUE(cloud) << cloud.message();
  std::map<Position, float> out;
  if (!cloud) return out;
  const int c = cloud->ChannelIndex(channel);
  EXPECT_GE(c, 0);
  if (c < 0) return out;
  const size_t stride = cloud->channels[size_t(c)].size() / std::max<size_t>(cloud->size(), 1);
  for (size_t i = 0; i < cloud->size(); ++i)
    out[{cloud->positions[i].x, cloud->positions[i].y, cloud->positions[i].z}] = cloud->channels[size_t(c)][i * stride];
  return out;
}

// Each face's value from the mesh alone: a triangle (a, b, c) is the patch
// (a, b, c, c), so its point is (a + b + 2c) / 4 and its value the same
// average of the corners' values; a pointlight of intensity 1 at `light`
// gives a corner cos / d^2 (L normalised, N the vertex normal).
std::vector<std::pair<std::array<double, 3>, double>> ExpectedPointlight(const std::array<double, 3>& light) {
  auto corner = [&](int i, int j) {
    const auto p = MeshPoint(i, j), n = MeshNormal(i, j);
    const double lx = light[0] - p[0], ly = light[1] - p[1], lz = light[2] - p[2];
    const double d2 = lx * lx + ly * ly + lz * lz, cosine = (lx * n[0] + ly * n[1] + lz * n[2]) / std::sqrt(d2);
    return cosine > 0 ? cosine / d2 : 0.0;
  };
  std::vector<std::pair<std::array<double, 3>, double>> out;
  for (int j = 0; j < kNy; ++j)
    for (int i = 0; i < kNx; ++i) {
      const std::array<std::array<int, 2>, 4> sq = {{{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}}};
      for (const auto& t : {std::array{sq[0], sq[1], sq[2]}, std::array{sq[0], sq[2], sq[3]}}) {
        std::array<double, 3> p{};
        double e = 0;
        for (int k = 0; k < 4; ++k) {
          const auto& v = t[size_t(std::min(k, 2))];
          const auto q = MeshPoint(v[0], v[1]);
          for (int a = 0; a < 3; ++a) p[size_t(a)] += q[size_t(a)] / 4;
          e += corner(v[0], v[1]) / 4;
        }
        out.push_back({p, e});
      }
    }
  return out;
}

// The value of `cloud` nearest to p (within 1e-5), NaN if none.
double Near(const std::map<Position, float>& cloud, const std::array<double, 3>& p) {
  double best = 1e-5, value = std::nan("");
  for (const auto& [q, v] : cloud) {
    const double d = std::hypot(std::get<0>(q) - p[0], std::get<1>(q) - p[1], std::get<2>(q) - p[2]);
    if (d < best) best = d, value = v;
  }
  return value;
}

const std::string kPointlight = "LightSource \"pointlight\" 1 \"point from\" [0.05 -0.03 0.7]\n";

TEST(RelightMesh, LightLoopShadedPerVertexBakesAsPerFace) {
  const FrameReport shared = RenderNull("relightShared", LitBake("relightShared"), kPointlight);
  const FrameReport alone = RenderNull("relightAlone", LitBake("relightAlone"), kPointlight, FacesAlone());
  EXPECT_LE(shared.grids, 4);  // at most gridsize (256) faces a grid
  EXPECT_EQ(alone.grids, kFaces);
  const auto a = Load(TestDir() + "relightShared.ptc", "e"), b = Load(TestDir() + "relightAlone.ptc", "e");
  ASSERT_EQ(a.size(), size_t(kFaces));
  ASSERT_EQ(b.size(), size_t(kFaces));
  // Against the closed form, both ways.
  int checked = 0;
  for (const auto& [p, e] : ExpectedPointlight({0.05, -0.03, 0.7})) {
    EXPECT_NEAR(Near(a, p), e, 2e-5 * e) << p[0] << " " << p[1];
    EXPECT_NEAR(Near(b, p), e, 2e-5 * e) << p[0] << " " << p[1];
    ++checked;
  }
  EXPECT_EQ(checked, kFaces);
  // And against each other, point for point (the same positions).
  for (const auto& [p, e] : a) {
    auto it = b.find(p);
    ASSERT_NE(it, b.end());
    EXPECT_NEAR(e, it->second, 1e-6 * std::abs(e));
  }
}

TEST(RelightMesh, PointwiseLightsShareVertices) {
  WriteShader("relightNothing", "light relightNothing() { illuminate(point \"shader\" (0, 0, 0)) Cl = 0; }\n");
  const std::string lights[] = {
      kPointlight,
      "LightSource \"distantlight\" 1 \"point to\" [0 0 1]\n",
      "LightSource \"spotlight\" 1 \"point from\" [0 0 0.5] \"point to\" [0 0 1] \"float coneangle\" [1]\n",
      // An SH light's brick-map lookup is per point (no such file: it warns and looks up nothing).
      "LightSource \"shLight\" 1 \"string shPointCloud\" [\"" + TestDir() + "none.bkm\"]\n",
      "LightSource \"relightNothing\" 1\n",
  };
  int k = 0;
  for (const std::string& light : lights) {
    const std::string file = "relightPointwise" + std::to_string(k++);
    EXPECT_LE(RenderNull(file, LitBake(file), light).grids, 4) << light;
  }
  // diffuse() runs the light loop itself.
  const std::string diffuse =
      "surface relightDiffuse2() {\n  normal Nn = normalize(N);\n  float e = comp(diffuse(Nn), 0);\n"
      "  bake3d(\"" + TestDir() + "relightDiffuse2.ptc\", \"e\", P, N, \"e\", e, \"interpolate\", 1);\n  Ci = e;\n}\n";
  EXPECT_LE(RenderNull("relightDiffuse2", diffuse, kPointlight).grids, 4);
  // The closed form holds for diffuse() too (the same cosine / d^2 here).
  const auto baked = Load(TestDir() + "relightDiffuse2.ptc", "e");
  for (const auto& [p, e] : ExpectedPointlight({0.05, -0.03, 0.7})) EXPECT_NEAR(Near(baked, p), e, 2e-5 * e);
}

TEST(RelightMesh, LightsThatReadNeighboursKeepFacesAlone) {
  // Du() takes differences along the grid, which a grid of vertices does not have.
  WriteShader("relightDeriv",
              "light relightDeriv() { illuminate(point \"shader\" (0, 0, 0)) Cl = 1 + Du(xcomp(Ps)); }\n");
  EXPECT_EQ(RenderNull("relightDerivBake", LitBake("relightDerivBake"), "LightSource \"relightDeriv\" 1\n").grids,
            kFaces);
  // A shadow() lookup filters over the micropolygon.
  WriteShader("relightShadow",
              "light relightShadow(string map = \"\") {\n"
              "  illuminate(point \"shader\" (0, 0, 0)) Cl = 1 - shadow(map, Ps);\n}\n");
  EXPECT_EQ(RenderNull("relightShadowBake", LitBake("relightShadowBake"), "LightSource \"relightShadow\" 1\n").grids,
            kFaces);
  // One such light among pointwise ones is enough.
  EXPECT_EQ(RenderNull("relightMixed", LitBake("relightMixed"), kPointlight + "LightSource \"relightDeriv\" 2\n").grids,
            kFaces);
  // Switched off, it no longer reaches the mesh.
  EXPECT_LE(RenderNull("relightOff", LitBake("relightOff"),
                       kPointlight + "LightSource \"relightDeriv\" 2\nIlluminate 2 0\n")
                .grids,
            4);
}

// BakeSHLighting's own shader (shaders/shRelight.sl: texture3d of the SH
// cloud, getWorld2Eye, shOcclusion, a light loop, bake3d) over a pointlight
// shades the vertices once and bakes what the faces alone bake.
TEST(RelightMesh, ShRelightBakesTheSameSharedOrAlone) {
  // An SH cloud on the mesh's points whose coefficients change over it.
  PtcCloud sh;
  for (int k = 0; k < 16; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "coeff_%02d", k);
    ASSERT_TRUE(sh.header.AddVariable(PtcType::Float, name).ok());
  }
  sh.channels.resize(16);
  for (int j = 0; j <= kNy; ++j)
    for (int i = 0; i <= kNx; ++i) {
      const auto p = MeshPoint(i, j), n = MeshNormal(i, j);
      sh.positions.push_back(Vec3(float(p[0]), float(p[1]), float(p[2])));
      sh.normals.push_back(Vec3(float(n[0]), float(n[1]), float(n[2])));
      sh.radii.push_back(float(kSide));
      for (int k = 0; k < 16; ++k) sh.channels[size_t(k)].push_back(float(0.3 + 0.05 * k + 2 * p[0] - 3 * k * p[1]));
    }
  const std::string in = TestDir() + "relightSH.ptc";
  ASSERT_TRUE(SavePtc(in, sh).ok());
  auto surface = [&](const std::string& out) {
    return "Surface \"shRelight\" \"string InPointCloud\" [\"" + in + "\"] \"string OutPointCloud\" [\"" + out + "\"]";
  };
  const std::string shared = TestDir() + "relightSHShared.ptc", alone = TestDir() + "relightSHAlone.ptc";
  EXPECT_LE(RenderNullWith(surface(shared), kPointlight).grids, 4);
  EXPECT_EQ(RenderNullWith(surface(alone), kPointlight, FacesAlone()).grids, kFaces);
  const auto a = Load(shared, "unoccluded"), b = Load(alone, "unoccluded");
  ASSERT_EQ(a.size(), size_t(kFaces));
  ASSERT_EQ(b.size(), size_t(kFaces));
  double lo = 1e30, hi = -1e30;
  for (const auto& [p, e] : a) {
    auto it = b.find(p);
    ASSERT_NE(it, b.end());
    EXPECT_NEAR(e, it->second, 1e-5 * std::max(1.f, std::abs(e)));
    lo = std::min(lo, double(e)), hi = std::max(hi, double(e));
  }
  EXPECT_GT(hi - lo, 0.1);  // the values do change over the mesh
}

// A check for whole passes (not run by default): RELIGHT_CLOUD_A and
// RELIGHT_CLOUD_B name two bakes of the same scene (say BakeSHLighting's
// output before and after a change) and RELIGHT_CHANNEL the channel
// ("unoccluded" unless set); every point must be in both at the same
// position and the values agree within RELIGHT_TOLERANCE (1e-5 unless set)
// relative to the larger of 1 and the value.
TEST(RelightMesh, CloudsAgree) {
  const char* a = std::getenv("RELIGHT_CLOUD_A");
  const char* b = std::getenv("RELIGHT_CLOUD_B");
  if (!a || !b) GTEST_SKIP() << "set RELIGHT_CLOUD_A and RELIGHT_CLOUD_B to compare two clouds";
  const char* channelEnv = std::getenv("RELIGHT_CHANNEL");
  const char* toleranceEnv = std::getenv("RELIGHT_TOLERANCE");
  const std::string channel = channelEnv ? channelEnv : "unoccluded";
  const double tolerance = toleranceEnv ? std::atof(toleranceEnv) : 1e-5;
  const auto ca = Load(a, channel), cb = Load(b, channel);
  EXPECT_EQ(ca.size(), cb.size());
  size_t missing = 0, over = 0;
  double sum = 0, worst = 0;
  for (const auto& [p, v] : ca) {
    auto it = cb.find(p);
    if (it == cb.end()) {
      ++missing;
      continue;
    }
    const double d = std::abs(double(v) - it->second);
    sum += d, worst = std::max(worst, d);
    if (d > tolerance * std::max(1.0, std::abs(double(v)))) ++over;
  }
  std::printf("%zu and %zu points, %zu of A not in B; |A - B| mean %.3g, max %.3g; %zu over the tolerance\n",
              ca.size(), cb.size(), missing, sum / std::max<size_t>(ca.size() - missing, 1), worst, over);
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(over, 0u);
}

}  // namespace
}  // namespace shl::reyes
