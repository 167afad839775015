// Helpers for the service tests (texturing, bake3d, shader library): a
// scratch directory, a grid runner and a diagnostic recorder.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"
#include "util/error.h"

namespace shl::sl::testing {

// A fresh directory per test, removed afterwards.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& suffix = "") {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("shl_sl_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name() + suffix);
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

struct Recorder : ErrorHandler {
  std::vector<std::string> messages;
  void Report(const Diagnostic& d) override { messages.push_back(d.message); }
};

// A u x v grid of shading points with given s, t, P, N per point.
struct Grid {
  int u = 1, v = 1;
  bool topology = true;  // false: scattered points (no derivatives)
  std::vector<float> s, t, P, N;
  int n() const { return u * v; }
};

// Compiles src, binds the grid and string parameters, runs; the shader is
// returned for reading outputs (nullptr on failure, with *error set).
inline std::unique_ptr<Shader> RunOnGrid(const std::string& src, const Grid& g,
                                         const std::vector<std::pair<std::string, std::string>>& strings,
                                         std::string* error = nullptr, ShadingHost* host = nullptr) {
  auto p = CompileShader("t.sl", src);
  if (!p) {
    if (error) *error = p.message();
    else ADD_FAILURE() << p.message();
    return nullptr;
  }
  auto sh = std::make_unique<Shader>(std::make_shared<Program>(*p));
  if (g.topology) sh->SetGrid(g.n(), g.u, g.v);
  else sh->SetGrid(g.n());
  if (host) sh->SetHost(host);
  if (!g.s.empty()) {
    EXPECT_TRUE(sh->SetGlobal("s", g.s.data()).ok());
  }
  if (!g.t.empty()) {
    EXPECT_TRUE(sh->SetGlobal("t", g.t.data()).ok());
  }
  if (!g.P.empty()) {
    EXPECT_TRUE(sh->SetGlobal("P", g.P.data()).ok());
  }
  if (!g.N.empty()) {
    EXPECT_TRUE(sh->SetGlobal("N", g.N.data()).ok());
  }
  for (const auto& [name, value] : strings) EXPECT_TRUE(sh->SetParameter(name, value).ok()) << name;
  Status s = sh->Run();
  if (!s.ok()) {
    if (error) *error = s.message();
    else ADD_FAILURE() << s.message();
    return nullptr;
  }
  return sh;
}

// A u x v grid over [s0, s1] x [t0, t1] (s along u), P = (s, t, z), N = +z.
inline Grid StGrid(int u, int v, float s0, float s1, float t0, float t1, float z = 0) {
  Grid g;
  g.u = u, g.v = v;
  for (int j = 0; j < v; ++j)
    for (int i = 0; i < u; ++i) {
      float s = s0 + (s1 - s0) * (u > 1 ? float(i) / float(u - 1) : 0.f);
      float t = t0 + (t1 - t0) * (v > 1 ? float(j) / float(v - 1) : 0.f);
      g.s.push_back(s);
      g.t.push_back(t);
      g.P.insert(g.P.end(), {s, t, z});
      g.N.insert(g.N.end(), {0, 0, 1});
    }
  return g;
}

}  // namespace shl::sl::testing
