// shtxmake as a user runs it: wrap modes stored in the file, MIP levels, the
// environment and shadow forms, exit codes and one-line errors, no output
// file after a failure.
#include <algorithm>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/tools/toolrun.h"
#include "util/imageio.h"
#include "util/maketexture.h"
#include "util/texture.h"

namespace shl {
namespace {

namespace fs = std::filesystem;

const std::string& Dir() {
  static const std::string d = tooltest::ProcessScratchDir("shl-shtxmake");
  return d;
}

tooltest::Outcome RunShtxmake(const std::string& args) {
  return tooltest::RunIn(Dir(), SHL_BINARY_DIR "/tools/shtxmake/shtxmake", args);
}

// One texel value looked up with the file's own wrap modes.
float At(const std::string& file, float s, float t) {
  auto tex = TextureFile::Open(Dir() + file);
  EXPECT_TRUE(tex) << tex.message();
  float v = -1;
  TextureLookupOptions o;
  o.interp = TextureInterp::Closest;
  if (tex) tex->Lookup(o, s, t, 0, 0, 0, 0, 1, &v);
  return v;
}

class Shtxmake : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    Image grey(16, 16, 1, 0.5f);
    ASSERT_TRUE(WriteImage(Dir() + "grey.tif", grey).ok());
    Image ramp(16, 8, 1);
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 16; ++x) ramp.At(x, y)[0] = float(x);
    ASSERT_TRUE(WriteImage(Dir() + "ramp.tif", ramp).ok());
  }
  static void TearDownTestSuite() { fs::remove_all(Dir()); }
};

TEST_F(Shtxmake, WrapModesAreStoredInTheFile) {
  tooltest::Outcome r = RunShtxmake("-smode clamp -tmode black grey.tif st.tx");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "st.tx: texture, 16x16, 1 channel(s), 5 MIP level(s)\n");
  EXPECT_EQ(r.err, "");
  EXPECT_FLOAT_EQ(At("st.tx", 1.5f, 0.5f), 0.5f);  // clamped in s
  EXPECT_FLOAT_EQ(At("st.tx", 0.5f, 1.5f), 0.f);   // black in t
  ASSERT_EQ(RunShtxmake("-q -mode periodic ramp.tif p.tx").code, 0);
  EXPECT_FLOAT_EQ(At("p.tx", 1 + 3.5f / 16, 0.5f), 3.f);  // periodic: texel 3 again
  EXPECT_FLOAT_EQ(At("p.tx", -0.5f / 16, 0.5f), 15.f);
  // --filter and --width reach the levels: a box 4 texels of level 1 wide.
  ASSERT_EQ(RunShtxmake("-q -filter box -swidth 4 -twidth 1 ramp.tif wide.tx").code, 0);
  auto level = ReadTextureLevel(Dir() + "wide.tx", 1);
  ASSERT_TRUE(level) << level.message();
  EXPECT_NEAR(level->At(3, 2)[0], 6.5f, 1e-4f);  // level-0 texels 3..10 (a box of 4 level-1 texels)
}

TEST_F(Shtxmake, EnvironmentAndShadowForms) {
  tooltest::Outcome ll = RunShtxmake("-envlatl ramp.tif sky.env");
  ASSERT_EQ(ll.code, 0) << ll.err;
  EXPECT_EQ(ll.out, "sky.env: lat-long environment, 16x8, 1 channel(s), 5 MIP level(s)\n");
  EXPECT_FLOAT_EQ(At("sky.env", 1 + 3.5f / 16, 0.5f), 3.f);  // s periodic
  EXPECT_FLOAT_EQ(At("sky.env", 3.5f / 16, 1.5f), 3.f);      // t clamped
  tooltest::Outcome cube = RunShtxmake("-envcube grey.tif grey.tif grey.tif grey.tif grey.tif grey.tif -fov 100 room.env");
  ASSERT_EQ(cube.code, 0) << cube.err;
  EXPECT_EQ(cube.out, "room.env: cube-face environment, 48x32, 1 channel(s), 6 MIP level(s)\n");
  auto env = TextureFile::Open(Dir() + "room.env");
  ASSERT_TRUE(env);
  EXPECT_FLOAT_EQ(env->cubeFov(), 100);
  DepthMap m;
  m.depth = Image(8, 8, 1, 3.f);
  for (int k = 0; k < 16; ++k) m.worldToCamera[k] = m.worldToScreen[k] = float(k == 0 || k == 5 || k == 10 || k == 15);
  ASSERT_TRUE(WriteDepthMap(Dir() + "z.exr", m).ok());
  tooltest::Outcome sh = RunShtxmake("-shadow z.exr light.shd");
  ASSERT_EQ(sh.code, 0) << sh.err;
  EXPECT_EQ(sh.out, "light.shd: shadow map, 8x8, 1 channel(s), 1 MIP level(s)\n");
  auto back = ReadDepthMap(Dir() + "light.shd");
  ASSERT_TRUE(back) << back.message();
  EXPECT_EQ(back->worldToScreen, m.worldToScreen);
}

TEST_F(Shtxmake, BadInputIsOneLineAndNoOutput) {
  struct Case {
    std::string args, needle;
    int code;
  };
  const Case cases[] = {
      {"-mode repeat grey.tif never.tx", "--mode: repeat not in {black,clamp,periodic,mirror}", 2},
      {"-filter lanczos9 grey.tif never.tx", "--filter: unknown filter 'lanczos9'", 2},
      {"-width 0 grey.tif never.tx", "--width", 2},
      {"-envlatl -shadow grey.tif never.tx", "exclude each other", 2},
      {"-envcube grey.tif grey.tif never.tx", "-envcube takes six faces", 2},
      {"grey.tif a.tif never.tx", "expected an input and an output file", 2},
      {"-envlatl -mode clamp grey.tif never.tx", "wrap modes are fixed", 2},
      {"missing.tif never.tx", "missing.tif: cannot open", 1},
      {"-shadow grey.tif never.tx", "grey.tif: not a depth map", 1},
      {"-envcube grey.tif grey.tif grey.tif ramp.tif grey.tif grey.tif never.tx", "cube face ny", 1},
  };
  for (const Case& c : cases) {
    tooltest::Outcome r = RunShtxmake(c.args);
    EXPECT_EQ(r.code, c.code) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("shtxmake: ", 0), 0u) << r.err;
    EXPECT_EQ(r.out, "") << c.args;
    EXPECT_FALSE(fs::exists(Dir() + "never.tx")) << c.args;
  }
}

}  // namespace
}  // namespace shl
