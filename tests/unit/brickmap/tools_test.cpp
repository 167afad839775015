// The brickmake / bkminfo / bkmview command lines, run as a user would.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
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

  // At most 8192 a side (16384 x 16384 took 11 GB and minutes): a usage error.
  const Result huge = Shell(Tool("bkmview") + " " + Path("plane.bkm") + " -o " + Path("huge.png") +
                            " --width 16384 --height 16384");
  EXPECT_EQ(huge.code, 2) << huge.out;
  EXPECT_NE(huge.out.find("--width"), std::string::npos) << huge.out;
  EXPECT_NE(huge.out.find("8192"), std::string::npos) << huge.out;
  EXPECT_FALSE(fs::exists(Path("huge.png")));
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

// Lookups are scripted: the answers only, one line per query; a bad query
// line names the file, the line and what is wrong with it.
TEST_F(Tools, BkminfoLookupFile) {
  ASSERT_EQ(Shell(Tool("brickmake") + " -progress 0 " + Path("plane.ptc") + " " + Path("plane.bkm")).code, 0);
  const std::string info = Tool("bkminfo") + " " + Path("plane.bkm");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(Path(name), std::ios::binary) << text;
    return Path(name);
  };
  const Result good = Shell(info + " --lookup-file " +
                            write("q.txt", "# x y z nx ny nz r\n0.5,0.5,0.25,0,0,1,0.01\n\n 0.25 0.5 0.25 0 0 1 0\r\n"));
  ASSERT_EQ(good.code, 0) << good.out;
  float a = 0, b = 0;
  ASSERT_EQ(std::sscanf(good.out.c_str(), "%f\n%f", &a, &b), 2) << good.out;
  EXPECT_NEAR(a, 0.5f, 1e-3f);
  EXPECT_NEAR(b, 0.375f, 0.01f);  // the finest voxel around x = 0.25
  EXPECT_EQ(std::count(good.out.begin(), good.out.end(), '\n'), 2) << good.out;

  // A file without queries prints nothing (not the map summary).
  const Result none = Shell(info + " --lookup-file " + write("empty.txt", "# nothing\n  \n"));
  EXPECT_EQ(none.code, 0);
  EXPECT_EQ(none.out, "");

  const Result bad = Shell(info + " --lookup-file " + write("bad.txt", "0.5,0.5,0.25,0,0,1,0.01\n0.5,0.5,abc,0,0,1,0.01\n"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_EQ(bad.out, "bkminfo: " + Path("bad.txt") + ":2: z 'abc' is not a number\n");
  EXPECT_EQ(Shell(info + " --lookup-file " + write("short.txt", "1,2,3,0,0,1\n")).out,
            "bkminfo: " + Path("short.txt") + ":1: expected 7 numbers x,y,z,nx,ny,nz,radius, got 6\n");
  EXPECT_EQ(Shell(info + " --lookup-file " + write("neg.txt", "\n1,2,3,0,0,1,-1\n")).out,
            "bkminfo: " + Path("neg.txt") + ":2: radius must not be negative\n");
  EXPECT_EQ(Shell(info + " --lookup 1,2,3,0,0,1,1e50").out,
            "bkminfo: --lookup 1,2,3,0,0,1,1e50: radius '1e50' is not a finite float\n");
  EXPECT_EQ(Shell(info + " --lookup 1,,3,0,0,1,1").out, "bkminfo: --lookup 1,,3,0,0,1,1: y is missing\n");
  const Result dir = Shell(info + " --lookup-file " + dir_.string());
  EXPECT_EQ(dir.code, 1);
  EXPECT_EQ(dir.out, "bkminfo: " + dir_.string() + ": is a directory\n");
}

// A brick found damaged while looking up or rendering is reported once and
// makes the tool fail; bkmview then writes no image.
TEST_F(Tools, DamagedBrickOnDemandFailsTheTools) {
  ASSERT_EQ(Shell(Tool("brickmake") + " -progress 0 " + Path("plane.ptc") + " " + Path("plane.bkm")).code, 0);
  std::vector<char> bytes;
  {
    std::ifstream in(Path("plane.bkm"), std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes.size(), 200u);
  uint64_t dataOffset = 0;
  std::memcpy(&dataOffset, &bytes[104], 8);
  bytes[dataOffset + 64] ^= 0x55;  // the first value of the root brick
  std::ofstream(Path("damaged.bkm"), std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));

  const std::string message = Path("damaged.bkm") + ": byte " + std::to_string(dataOffset) +
                              ": brick 0 is damaged (checksum mismatch)\n";
  // A filter radius as large as the map reads the root brick.
  const Result look = Shell(Tool("bkminfo") + " " + Path("damaged.bkm") + " --lookup 0.5,0.5,0.25,0,0,1,10");
  EXPECT_EQ(look.code, 1) << look.out;
  EXPECT_NE(look.out.find("bkminfo: error: " + message), std::string::npos) << look.out;
  const Result view = Shell(Tool("bkmview") + " " + Path("damaged.bkm") + " -level 0 -o " + Path("d.png") +
                            " --width 32 --height 32");
  EXPECT_EQ(view.code, 1) << view.out;
  EXPECT_EQ(view.out, "bkmview: error: " + message);
  EXPECT_FALSE(fs::exists(Path("d.png")));
  // The header and TOC are intact: the summary still works, --verify fails.
  EXPECT_EQ(Shell(Tool("bkminfo") + " " + Path("damaged.bkm")).code, 0);
  const Result verify = Shell(Tool("bkminfo") + " --verify " + Path("damaged.bkm"));
  EXPECT_EQ(verify.code, 1);
  EXPECT_EQ(verify.out, "bkminfo: " + message);
}

// brickmake on bad clouds and outputs: one line, exit 1, no output file.
TEST_F(Tools, BrickmakeBadCloudsAndOutputs) {
  PtcCloud c;
  ASSERT_TRUE(c.header.AddVariable(PtcType::Float, "v").ok());
  c.channels.resize(1);
  ASSERT_TRUE(SavePtc(Path("empty.ptc"), c).ok());
  for (int i = 0; i < 10; ++i) {
    c.positions.push_back(Vec3(float(i), 0, 0));
    c.normals.push_back(Vec3(0, 0, 1));
    c.radii.push_back(i == 6 ? 0.f : 0.1f);
    c.channels[0].push_back(1.f);
  }
  ASSERT_TRUE(SavePtc(Path("zero.ptc"), c).ok());
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {Path("empty.ptc") + " " + Path("o.bkm"), Path("empty.ptc") + ": no points"},
      {Path("zero.ptc") + " " + Path("o.bkm"), Path("zero.ptc") + ": point 6: radius 0 is not positive and finite"},
      {Path("missing.ptc") + " " + Path("o.bkm"), Path("missing.ptc") + ": cannot open: No such file or directory"},
      {Path("plane.ptc") + " " + Path("zero.ptc") + " " + Path("o.bkm"),
       Path("zero.ptc") + ": its channels differ from those of " + Path("plane.ptc")},
      {Path("plane.ptc") + " " + Path("no/such/dir/o.bkm"),
       Path("no/such/dir/o.bkm") + ": cannot create file: No such file or directory"},
  };
  for (const Case& k : cases) {
    const Result r = Shell(Tool("brickmake") + " " + k.args);
    EXPECT_EQ(r.code, 1) << k.args;
    EXPECT_EQ(r.out, "brickmake: " + k.message + "\n") << k.args;
    EXPECT_FALSE(fs::exists(Path("o.bkm")));
  }
  // Nothing but the finished file is left in the output directory.
  ASSERT_EQ(Shell(Tool("brickmake") + " -progress 0 " + Path("plane.ptc") + " " + Path("o.bkm")).code, 0);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.path().filename().string().find(".tmp") != std::string::npos;
  EXPECT_EQ(files, 0);
}

}  // namespace
}  // namespace shl
