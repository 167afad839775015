// The brickmake / bkminfo / bkmview command lines, run as a user would.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "brickmap/brickmap.h"
#include "ptc/ptcfile.h"

namespace shl {
namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out;
};

Result Shell(const std::string& cmd) {
  Result r{-1, {}};
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string Tool(const std::string& name) { return std::string(SHL_BINARY_DIR) + "/tools/" + name + "/" + name; }

class Tools : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shl_bkm_tools_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    PtcCloud c;
    ASSERT_TRUE(c.header.AddVariable(PtcType::Float, "unoccluded").ok());
    c.channels.resize(1);
    const int n = 64;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const Vec3 p((x + 0.5f) / n, (y + 0.5f) / n, 0.25f);
        c.positions.push_back(p);
        c.normals.push_back(Vec3(0, 0, 1));
        c.radii.push_back(0.5f / n);
        c.channels[0].push_back(0.25f + 0.5f * p.x);  // linear in x
      }
    ASSERT_TRUE(SavePtc(Path("plane.ptc"), c).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(Tools, BrickmakeThenInfoLookupAndView) {
  const Result make = Shell(Tool("brickmake") + " -maxerror 0.004 -omitgeometry 1 -progress 0 " + Path("plane.ptc") +
                          " " + Path("plane.bkm"));
  ASSERT_EQ(make.code, 0) << make.out;
  EXPECT_NE(make.out.find("level"), std::string::npos) << make.out;
  EXPECT_NE(make.out.find("file size"), std::string::npos) << make.out;
  auto map = BrickMap::Open(Path("plane.bkm"));
  ASSERT_TRUE(map) << map.message();
  EXPECT_FALSE((*map)->Info().hasNormals);

  const Result look = Shell(Tool("bkminfo") + " " + Path("plane.bkm") + " --lookup 0.5,0.5,0.25,0,0,1,0.01 --lookup 9,9,9,0,0,1,0.01");
  ASSERT_EQ(look.code, 0) << look.out;
  float v = 0;
  ASSERT_EQ(std::sscanf(look.out.c_str(), "%f", &v), 1) << look.out;
  EXPECT_NEAR(v, 0.5f, 1e-3f);
  EXPECT_NE(look.out.find("\nnone\n"), std::string::npos) << look.out;

  const Result json = Shell(Tool("bkminfo") + " --json --verify " + Path("plane.bkm"));
  ASSERT_EQ(json.code, 0) << json.out;
  EXPECT_NE(json.out.find("\"channels\": [{\"name\": \"unoccluded\", \"type\": \"float\""), std::string::npos) << json.out;

  const Result view = Shell(Tool("bkmview") + " " + Path("plane.bkm") + " -c unoccluded -level 2 -o " + Path("v.png") +
                          " --width 64 --height 48");
  ASSERT_EQ(view.code, 0) << view.out;
  EXPECT_GT(fs::file_size(Path("v.png")), 100u);
}

TEST_F(Tools, BadInputFailsWithOneLineAndNoOutput) {
  {
    std::ofstream bad(Path("bad.ptc"), std::ios::binary);
    bad << "pptc garbage";
  }
  const Result r = Shell(Tool("brickmake") + " " + Path("bad.ptc") + " " + Path("out.bkm"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(r.out.rfind("brickmake: " + Path("bad.ptc"), 0), 0u) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_FALSE(fs::exists(Path("out.bkm")));

  const Result usage = Shell(Tool("brickmake") + " -maxerror -1 " + Path("plane.ptc") + " " + Path("out.bkm"));
  EXPECT_EQ(usage.code, 2) << usage.out;
  const Result word = Shell(Tool("brickmake") + " -maxerror abc " + Path("plane.ptc") + " " + Path("out.bkm"));
  EXPECT_EQ(word.code, 2) << word.out;
  EXPECT_NE(word.out.find("expected a non-negative number, got 'abc'"), std::string::npos) << word.out;
  EXPECT_LT(word.out.size(), 200u) << word.out;

  {
    std::ofstream bad(Path("bad.bkm"), std::ios::binary);
    bad << "SHLBRICK and then nothing useful";
  }
  const Result info = Shell(Tool("bkminfo") + " " + Path("bad.bkm"));
  EXPECT_EQ(info.code, 1) << info.out;
  EXPECT_NE(info.out.find("bkminfo: " + Path("bad.bkm") + ": not a brick map"), std::string::npos) << info.out;
}

}  // namespace
}  // namespace shl
