// Test plugin for compile-time prototypes, written against the public plugin
// headers only (RslPlugin.h, shadeop.h): scalar outputs, string results,
// a colour result, and two badly behaved functions that write into their
// (non-output) arguments.
#include <cstdio>
#include <string>

#include "RslPlugin.h"
#include "shadeop.h"

extern "C" {

// void split(color c, output float r, output float g)
RSLEXPORT int split(RslContext*, int, const RslArg** argv) {
  RslColorIter c(argv[1]);
  RslFloatIter r(argv[2]), g(argv[3]);
  for (int i = 0, n = argv[2]->NumValues(); i < n; ++i, ++c, ++r, ++g) *r = (*c)[0], *g = (*c)[1];
  return 0;
}

// color tint(float x) = (x, 2x, 3x)
RSLEXPORT int tint(RslContext*, int, const RslArg** argv) {
  RslColorIter r(argv[0]);
  RslFloatIter x(argv[1]);
  for (int i = 0, n = argv[0]->NumValues(); i < n; ++i, ++r, ++x)
    (*r)[0] = *x, (*r)[1] = 2 * *x, (*r)[2] = 3 * *x;
  return 0;
}

// string greet(string who) = "hello " + who (thread-owned storage)
RSLEXPORT int greet(RslContext* ctx, int, const RslArg** argv) {
  auto* buf = static_cast<std::string*>(ctx->GetThreadData());
  if (!buf) {
    buf = new std::string;
    ctx->SetThreadData(buf, [](RixContext*, void* d) { delete static_cast<std::string*>(d); });
  }
  RslStringIter r(argv[0]), s(argv[1]);
  *buf = std::string("hello ") + *s;
  *r = const_cast<char*>(buf->c_str());
  return 0;
}

// float clobber(float x): returns x + 1 and (wrongly) overwrites x with 99.
RSLEXPORT int clobber(RslContext*, int, const RslArg** argv) {
  RslFloatIter r(argv[0]), x(argv[1]);
  for (int i = 0, n = argv[0]->NumValues(); i < n; ++i, ++r, ++x) {
    *r = *x + 1;
    *x = 99;
  }
  return 0;
}

// Renderer services from rx.h, answered by the VM for the calling shader:
// float rxnoise(point) = RxNoise 3 -> 1; float rxattr(string) = a float
// attribute (-1 if unknown); point rxshader(point) = shader -> current.
RSLEXPORT int rxnoise(RslContext*, int, const RslArg** argv) {
  RslFloatIter r(argv[0]);
  RslPointIter p(argv[1]);
  for (int i = 0, n = argv[0]->NumValues(); i < n; ++i, ++r, ++p)
    if (RxNoise(3, *p, 1, &*r) != 0) return 1;
  return 0;
}
RSLEXPORT int rxattr(RslContext*, int, const RslArg** argv) {
  RslFloatIter r(argv[0]);
  RslStringIter s(argv[1]);
  float v[4];
  RxInfoType_t type;
  RtInt count = 0;
  *r = RxAttribute(*s, v, sizeof v, &type, &count) == 0 && type == RxInfoFloat && count == 1 ? v[0] : -1.f;
  return 0;
}
RSLEXPORT int rxshader(RslContext*, int, const RslArg** argv) {
  RslPointIter r(argv[0]), p(argv[1]);
  for (int i = 0, n = argv[0]->NumValues(); i < n; ++i, ++r, ++p) {
    RtPoint q = {(*p)[0], (*p)[1], (*p)[2]};
    if (RxTransformPoints(const_cast<char*>("shader"), const_cast<char*>("current"), 1, &q, 0) != 0) return 2;
    (*r)[0] = q[0], (*r)[1] = q[1], (*r)[2] = q[2];
  }
  return 0;
}

static RslFunction functions[] = {
    {"float rxnoise(point)", rxnoise, NULL, NULL},
    {"uniform float rxattr(uniform string)", rxattr, NULL, NULL},
    {"point rxshader(point)", rxshader, NULL, NULL},
    {"void split(color, output float, output float)", split, NULL, NULL},
    {"color tint(float)", tint, NULL, NULL},
    {"string greet(string)", greet, NULL, NULL},
    {"float clobber(float)", clobber, NULL, NULL},
    NULL};
RSLEXPORT RslFunctionTable RslPublicFunctions(functions);

// Classic table: float clobberc(float) overwrites its argument too.
SHADEOP_TABLE(clobberc) = {{"float clobberc_f (float)", "", ""}, {"", "", ""}};
SHADEOP(clobberc_f) {
  float* x = (float*)argv[1];
  *(float*)argv[0] = *x + 2;
  *x = 77;
  return 0;
}
}
