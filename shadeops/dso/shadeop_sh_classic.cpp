// shadeop_sh through the classic DSO table, for renderers that implement
// only that interface (they dlopen the plugin and look up <name>_shadeops).
// Only functions without array arguments can be expressed here.
//
//   float shadeop_SH(float l, float m, float theta, float phi)
//   matrix getWorld2Eye(string ptcfile)
//   float shEval(float l, float m, vector dir)
#include <cstdio>
#include <string>

#include "shadeop.h"
#include "shadeops/dso/shcore.h"

using namespace shl::dso;

SHADEOP_TABLE(shadeop_SH) = {{"float shadeop_SH_f (float, float, float, float)", "", ""},
                             {"", "", ""}};
SHADEOP_TABLE(getWorld2Eye) = {{"matrix getWorld2Eye_s (string)", "", ""}, {"", "", ""}};
SHADEOP_TABLE(shEval) = {{"float shEval_ffv (float, float, vector)", "", ""}, {"", "", ""}};

// The arithmetic does not throw; the try blocks keep that true across the C
// boundary should it ever change.
SHADEOP(shadeop_SH_f) {
  try {
    float* f[5];
    for (int i = 0; i < 5; ++i) f[i] = static_cast<float*>(argv[i]);
    *f[0] = BasisLm(*f[1], *f[2], *f[3], *f[4]);
    return 0;
  } catch (...) {
    return 1;
  }
}

SHADEOP(getWorld2Eye_s) {
  try {
    auto* result = static_cast<float*>(argv[0]);
    auto* name = static_cast<STRING_DESC*>(argv[1]);
    std::string error;
    if (!World2Eye(name->s, result, &error) && !error.empty())
      std::fprintf(stderr, "shadeop_sh: %s\n", error.c_str());
    return 0;
  } catch (...) {
    return 1;
  }
}

SHADEOP(shEval_ffv) {
  try {
    auto* result = static_cast<float*>(argv[0]);
    *result = BasisLmDir(*static_cast<float*>(argv[1]), *static_cast<float*>(argv[2]),
                         static_cast<float*>(argv[3]));
    return 0;
  } catch (...) {
    return 1;
  }
}
