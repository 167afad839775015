// bake3d() writes what a shader computes on a grid to a point cloud that
// ptc/ reads back; texture3d() reproduces the field from that cloud and from
// a brick map built here.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "brickmap/brickmap.h"
#include "ptc/ptcfile.h"
#include "renderer/sl/bake3d.h"
#include "services_testutil.h"

namespace shl::sl {
namespace {

using testing::Grid;
using testing::Recorder;
using testing::RunOnGrid;
using testing::ScratchDir;
using testing::StGrid;

float Field(float s, float t) { return s + 2 * t; }

const char* kBake =
    "surface b(string file = \"\"; string channels = \"\"; output varying float ok = 0) {"
    " color c = color(s, t, 1);"
    " ok = bake3d(file, channels, P, N, \"val\", s + 2 * t, \"col\", c); }";

TEST(Bake3d, BakedGridReadsBackWithPtc) {
  ScratchDir dir;
  const std::string file = dir / "grid.ptc";
  Grid g = StGrid(4, 3, 0.f, 1.f, 0.f, 1.f, 2.f);
  auto sh = RunOnGrid(kBake, g, {{"file", file}});
  ASSERT_TRUE(sh);
  for (int i = 0; i < g.n(); ++i) EXPECT_EQ(sh->Value("ok")[i], 1.f);
  EXPECT_EQ(BakeRegistry::Global().PendingPoints(file), 12u);
  EXPECT_FALSE(std::filesystem::exists(file));  // nothing written before the flush
  ASSERT_TRUE(BakeRegistry::Global().Flush().ok());
  EXPECT_EQ(BakeRegistry::Global().PendingPoints(file), 0u);

  auto cloud = LoadPtc(file);
  ASSERT_TRUE(cloud) << cloud.message();
  ASSERT_EQ(cloud->size(), 12u);
  ASSERT_EQ(cloud->header.variables.size(), 2u);
  EXPECT_EQ(cloud->header.variables[0].name, "val");
  EXPECT_EQ(cloud->header.variables[0].type, PtcType::Float);
  EXPECT_EQ(cloud->header.variables[1].name, "col");
  EXPECT_EQ(cloud->header.variables[1].type, PtcType::Color);
  for (int i = 0; i < g.n(); ++i) {
    EXPECT_EQ(cloud->positions[size_t(i)], Vec3(g.s[i], g.t[i], 2.f));
    EXPECT_NEAR(cloud->normals[size_t(i)].z, 1.f, 1e-4f);
    EXPECT_FLOAT_EQ(cloud->channels[0][size_t(i)], Field(g.s[i], g.t[i]));
    EXPECT_FLOAT_EQ(cloud->channels[1][size_t(i) * 3], g.s[i]);
    EXPECT_FLOAT_EQ(cloud->channels[1][size_t(i) * 3 + 1], g.t[i]);
    // Radius from the grid: half the diagonal of a micropolygon.
    EXPECT_NEAR(cloud->radii[size_t(i)], 0.5f * std::hypot(1.f / 3, 0.5f), 1e-5f);
  }
}

TEST(Bake3d, DisplayChannelsChooseAndOrder) {
  ScratchDir dir;
  const std::string file = dir / "sel.ptc";
  Grid g = StGrid(2, 2, 0.f, 1.f, 0.f, 1.f);
  ASSERT_TRUE(RunOnGrid(kBake, g, {{"file", file}, {"channels", "col"}}));
  ASSERT_TRUE(BakeRegistry::Global().Flush().ok());
  auto cloud = LoadPtc(file);
  ASSERT_TRUE(cloud) << cloud.message();
  ASSERT_EQ(cloud->header.variables.size(), 1u);
  EXPECT_EQ(cloud->header.variables[0].name, "col");

  std::string error;
  EXPECT_FALSE(RunOnGrid(kBake, g, {{"file", file}, {"channels", "col,nothere"}}, &error));
  EXPECT_NE(error.find(": bake3d: display channel \"nothere\" has no value in the call"), std::string::npos) << error;
}

TEST(Bake3d, AChannelListNamingNothingInTheCallBakesTheCallsValues) {
  // Aqsis' example shaders write bake3d(file, "rgba", P, N, "Cl", Cl): the
  // list names a display mode, not a value; the values passed are baked.
  ScratchDir dir;
  const std::string file = dir / "mode.ptc";
  Grid g = StGrid(2, 2, 0.f, 1.f, 0.f, 1.f);
  ASSERT_TRUE(RunOnGrid(kBake, g, {{"file", file}, {"channels", "rgba"}}));
  ASSERT_TRUE(BakeRegistry::Global().Flush().ok());
  auto cloud = LoadPtc(file);
  ASSERT_TRUE(cloud) << cloud.message();
  ASSERT_EQ(cloud->header.variables.size(), 2u);
  EXPECT_EQ(cloud->header.variables[0].name, "val");
  EXPECT_EQ(cloud->header.variables[1].name, "col");
}

TEST(Bake3d, SixteenChannelsInterpolatedAndRadius) {
  ScratchDir dir;
  const std::string file = dir / "sh.ptc";
  // shBake.sl's call: 16 coefficient channels, "interpolate" 1.
  std::string list, pairs;
  for (int k = 0; k < 16; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "coeff_%02d", k);
    list += (k ? "," : "") + std::string(name);
    pairs += ", \"" + std::string(name) + "\", c[" + std::to_string(k) + "]";
  }
  std::string fill;
  for (int k = 0; k < 16; ++k) fill += " c[" + std::to_string(k) + "] = " + std::to_string(k) + " + s * t;";
  std::string src = "surface b(string file = \"\") { varying float c[16];" + fill +
                    " bake3d(file, \"" + list + "\", P, N" + pairs + ", \"interpolate\", 1, \"radius\", 0.125); }";
  Grid g = StGrid(3, 3, 0.f, 1.f, 0.f, 1.f);
  ASSERT_TRUE(RunOnGrid(src, g, {{"file", file}}));
  ASSERT_TRUE(BakeRegistry::Global().Flush().ok());
  auto cloud = LoadPtc(file);
  ASSERT_TRUE(cloud) << cloud.message();
  ASSERT_EQ(cloud->size(), 4u);  // one point per micropolygon of the 3x3 grid
  ASSERT_EQ(cloud->header.datasize, 16);
  for (size_t p = 0; p < 4; ++p) {
    Vec3 c = cloud->positions[p];
    EXPECT_FLOAT_EQ(cloud->radii[p], 0.125f);
    // Average of s*t over a quad's corners = the product of the averages.
    for (int k = 0; k < 16; ++k) EXPECT_NEAR(cloud->channels[size_t(k)][p], k + c.x * c.y, 1e-5f) << k;
  }
  EXPECT_EQ(cloud->positions[0], Vec3(0.25f, 0.25f, 0));
  EXPECT_EQ(cloud->positions[3], Vec3(0.75f, 0.75f, 0));
}

// A renderer whose world is the camera space moved by (0, 0, 5).
class WorldHost : public ShadingHost {
 public:
  bool SpaceToCurrent(const std::string& space, Matrix16& m) override {
    if (space == "world") {
      m = Matrix16{};
      m.m[14] = 5;  // world -> current: z + 5
      return true;
    }
    return ShadingHost::SpaceToCurrent(space, m);
  }
};

TEST(Bake3d, WorldSpaceByDefaultAndTexture3dReproducesTheField) {
  ScratchDir dir;
  const std::string file = dir / "field.ptc";
  WorldHost host;
  Grid g = StGrid(4, 4, 0.f, 1.f, 0.f, 1.f);
  ASSERT_TRUE(RunOnGrid(kBake, g, {{"file", file}}, nullptr, &host));
  ASSERT_TRUE(BakeRegistry::Global().Flush().ok());
  auto cloud = LoadPtc(file);
  ASSERT_TRUE(cloud) << cloud.message();
  EXPECT_EQ(cloud->positions[0], Vec3(0, 0, -5));  // stored in world space
  EXPECT_EQ(cloud->header.world2eye[14], 5.f);

  auto sh = RunOnGrid(
      "surface l(string file = \"\"; output varying float val = -1; output varying color c = -1;"
      "          output varying float found = 0) {"
      " found = texture3d(file, P, N, \"val\", val, \"col\", c); }",
      g, {{"file", file}}, nullptr, &host);
  ASSERT_TRUE(sh);
  for (int i = 0; i < g.n(); ++i) {
    EXPECT_EQ(sh->Value("found")[i], 1.f);
    EXPECT_FLOAT_EQ(sh->Value("val")[i], Field(g.s[i], g.t[i])) << i;
    EXPECT_FLOAT_EQ(sh->Value("c")[3 * i], g.s[i]) << i;
  }
  // Without the world space, the lookups miss the cloud by 5 units and get
  // the nearest point's values.
  Grid far = StGrid(1, 1, 0.f, 0.f, 0.f, 0.f, 100.f);
  auto miss = RunOnGrid("surface l(string file = \"\"; output varying float val = -1) {"
                        " texture3d(file, P, N, \"val\", val, \"filterradius\", 0.1); }",
                        far, {{"file", file}}, nullptr, &host);
  ASSERT_TRUE(miss);
  EXPECT_FLOAT_EQ(miss->Value("val")[0], 0.f);  // nearest: the point at s = t = 0
}

TEST(Bake3d, Texture3dOnABrickMap) {
  ScratchDir dir;
  const std::string file = dir / "ramp.bkm";
  // A dense cloud of the field v = x on the plane z = 0 over [0, 1]^2.
  PointSet ps;
  ps.name = "ramp";
  ps.channels = {{"v", ChannelType::Float}};
  const int n = 64;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      float px = (x + 0.5f) / n, py = (y + 0.5f) / n;
      ps.positions.push_back({px, py, 0});
      ps.normals.push_back({0, 0, 1});
      ps.radii.push_back(0.5f / n);
      ps.data.push_back(px);
    }
  BuildOptions bo;
  bo.maxError = 0;
  auto data = BuildBrickMap(std::span<const PointSet>(&ps, 1), bo);
  ASSERT_TRUE(data) << data.message();
  ASSERT_TRUE(WriteBrickMap(file, *data).ok());
  Grid g = StGrid(4, 4, 0.2f, 0.8f, 0.2f, 0.8f);
  auto sh = RunOnGrid(
      "surface l(string file = \"\"; output varying float val = -1; output varying float found = 0) {"
      " found = texture3d(file, P, N, \"v\", val, \"filterradius\", 0.02, \"lerp\", 1); }",
      g, {{"file", file}});
  ASSERT_TRUE(sh);
  for (int i = 0; i < g.n(); ++i) {
    EXPECT_EQ(sh->Value("found")[i], 1.f);
    EXPECT_NEAR(sh->Value("val")[i], g.s[i], 0.02f) << i;
  }
}

TEST(Bake3d, Texture3dProblemsAreReported) {
  ScratchDir dir;
  Recorder rec;
  ScopedErrorHandler scope(&rec);
  Grid g = StGrid(2, 1, 0.f, 1.f, 0.f, 0.f);
  const char* src =
      "surface l(string file = \"\"; output varying float val = -1; output varying float found = -1) {"
      " found = texture3d(file, P, N, \"val\", val); }";
  auto sh = RunOnGrid(src, g, {{"file", dir / "none.ptc"}});
  ASSERT_TRUE(sh);
  EXPECT_EQ(sh->Value("found")[0], 0.f);
  ASSERT_EQ(rec.messages.size(), 1u);
  EXPECT_EQ(rec.messages[0], "texture3d: " + (dir / "none.ptc") + ": no such file (lookups return 0)");

  // A colour channel read into a float is a mistake in the shader.
  const std::string file = dir / "c.ptc";
  ASSERT_TRUE(RunOnGrid(kBake, g, {{"file", file}}));
  ASSERT_TRUE(BakeRegistry::Global().Flush().ok());
  std::string error;
  EXPECT_FALSE(RunOnGrid("surface l(string file = \"\"; output varying float val = -1) {"
                         " texture3d(file, P, N, \"col\", val); }",
                         g, {{"file", file}}, &error));
  EXPECT_NE(error.find("channel \"col\" has 3 floats per point, the variable 1"), std::string::npos) << error;
}

TEST(Bake3d, MismatchedChannelsInOneFileAreAnError) {
  ScratchDir dir;
  const std::string file = dir / "m.ptc";
  Grid g = StGrid(2, 1, 0.f, 1.f, 0.f, 0.f);
  ASSERT_TRUE(RunOnGrid(kBake, g, {{"file", file}}));
  std::string error;
  EXPECT_FALSE(RunOnGrid("surface b(string file = \"\") { bake3d(file, \"\", P, N, \"val\", color(1)); }", g,
                         {{"file", file}}, &error));
  EXPECT_NE(error.find("channels (color val) differ from the earlier bake's (float val, color col)"),
            std::string::npos)
      << error;
  BakeRegistry::Global().Discard();
  EXPECT_TRUE(BakeRegistry::Global().PendingFiles().empty());
}

// --- relight: inside a Texture3dFrame a file is checked at its first lookup
// only (a bake of a million grids stat'ed it a million times); outside
// one, at every lookup.
TEST(Bake3d, Texture3dChecksAFileOncePerFrame) {
  ScratchDir dir;
  const std::string file = dir / "frame.ptc";
  auto write = [&](float value, int points) {
    PtcCloud c;
    ASSERT_TRUE(c.header.AddVariable(PtcType::Float, "val").ok());
    c.channels.resize(1);
    for (int i = 0; i < points; ++i) {
      c.positions.push_back(Vec3(float(i), 0, 2));
      c.normals.push_back(Vec3(0, 0, 1));
      c.radii.push_back(0.1f);
      c.channels[0].push_back(value);
    }
    ASSERT_TRUE(SavePtc(file, c).ok());
  };
  const char* lookup = "surface l(string file = \"\"; output varying float val = -1) { texture3d(file, P, N, \"val\", val); }";
  Grid g = StGrid(1, 1, 0.f, 0.f, 0.f, 0.f, 2.f);
  auto value = [&] {
    auto sh = RunOnGrid(lookup, g, {{"file", file}});
    return sh ? sh->Value("val")[0] : -1.f;
  };
  write(1, 1);
  {
    const Texture3dFrame frame;
    EXPECT_EQ(value(), 1.f);
    write(2, 2);  // another size: a new file to any check
    EXPECT_EQ(value(), 1.f);  // the frame's first look stands
  }
  EXPECT_EQ(value(), 2.f);
  write(3, 3);
  EXPECT_EQ(value(), 3.f);
  const Texture3dFrame next;
  EXPECT_EQ(value(), 3.f);
}

}  // namespace
}  // namespace shl::sl
