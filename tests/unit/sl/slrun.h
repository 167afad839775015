// Test helper: compile a shader, run it on n points with s = 0..n-1, read values.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"
#include "util/math.h"

namespace shl::sl {

struct Run {
  std::unique_ptr<Shader> sh;
  int n = 0;
  std::string error;
  float F(const char* name, int i) const {
    int comps = 1;
    bool varying = false;
    const float* v = sh->Value(name, &comps, &varying);
    return v ? v[varying ? size_t(i) * comps : 0] : NAN;
  }
  Vec3 C(const char* name, int i) const {
    int comps = 1;
    bool varying = false;
    const float* v = sh->Value(name, &comps, &varying);
    const float* p = v + (varying ? size_t(i) * comps : 0);
    return {p[0], p[1], p[2]};
  }
};

inline Run Exec(const std::string& src, int n = 8, ShadingHost* host = nullptr, const uint8_t* mask = nullptr) {
  Run r;
  r.n = n;
  auto prog = CompileShader("t.sl", src);
  if (!prog) {
    r.error = prog.message();
    return r;
  }
  r.sh = std::make_unique<Shader>(std::make_shared<Program>(*prog));
  r.sh->SetGrid(n);
  std::vector<float> s(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) s[size_t(i)] = float(i);
  EXPECT_TRUE(r.sh->SetGlobal("s", s.data()).ok());
  if (host) r.sh->SetHost(host);
  Status st = r.sh->Run(mask);
  if (!st.ok()) r.error = st.message();
  return r;
}

}  // namespace shl::sl
