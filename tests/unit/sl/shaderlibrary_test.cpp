// Loading shaders by name: search path, .slx written beside the source,
// recompiles when the source is newer, clear errors.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "renderer/sl/shaderlibrary.h"
#include "renderer/sl/vm.h"
#include "services_testutil.h"

namespace shl::sl {
namespace {

using testing::ScratchDir;

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// Ci of the shader's default run on one point.
float RunCi(const std::shared_ptr<const Program>& p) {
  Shader sh(p);
  sh.SetGrid(1);
  EXPECT_TRUE(sh.Run().ok());
  return sh.Value("Ci")[0];
}

TEST(ShaderLibrary, CompilesOnceWritesSlxAndRecompilesWhenStale) {
  ScratchDir dir;
  const std::string sl = dir / "foo.sl", slx = dir / "foo.slx";
  WriteFile(sl, "surface foo(float Kd = 0.5) { Ci = Kd; }");
  ShaderLibrary lib;
  lib.SetSearchPath(dir.str());
  auto a = lib.Load("foo");
  ASSERT_TRUE(a) << a.message();
  EXPECT_EQ(lib.Compiles(), 1);
  EXPECT_TRUE(std::filesystem::exists(slx));
  EXPECT_FLOAT_EQ(RunCi(*a), 0.5f);
  auto b = lib.Load("foo.sl");
  ASSERT_TRUE(b);
  EXPECT_EQ(a->get(), b->get());  // cached
  EXPECT_EQ(lib.Compiles(), 1);

  // A new library (another process) loads the .slx without compiling.
  ShaderLibrary other;
  other.SetSearchPath(dir.str());
  auto c = other.Load("foo");
  ASSERT_TRUE(c) << c.message();
  EXPECT_EQ(other.Compiles(), 0);
  EXPECT_FLOAT_EQ(RunCi(*c), 0.5f);

  // The source changes (and is newer than the .slx): recompiled.
  WriteFile(sl, "surface foo(float Kd = 0.25) { Ci = Kd; }");
  auto later = std::filesystem::last_write_time(slx) + std::chrono::seconds(10);
  std::filesystem::last_write_time(sl, later);
  auto d = lib.Load("foo");
  ASSERT_TRUE(d) << d.message();
  EXPECT_EQ(lib.Compiles(), 2);
  EXPECT_FLOAT_EQ(RunCi(*d), 0.25f);
}

TEST(ShaderLibrary, SearchPathOrderAmpersandAndAt) {
  ScratchDir a("a"), b("b");
  WriteFile(a / "s.sl", "surface s() { Ci = 1; }");
  WriteFile(b / "s.sl", "surface s() { Ci = 2; }");
  ShaderLibrary lib(b.str());  // "@" = b
  lib.SetSearchPath(a.str());
  lib.SetSearchPath("/nonexistent:&:@");
  ASSERT_EQ(lib.SearchPath().size(), 3u);
  EXPECT_EQ(lib.SearchPathString(), "/nonexistent:" + a.str() + ":" + b.str());
  auto p = lib.Load("s");
  ASSERT_TRUE(p) << p.message();
  EXPECT_FLOAT_EQ(RunCi(*p), 1.f);  // the first directory that has it
  auto q = lib.Load(b / "s");       // a path bypasses the search path
  ASSERT_TRUE(q) << q.message();
  EXPECT_FLOAT_EQ(RunCi(*q), 2.f);
}

TEST(ShaderLibrary, Errors) {
  ScratchDir dir;
  ShaderLibrary lib;
  lib.SetSearchPath(dir.str() + ":/nonexistent");
  EXPECT_EQ(lib.Load("nope").message(),
            "shader 'nope' not found in search path '" + dir.str() + ":/nonexistent'");
  WriteFile(dir / "bad.sl", "surface bad() {\n  Ci = undefinedthing;\n}\n");
  auto r = lib.Load("bad");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.message().rfind(dir / "bad.sl" + ":2:8: ", 0), 0u) << r.message();
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.slx"));
  // A damaged .slx without a source is reported; with a source it is rebuilt.
  WriteFile(dir / "dmg.slx", "slx 1\ngarbage\n");
  EXPECT_NE(lib.Load("dmg").message().find("dmg.slx"), std::string::npos);
  WriteFile(dir / "old.slx", "slx 9\n");
  WriteFile(dir / "old.sl", "surface old() { Ci = 3; }");
  std::filesystem::last_write_time(dir / "old.slx",
                                   std::filesystem::last_write_time(dir / "old.sl") + std::chrono::seconds(5));
  auto o = lib.Load("old");
  ASSERT_TRUE(o) << o.message();
  EXPECT_FLOAT_EQ(RunCi(*o), 3.f);
}

}  // namespace
}  // namespace shl::sl
