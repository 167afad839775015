// The plugin host against the two test plugins (plugins/testiter.cpp,
// plugins/testclassic.c), which are built only against the public headers.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include <unistd.h>

#include "tests/unit/shadeops/testutil.h"

namespace shl::shadeop {
namespace {
using test::Arg;
using test::PluginDir;
using test::Type;

constexpr float kUntouched = -999.0f;
// Grid of 8 points, the odd ones inactive.
const std::array<uint8_t, 8> kMask = {1, 0, 1, 0, 1, 0, 1, 0};

struct Fixture : ::testing::Test {
  Fixture() : scoped(&handler), host({PluginDir()}) {}
  Plugin* Load(const char* name) {
    Expected<Plugin*> p = host.LoadPlugin(name, {"test.sl", 3, 1});
    EXPECT_TRUE(p) << p.message();
    return p ? *p : nullptr;
  }
  Resolved Get(const char* name, std::vector<ArgType> types, std::vector<Plugin*> plugins) {
    Expected<Resolved> r = host.Resolve(name, types, plugins, {"test.sl", 7, 5});
    EXPECT_TRUE(r) << r.message();
    return r ? *r : Resolved{};
  }
  test::RecordingHandler handler;
  ScopedErrorHandler scoped;
  PluginHost host;
};

using Iterator = Fixture;
using Classic = Fixture;

TEST_F(Iterator, PerGridWithRunMaskAndUniformArgument) {
  Plugin* p = Load("testiter");
  ASSERT_TRUE(p);
  Resolved f = Get("scale", {Type(ValueType::Float), Type(ValueType::Float, false)}, {p});
  ASSERT_TRUE(f.function);
  EXPECT_EQ(f.iface, Interface::Iterator);
  std::vector<float> r(8, kUntouched), a = {1, 2, 3, 4, 5, 6, 7, 8};
  float b = 10;
  std::vector<GridArg> args = {Arg(ValueType::Float, r.data(), true, true),
                               Arg(ValueType::Float, a.data(), true),
                               Arg(ValueType::Float, &b, false)};
  ASSERT_TRUE(host.Call(f, {8, kMask.data()}, args));
  EXPECT_EQ(r, (std::vector<float>{10, kUntouched, 30, kUntouched, 50, kUntouched, 70, kUntouched}));
}

TEST_F(Iterator, ArraysContiguousAndStructureOfArrays) {
  Plugin* p = Load("testiter");
  Resolved f = Get("sum", {Type(ValueType::Float, true, 4)}, {p});
  const int n = 8;
  // Point-major: a[p*4 + e] = p + e.
  std::vector<float> a(n * 4), r(n, kUntouched);
  for (int q = 0; q < n; ++q)
    for (int e = 0; e < 4; ++e) a[q * 4 + e] = float(q + e);
  std::vector<GridArg> args = {Arg(ValueType::Float, r.data(), true, true),
                               Arg(ValueType::Float, a.data(), true, false, 4)};
  ASSERT_TRUE(host.Call(f, {n, kMask.data()}, args));
  for (int q = 0; q < n; ++q) EXPECT_EQ(r[q], q % 2 ? kUntouched : float(4 * q + 6)) << q;

  // Element-major (one register per element), gathered by the host.
  std::vector<float> soa(n * 4);
  for (int q = 0; q < n; ++q)
    for (int e = 0; e < 4; ++e) soa[e * n + q] = float(q + e);
  std::fill(r.begin(), r.end(), kUntouched);
  args[1].data = soa.data();
  args[1].pointStride = 1;
  args[1].elementStride = n;
  ASSERT_TRUE(host.Call(f, {n, nullptr}, args));
  for (int q = 0; q < n; ++q) EXPECT_EQ(r[q], float(4 * q + 6)) << q;
}

TEST_F(Iterator, OutputArrayIsWrittenBackOnlyAtActivePoints) {
  Plugin* p = Load("testiter");
  Resolved f = Get("accumulate", {Type(ValueType::Float, true, 3, true), Type(ValueType::Vector)}, {p});
  const int n = 8;
  std::vector<float> acc(n * 3, 1.0f), v(n * 3);
  for (int q = 0; q < n; ++q)
    for (int c = 0; c < 3; ++c) v[q * 3 + c] = float(10 * q + c);
  // acc stored component-major (3 registers), so the host copies both ways.
  GridArg accArg = Arg(ValueType::Float, acc.data(), true, true, 3);
  accArg.pointStride = 1;
  accArg.elementStride = n;
  std::vector<GridArg> args = {Arg(ValueType::Void, nullptr, true), accArg,
                               Arg(ValueType::Vector, v.data(), true)};
  ASSERT_TRUE(host.Call(f, {n, kMask.data()}, args));
  for (int q = 0; q < n; ++q)
    for (int e = 0; e < 3; ++e)
      EXPECT_EQ(acc[e * n + q], q % 2 ? 1.0f : 1.0f + float(10 * q + e)) << q << " " << e;
}

TEST_F(Iterator, OverloadsPickTheClosestType) {
  Plugin* p = Load("testiter");
  std::vector<Plugin*> ps{p};
  Resolved ff = Get("twice", {Type(ValueType::Float)}, ps);
  Resolved fc = Get("twice", {Type(ValueType::Color)}, ps);
  Resolved fv = Get("twice", {Type(ValueType::Vector)}, ps);
  EXPECT_EQ(ff.prototype->ToString(), "float twice(float)");
  EXPECT_EQ(fc.prototype->ToString(), "color twice(color)");
  EXPECT_EQ(fv.prototype->ToString(), "point twice(point)");
  EXPECT_EQ(fv.cost, 1);
  // Preferred result type breaks the float tie towards color.
  Expected<Resolved> fr = host.Resolve("twice", std::vector<ArgType>{Type(ValueType::Float)}, ps, {},
                                       ValueType::Color);
  ASSERT_TRUE(fr);
  EXPECT_EQ(fr->prototype->ToString(), "color twice(color)");

  std::vector<float> c = {1, 2, 3}, r(3, 0);
  ASSERT_TRUE(host.Call(fc, {1, nullptr},
                        std::vector<GridArg>{Arg(ValueType::Color, r.data(), false, true),
                                             Arg(ValueType::Color, c.data(), false)}));
  EXPECT_EQ(r, (std::vector<float>{102, 104, 106}));
  // A vector passed to the point overload uses the same storage.
  ASSERT_TRUE(host.Call(fv, {1, nullptr},
                        std::vector<GridArg>{Arg(ValueType::Vector, r.data(), false, true),
                                             Arg(ValueType::Vector, c.data(), false)}));
  EXPECT_EQ(r, (std::vector<float>{2, 4, 6}));

  Expected<Resolved> none = host.Resolve("twice", std::vector<ArgType>{Type(ValueType::String)}, ps,
                                         {"test.sl", 9, 2});
  ASSERT_FALSE(none);
  EXPECT_NE(none.message().find("test.sl:9:2: no overload of 'twice' matches twice(varying string)"),
            std::string::npos)
      << none.message();
  EXPECT_NE(none.message().find("\"color twice(color)\""), std::string::npos);
}

TEST_F(Iterator, StringsInAndOut) {
  Plugin* p = Load("testiter");
  Resolved flen = Get("len", {Type(ValueType::String)}, {p});
  const char* names[4] = {"a", "bb", "ccc", "dddd"};
  std::vector<float> r(4, kUntouched);
  ASSERT_TRUE(host.Call(flen, {4, kMask.data()},
                        std::vector<GridArg>{Arg(ValueType::Float, r.data(), true, true),
                                             Arg(ValueType::String, names, true)}));
  EXPECT_EQ(r, (std::vector<float>{1, kUntouched, 3, kUntouched}));

  Resolved fup = Get("upper", {Type(ValueType::String, false)}, {p});
  const char* in = "shadow";
  const char* out = nullptr;
  ASSERT_TRUE(host.Call(fup, {1, nullptr},
                        std::vector<GridArg>{Arg(ValueType::String, &out, false, true),
                                             Arg(ValueType::String, &in, false)}));
  ASSERT_NE(out, nullptr);
  EXPECT_STREQ(out, "SHADOW");
}

TEST_F(Iterator, UniformResultIntoVaryingRegisterIsBroadcast) {
  Plugin* p = Load("testiter");
  Resolved f = Get("ident", {Type(ValueType::String, false)}, {p});
  EXPECT_EQ(f.prototype->result.detail, Detail::Uniform);
  const char* name = "abc";
  std::vector<float> m(8 * 16, kUntouched);
  ASSERT_TRUE(host.Call(f, {8, kMask.data()},
                        std::vector<GridArg>{Arg(ValueType::Matrix, m.data(), true, true),
                                             Arg(ValueType::String, &name, false)}));
  for (int q = 0; q < 8; ++q)
    for (int k = 0; k < 16; ++k)
      EXPECT_EQ(m[q * 16 + k], q % 2 ? kUntouched : (k % 5 == 0 ? 3.0f : 0.0f)) << q << " " << k;
}

TEST_F(Iterator, RawDataAndRunFlags) {
  Plugin* p = Load("testiter");
  Resolved f = Get("rawsum", {Type(ValueType::Float)}, {p});
  std::vector<float> r(8, kUntouched), a = {1, 2, 3, 4, 5, 6, 7, 8};
  ASSERT_TRUE(host.Call(f, {8, kMask.data()},
                        std::vector<GridArg>{Arg(ValueType::Float, r.data(), true, true),
                                             Arg(ValueType::Float, a.data(), true)}));
  EXPECT_EQ(r, (std::vector<float>{16, kUntouched, 16, kUntouched, 16, kUntouched, 16, kUntouched}));
}

TEST_F(Iterator, UniformArgumentToVaryingParameterIsBroadcast) {
  Plugin* p = Load("testiter");
  Resolved f = Get("rawsumv", {Type(ValueType::Float, false)}, {p});
  std::vector<float> r(8, kUntouched);
  float a = 2.5f;
  ASSERT_TRUE(host.Call(f, {8, kMask.data()},
                        std::vector<GridArg>{Arg(ValueType::Float, r.data(), true, true),
                                             Arg(ValueType::Float, &a, false)}));
  // rawsum reads the argument with GetData and a non-zero stride.
  EXPECT_EQ(r, (std::vector<float>{10, kUntouched, 10, kUntouched, 10, kUntouched, 10, kUntouched}));
}

TEST_F(Iterator, FailuresBecomeStatusWithPosition) {
  Plugin* p = Load("testiter");
  float r = 0, a = 1;
  std::vector<GridArg> args = {Arg(ValueType::Float, &r, false, true), Arg(ValueType::Float, &a, false)};
  Status s = host.Call(Get("fails", {Type(ValueType::Float)}, {p}), {1, nullptr}, args, {"x.sl", 4, 2});
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("x.sl:4:2: fails ("), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("returned error code 3"), std::string::npos) << s.message();
  ASSERT_FALSE(handler.messages.empty());
  EXPECT_NE(handler.messages.back().find("x.sl:4:2: warning: plugin testiter.so: about to fail with 3"),
            std::string::npos)
      << handler.messages.back();

  Status t = host.Call(Get("throws", {Type(ValueType::Float)}, {p}), {1, nullptr}, args);
  ASSERT_FALSE(t);
  EXPECT_NE(t.message().find("threw: boom"), std::string::npos) << t.message();

  // Wrong argument type for the prototype.
  std::vector<GridArg> bad = {Arg(ValueType::Float, &r, false, true), Arg(ValueType::Color, &a, false)};
  Status u = host.Call(Get("twice", {Type(ValueType::Float)}, {p}), {1, nullptr}, bad);
  ASSERT_FALSE(u);
  EXPECT_NE(u.message().find("argument 1 is color, the prototype wants float"), std::string::npos)
      << u.message();
  // The malformed table entry was reported when the plugin loaded.
  bool sawBroken = false;
  for (const std::string& m : handler.messages) sawBroken |= m.find("float broken(float") != std::string::npos;
  EXPECT_TRUE(sawBroken);
}

TEST_F(Iterator, PluginLookupAndLifecycle) {
  test::PluginCounters counters("testiter.so");
  ASSERT_TRUE(counters.ok());
  const int tableInits = counters["table_inits"], inits = counters["iter_inits"];
  const int cleanups = counters["iter_cleanups"], tableCleanups = counters["table_cleanups"];
  {
    PluginHost h({PluginDir()});
    // Another studio's absolute path falls back to the base name.
    Expected<Plugin*> p = h.LoadPlugin("/CINE/_GlobalScripts/RenderMan/testiter", {"a.sl", 1, 1});
    ASSERT_TRUE(p) << p.message();
    Expected<Plugin*> again = h.LoadPlugin(PluginDir() + "/testiter.so");
    ASSERT_TRUE(again);
    EXPECT_EQ(*p, *again);
    EXPECT_EQ(counters["table_inits"], tableInits + 1);
    std::vector<Plugin*> ps{*p};
    ASSERT_TRUE(h.Resolve("scale", std::vector<ArgType>{Type(ValueType::Float), Type(ValueType::Float, false)}, ps));
    ASSERT_TRUE(h.Resolve("scale", std::vector<ArgType>{Type(ValueType::Float), Type(ValueType::Float, false)}, ps));
    EXPECT_EQ(counters["iter_inits"], inits + 1);
    EXPECT_EQ(counters["iter_cleanups"], cleanups);
    // Iterator functions come only from plugins the shader names.
    EXPECT_FALSE(h.Resolve("scale", std::vector<ArgType>{Type(ValueType::Float), Type(ValueType::Float, false)}, {}));
  }
  EXPECT_EQ(counters["iter_cleanups"], cleanups + 1);
  EXPECT_EQ(counters["table_cleanups"], tableCleanups + 1);

  PluginHost h({"/nonexistent"});
  Expected<Plugin*> missing = h.LoadPlugin("nosuchplugin", {"b.sl", 2, 1});
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.message(), "b.sl:2:1: plugin \"nosuchplugin\" not found (shader search path: /nonexistent)");
}

TEST_F(Iterator, ConcurrentCallsFromThreads) {
  Plugin* p = Load("testiter");
  Resolved f = Get("upper", {Type(ValueType::String, false)}, {p});
  std::vector<std::thread> threads;
  std::array<bool, 4> ok{};
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      std::string in = "t" + std::to_string(t) + "x";
      bool good = true;
      for (int i = 0; i < 200; ++i) {
        const char* s = in.c_str();
        const char* out = nullptr;
        Status st = host.Call(f, {1, nullptr},
                              std::vector<GridArg>{Arg(ValueType::String, &out, false, true),
                                                   Arg(ValueType::String, &s, false)});
        good &= st.ok() && out && std::string(out) == "T" + std::to_string(t) + "X";
      }
      ok[t] = good;
    });
  for (auto& th : threads) th.join();
  for (bool b : ok) EXPECT_TRUE(b);
}

// ------------------------------------------------------------------ classic

TEST_F(Classic, OncePerActivePointAndOnceWhenUniform) {
  test::PluginCounters counters("testclassic.so");
  ASSERT_TRUE(counters.ok());
  const int calls0 = counters["classic_calls"];
  const int inits0 = counters["classic_inits"];
  // Found Aqsis style: no plugin directive, the search path is scanned.
  Resolved f = Get("sqr", {Type(ValueType::Float)}, {});
  ASSERT_TRUE(f.function);
  EXPECT_EQ(f.iface, Interface::Classic);
  EXPECT_EQ(f.prototype->name, "sqr_f");
  EXPECT_EQ(counters["classic_inits"], inits0 + 1);
  std::vector<float> r(8, kUntouched), a = {1, 2, 3, 4, 5, 6, 7, 8};
  ASSERT_TRUE(host.Call(f, {8, kMask.data()},
                        std::vector<GridArg>{Arg(ValueType::Float, r.data(), true, true),
                                             Arg(ValueType::Float, a.data(), true)}));
  EXPECT_EQ(r, (std::vector<float>{1, kUntouched, 9, kUntouched, 25, kUntouched, 49, kUntouched}));
  EXPECT_EQ(counters["classic_calls"], calls0 + 4);

  // Every argument uniform: one call, result broadcast to the active points.
  float u = 3;
  std::fill(r.begin(), r.end(), kUntouched);
  ASSERT_TRUE(host.Call(f, {8, kMask.data()},
                        std::vector<GridArg>{Arg(ValueType::Float, r.data(), true, true),
                                             Arg(ValueType::Float, &u, false)}));
  EXPECT_EQ(r, (std::vector<float>{9, kUntouched, 9, kUntouched, 9, kUntouched, 9, kUntouched}));
  EXPECT_EQ(counters["classic_calls"], calls0 + 5);

  // Overload on the point entry of the same table.
  Resolved fp = Get("sqr", {Type(ValueType::Point)}, {});
  EXPECT_EQ(fp.prototype->name, "sqr_p");
  std::vector<float> pt = {1, 2, 3, 4, 5, 6}, pr(6, 0);
  ASSERT_TRUE(host.Call(fp, {2, nullptr},
                        std::vector<GridArg>{Arg(ValueType::Point, pr.data(), true, true),
                                             Arg(ValueType::Point, pt.data(), true)}));
  EXPECT_EQ(pr, (std::vector<float>{1, 4, 9, 16, 25, 36}));
}

TEST_F(Classic, OutputArgumentsAreCopiedBack) {
  Plugin* p = Load("testclassic");
  Resolved f = Get("addto", {Type(ValueType::Float, true, 0, true), Type(ValueType::Float)}, {p});
  EXPECT_EQ(f.prototype->result.type, ValueType::Void);
  std::vector<float> acc = {1, 1, 1, 1}, a = {1, 2, 3, 4};
  ASSERT_TRUE(host.Call(f, {4, kMask.data()},
                        std::vector<GridArg>{Arg(ValueType::Void, nullptr, true),
                                             Arg(ValueType::Float, acc.data(), true, true),
                                             Arg(ValueType::Float, a.data(), true)}));
  EXPECT_EQ(acc, (std::vector<float>{2, 1, 4, 1}));
}

TEST_F(Classic, StringsBothConventions) {
  test::PluginCounters counters("testclassic.so");
  const int noarg0 = counters["noarg_inits"];
  Plugin* p = Load("testclassic");
  Resolved fj = Get("joinstr", {Type(ValueType::String), Type(ValueType::String, false)}, {p});
  const char* a[2] = {"left", "up"};
  const char* b = "right";
  const char* out[2] = {nullptr, nullptr};
  ASSERT_TRUE(host.Call(fj, {2, nullptr},
                        std::vector<GridArg>{Arg(ValueType::String, out, true, true),
                                             Arg(ValueType::String, a, true),
                                             Arg(ValueType::String, &b, false)}));
  EXPECT_STREQ(out[0], "left+right");
  EXPECT_STREQ(out[1], "up+right");

  Resolved ft = Get("tag", {Type(ValueType::String)}, {p});
  EXPECT_EQ(counters["noarg_inits"], noarg0 + 1);  // 3Delight-style init without arguments
  ASSERT_TRUE(host.Call(ft, {2, nullptr},
                        std::vector<GridArg>{Arg(ValueType::String, out, true, true),
                                             Arg(ValueType::String, a, true)}));
  EXPECT_STREQ(out[0], "<left:1>");
  EXPECT_STREQ(out[1], "<up:1>");  // copied per point, not aliasing the plugin's buffer
}

TEST_F(Classic, MatrixValues) {
  Plugin* p = Load("testclassic");
  Resolved f = Get("transpose", {Type(ValueType::Matrix, false)}, {p});
  std::array<float, 16> m, r{};
  for (int k = 0; k < 16; ++k) m[k] = float(k);
  ASSERT_TRUE(host.Call(f, {1, nullptr},
                        std::vector<GridArg>{Arg(ValueType::Matrix, r.data(), false, true),
                                             Arg(ValueType::Matrix, m.data(), false)}));
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_EQ(r[4 * i + j], float(4 * j + i));
}

}  // namespace
}  // namespace shl::shadeop

namespace shl::shadeop {
namespace {

// A file named like a plugin that is not a shared object, next to a good one.
TEST(HostBadFiles, UnloadableFilesAreReportedNotFatal) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("shl_host_bad_" + std::to_string(getpid()));
  fs::create_directories(dir);
  { std::ofstream(dir / "broken.so") << "this is not an ELF file"; }
  fs::copy_file(fs::path(PluginDir()) / "testclassic.so", dir / "testclassic.so",
                fs::copy_options::overwrite_existing);
  test::RecordingHandler handler;
  ScopedErrorHandler scoped(&handler);
  PluginHost host({dir.string()});
  Expected<Plugin*> p = host.LoadPlugin("broken", {"s.sl", 2, 8});
  ASSERT_FALSE(p);
  EXPECT_EQ(p.message().rfind("s.sl:2:8: " + (dir / "broken.so").string() + ": cannot load plugin: ", 0), 0u)
      << p.message();
  EXPECT_EQ(p.message().find((dir / "broken.so").string(), 12), std::string::npos) << "path repeated";
  // The scan warns about broken.so and still finds the classic table.
  Expected<Resolved> r = host.Resolve("sqr", std::vector<ArgType>{Type(ValueType::Float)}, {});
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->prototype->name, "sqr_f");
  bool warned = false;
  for (const std::string& m : handler.messages) warned |= m.find("broken.so: cannot load plugin") != std::string::npos;
  EXPECT_TRUE(warned);
  Expected<Resolved> none = host.Resolve("nosuch", std::vector<ArgType>{}, {}, {"s.sl", 5, 3});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.message(),
            "s.sl:5:3: no shadeop named 'nosuch' in the loaded plugins or on the shader search path");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shl::shadeop
