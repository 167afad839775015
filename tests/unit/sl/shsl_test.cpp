// shsl as a user runs it: several files in one call, exit codes, and a short
// report for hopeless input.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/scratch.h"

namespace {

namespace fs = std::filesystem;

const std::string kShsl = SHL_BINARY_DIR "/tools/shsl/shsl";

// A fresh folder per test and process: shsl writes <shader>.slx into the
// current directory.
std::string Dir() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const std::string d = shl::test::ProcessScratchDir("shsl") + info->name() + "/";
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct Result {
  int code;
  std::string err;
};

// Runs shsl with `args` in `dir`.
Result Shsl(const std::string& dir, const std::string& args) {
  const std::string errFile = dir + "stderr.txt";
  const int status = std::system(("cd " + dir + " && " + kShsl + " " + args + " >/dev/null 2>" + errFile).c_str());
  std::ifstream in(errFile);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

TEST(Shsl, CompilesSeveralFilesAndCarriesOnPastOneThatFails) {
  const std::string d = Dir();
  Write(d + "a.sl", "surface first() { Ci = 1; }\n");
  Write(d + "b.sl", "surface broken() { Ci = nothing; }\n");
  Write(d + "c.sl", "surface third() { Ci = 0; }\nlight fourth() { }\n");
  Result r = Shsl(d, "a.sl b.sl c.sl");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(fs::is_regular_file(d + "first.slx"));
  EXPECT_FALSE(fs::exists(d + "broken.slx"));
  EXPECT_TRUE(fs::is_regular_file(d + "third.slx"));
  EXPECT_TRUE(fs::is_regular_file(d + "fourth.slx"));
  EXPECT_NE(r.err.find("b.sl:1:25: error: unknown variable 'nothing'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("shsl: b.sl: 1 error(s), 0 warning(s); nothing written"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("shsl: 1 of 3 files failed"), std::string::npos) << r.err;

  fs::remove(d + "first.slx");
  r = Shsl(d, "a.sl c.sl");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(d + "first.slx"));
}

TEST(Shsl, OutputNeedsASingleInputAndASingleShader) {
  const std::string d = Dir();
  Write(d + "a.sl", "surface first() { Ci = 1; }\n");
  Write(d + "c.sl", "surface third() { Ci = 0; }\nlight fourth() { }\n");
  Result r = Shsl(d, "a.sl a.sl -o x.slx");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("-o"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d + "x.slx"));
  r = Shsl(d, "c.sl -o x.slx");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("c.sl defines 2 shaders; -o needs exactly one"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d + "x.slx"));
  r = Shsl(d, "a.sl -o x.slx");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(d + "x.slx"));
}

TEST(Shsl, RandomBytesGiveTwentyErrorsAndACount) {
  const std::string d = Dir();
  std::mt19937 rng(4179);
  std::string bytes(8000, '\0');
  for (char& c : bytes) c = char(rng());
  Write(d + "random.sl", bytes);
  Result r = Shsl(d, "random.sl");
  EXPECT_EQ(r.code, 1);
  // Each kept error takes three lines (message, source line, caret), then the
  // count of the rest and the summary.
  EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 20 * 3 + 2) << r.err;
  EXPECT_NE(r.err.find("\n... and "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" more errors\nshsl: random.sl: "), std::string::npos) << r.err;
}

}  // namespace
