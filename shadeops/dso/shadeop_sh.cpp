// shadeop_sh: the SH shadeops of thesis appendix C.4 and a few more, through
// the iterator plugin API (RslPublicFunctions). The classic-table variants
// are in shadeop_sh_classic.cpp; the arithmetic in shcore.cpp.
//
//   float shadeop_SH(float l, float m, float theta, float phi)   Y_l^m(theta, phi)
//   float shOcclusion(float[] coeffs, vector L)                   sum c_i Y_i(L)
//   uniform matrix getWorld2Eye(uniform string ptcfile)          the bake camera
//   float shEval(float[] coeffs, vector dir)                     = shOcclusion
//   float shEval(float l, float m, vector dir)                   Y_l^m(dir)
//   void  shEval(vector dir, output float[] Y)                   all Y_i(dir)
//   void  shProject(output float[] c, vector dir, float value, float weight)
//   void  shProject(output float[] c, vector dir, float weight)  value 1
//   void  shRotate(output float[] c, matrix m)                   space change
//   float shIrradiance(float[] lighting, normal n)               E(n)
#include <string>

#include "RslPlugin.h"
#include "shadeops/dso/shcore.h"
#include "util/error.h"

namespace {
using namespace shl::dso;

// Routes diagnostics of the libraries linked into this DSO (the point cloud
// reader) to the renderer's message interface of the current call.
thread_local RixMessages* tMessages = nullptr;
class ForwardingHandler final : public shl::ErrorHandler {
 public:
  void Report(const shl::Diagnostic& d) override {
    if (tMessages)
      tMessages->Warning("%s", d.ToString().c_str());
    else
      std::fprintf(stderr, "shadeop_sh: %s\n", d.ToString().c_str());
  }
};
ForwardingHandler gForwarding;
struct InstallHandler {
  InstallHandler() { shl::SetErrorHandler(&gForwarding); }
} gInstall;

RixMessages* Messages(RslContext* ctx) {
  return static_cast<RixMessages*>(ctx->GetRixInterface(k_RixMessages));
}

// Every entry catches: nothing may unwind into the renderer.
template <typename Body>
int Guarded(RslContext* ctx, const char* name, Body body) {
  RixMessages* msg = Messages(ctx);
  tMessages = msg;
  int rc = 0;
  try {
    rc = body();
  } catch (const std::exception& e) {
    if (msg) msg->Error("%s: %s", name, e.what());
    rc = 1;
  } catch (...) {
    if (msg) msg->Error("%s: unexpected exception", name);
    rc = 1;
  }
  tMessages = nullptr;
  return rc;
}

int ShadeopSH(RslContext* ctx, int argc, const RslArg** argv) {
  return Guarded(ctx, "shadeop_SH", [&] {
    RslFloatIter result(argv[0]), l(argv[1]), m(argv[2]), theta(argv[3]), phi(argv[4]);
    for (int g = 0, n = argv[0]->NumValues(); g < n; ++g, ++result, ++l, ++m, ++theta, ++phi)
      *result = BasisLm(*l, *m, *theta, *phi);
    return 0;
  });
}

int ShOcclusion(RslContext* ctx, int argc, const RslArg** argv) {
  return Guarded(ctx, "shOcclusion", [&] {
    RslFloatIter result(argv[0]);
    RslFloatArrayIter coeffs(argv[1]);
    RslVectorIter light(argv[2]);
    const int len = coeffs.GetLength();
    for (int g = 0, n = argv[0]->NumValues(); g < n; ++g, ++result, ++coeffs, ++light)
      *result = Reconstruct(*coeffs, len, *light);
    return 0;
  });
}

int GetWorld2Eye(RslContext* ctx, int argc, const RslArg** argv) {
  return Guarded(ctx, "getWorld2Eye", [&] {
    RslMatrixIter result(argv[0]);
    RslStringIter name(argv[1]);
    for (int g = 0, n = argv[0]->NumValues(); g < n; ++g, ++result, ++name) {
      std::string error;
      if (!World2Eye(*name, &(*result)[0][0], &error) && !error.empty() && tMessages)
        tMessages->Warning("%s", error.c_str());
    }
    return 0;
  });
}

int ShEvalLmDir(RslContext* ctx, int argc, const RslArg** argv) {
  return Guarded(ctx, "shEval", [&] {
    RslFloatIter result(argv[0]), l(argv[1]), m(argv[2]);
    RslVectorIter dir(argv[3]);
    for (int g = 0, n = argv[0]->NumValues(); g < n; ++g, ++result, ++l, ++m, ++dir)
      *result = BasisLmDir(*l, *m, *dir);
    return 0;
  });
}

int ShEvalBasis(RslContext* ctx, int argc, const RslArg** argv) {
  return Guarded(ctx, "shEval", [&] {
    RslVectorIter dir(argv[1]);
    RslFloatArrayIter out(argv[2]);
    const int len = out.GetLength();
    for (int g = 0, n = argv[0]->NumValues(); g < n; ++g, ++dir, ++out) EvalBasis(*dir, *out, len);
    return 0;
  });
}

int ShProject(RslContext* ctx, int argc, const RslArg** argv) {
  return Guarded(ctx, "shProject", [&] {
    // Raw access (GetData and the run flags) rather than five iterators:
    // shBake.sl calls this once per gather sample over the whole grid.
    float *c, *dir, *value, *weight;
    int cs, ds, vs = 0, ws;
    const bool hasValue = argc == 5;
    float one = 1.0f;
    argv[1]->GetData(&c, &cs);
    argv[2]->GetData(&dir, &ds);
    if (hasValue) argv[3]->GetData(&value, &vs);
    else value = &one;
    argv[hasValue ? 4 : 3]->GetData(&weight, &ws);
    const int len = argv[1]->GetArrayLength();
    unsigned int n = 0;
    const unsigned int* active = ctx->GetRunFlags(&n);
    // The active points in batches of kBatch for ProjectBatch. A uniform
    // array (stride 0) takes every point's sample, as the iterators did.
    constexpr int kBatch = 64;
    float* to[kBatch];
    float x[kBatch], y[kBatch], z[kBatch], w[kBatch];
    int m = 0;
    const bool anyVarying = argv[0]->IsVarying();
    // Every point is written to slot m and counted only when active: no
    // branch on the run flags, which a gather body's else-branch makes
    // random (shBake.sl's unoccluded rays).
    for (unsigned int p = 0; p < (anyVarying ? n : 1u); ++p) {
      const float* d = dir + size_t(p) * size_t(ds);
      to[m] = c + size_t(p) * size_t(cs), x[m] = d[0], y[m] = d[1], z[m] = d[2];
      w[m] = value[size_t(p) * size_t(vs)] * weight[size_t(p) * size_t(ws)];
      m += !anyVarying || active[p] ? 1 : 0;
      if (m == kBatch) ProjectBatch(len, m, to, x, y, z, w), m = 0;
    }
    if (m > 0) ProjectBatch(len, m, to, x, y, z, w);
    return 0;
  });
}

int ShRotate(RslContext* ctx, int argc, const RslArg** argv) {
  return Guarded(ctx, "shRotate", [&] {
    RslFloatArrayIter c(argv[1]);
    RslMatrixIter m(argv[2]);
    const int len = c.GetLength();
    bool warned = false;
    for (int g = 0, n = argv[0]->NumValues(); g < n; ++g, ++c, ++m)
      if (!RotateInPlace(*c, len, &(*m)[0][0]) && !warned && tMessages) {
        tMessages->Warning("shRotate: the matrix has no rotation part; coefficients left unchanged");
        warned = true;
      }
    return 0;
  });
}

int ShIrradiance(RslContext* ctx, int argc, const RslArg** argv) {
  return Guarded(ctx, "shIrradiance", [&] {
    RslFloatIter result(argv[0]);
    RslFloatArrayIter lighting(argv[1]);
    RslNormalIter nrm(argv[2]);
    const int len = lighting.GetLength();
    for (int g = 0, n = argv[0]->NumValues(); g < n; ++g, ++result, ++lighting, ++nrm)
      *result = Irradiance(*lighting, len, *nrm);
    return 0;
  });
}

// void functions: argv[0] is a dummy whose NumValues() is the number of
// points to process.
RslFunction gFunctions[] = {
    {"float shadeop_SH(float, float, float, float)", ShadeopSH, nullptr, nullptr},
    {"float shOcclusion(float[], vector)", ShOcclusion, nullptr, nullptr},
    {"uniform matrix getWorld2Eye(uniform string)", GetWorld2Eye, nullptr, nullptr},
    {"float shEval(float[], vector)", ShOcclusion, nullptr, nullptr},
    {"float shEval(float, float, vector)", ShEvalLmDir, nullptr, nullptr},
    {"void shEval(vector, output float[])", ShEvalBasis, nullptr, nullptr},
    {"void shProject(output float[], vector, float, float)", ShProject, nullptr, nullptr},
    {"void shProject(output float[], vector, float)", ShProject, nullptr, nullptr},
    {"void shRotate(output float[], matrix)", ShRotate, nullptr, nullptr},
    {"float shIrradiance(float[], normal)", ShIrradiance, nullptr, nullptr},
    {nullptr, nullptr, nullptr, nullptr}};

}  // namespace

RSLEXPORT RslFunctionTable RslPublicFunctions(gFunctions);

// shlight's extension (shadeops/host/shadeophost.h, Resolved::accumulates):
// shProject only adds a term of its direction and weights to each point's
// coefficients, so the VM may project many gather samples in one call.
extern "C" RSLEXPORT const char* const shlAccumulatingShadeops[] = {
    "void shProject(output float[], vector, float, float)", "void shProject(output float[], vector, float)", nullptr};
