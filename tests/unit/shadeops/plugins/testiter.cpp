// An iterator-API test plugin, written against RslPlugin.h only.
#include <cstring>
#include <stdexcept>
#include <string>

#include "RslPlugin.h"

extern "C" {
RSLEXPORT int iter_inits = 0;
RSLEXPORT int iter_cleanups = 0;
RSLEXPORT int table_inits = 0;
RSLEXPORT int table_cleanups = 0;
RSLEXPORT int scale_calls = 0;

static void ScaleInit(RixContext*) { ++iter_inits; }
static void ScaleCleanup(RixContext*) { ++iter_cleanups; }
static void TableInit(RixContext*) { ++table_inits; }
static void TableCleanup(RixContext*) { ++table_cleanups; }

// float scale(float a, uniform float b) = a * b
RSLEXPORT int scale(RslContext*, int argc, const RslArg** argv) {
  ++scale_calls;
  if (argc != 3 || argv[2]->IsVarying()) return 7;
  RslFloatIter r(argv[0]), a(argv[1]), b(argv[2]);
  int n = argv[0]->NumValues();
  for (int i = 0; i < n; ++i, ++r, ++a, ++b) *r = *a * *b;
  return 0;
}

// float sum(float[]): the sum of the elements
RSLEXPORT int sum(RslContext*, int, const RslArg** argv) {
  RslFloatIter r(argv[0]);
  RslFloatArrayIter a(argv[1]);
  int n = argv[0]->NumValues();
  for (int i = 0; i < n; ++i, ++r, ++a) {
    float s = 0;
    for (int k = 0; k < a.GetLength(); ++k) s += (*a)[k];
    *r = s;
  }
  return 0;
}

// void accumulate(output float acc[], vector v): acc[k] += v[k] for k < 3
RSLEXPORT int accumulate(RslContext*, int, const RslArg** argv) {
  RslFloatArrayIter acc(argv[1]);
  RslVectorIter v(argv[2]);
  int n = argv[0]->NumValues();
  for (int i = 0; i < n; ++i, ++acc, ++v)
    for (int k = 0; k < 3 && k < acc.GetLength(); ++k) acc[k] += (*v)[k];
  return 0;
}

// Overloads of twice(): float, color and point.
RSLEXPORT int twiceF(RslContext*, int, const RslArg** argv) {
  RslFloatIter r(argv[0]), a(argv[1]);
  for (int i = 0, n = argv[0]->NumValues(); i < n; ++i, ++r, ++a) *r = 2 * *a;
  return 0;
}
RSLEXPORT int twiceC(RslContext*, int, const RslArg** argv) {
  RslColorIter r(argv[0]), a(argv[1]);
  for (int i = 0, n = argv[0]->NumValues(); i < n; ++i, ++r, ++a)
    for (int c = 0; c < 3; ++c) (*r)[c] = 2 * (*a)[c] + 100;  // tells the overloads apart
  return 0;
}
RSLEXPORT int twiceP(RslContext*, int, const RslArg** argv) {
  RslPointIter r(argv[0]), a(argv[1]);
  for (int i = 0, n = argv[0]->NumValues(); i < n; ++i, ++r, ++a)
    for (int c = 0; c < 3; ++c) (*r)[c] = 2 * (*a)[c];
  return 0;
}

// float len(string): strlen; string upper(string) writes plugin-owned strings
RSLEXPORT int len(RslContext*, int, const RslArg** argv) {
  RslFloatIter r(argv[0]);
  RslStringIter s(argv[1]);
  for (int i = 0, n = argv[0]->NumValues(); i < n; ++i, ++r, ++s) *r = float(std::strlen(*s));
  return 0;
}
RSLEXPORT int upper(RslContext* ctx, int, const RslArg** argv) {
  // One buffer per thread, valid until this thread's next call.
  auto* buf = static_cast<std::string*>(ctx->GetThreadData());
  if (!buf) {
    buf = new std::string;
    ctx->SetThreadData(buf, [](RixContext*, void* d) { delete static_cast<std::string*>(d); });
  }
  RslStringIter r(argv[0]), s(argv[1]);
  *buf = *s;
  for (char& c : *buf) c = char(c >= 'a' && c <= 'z' ? c - 32 : c);
  *r = const_cast<char*>(buf->c_str());
  return 0;
}

// uniform matrix ident(uniform string): identity scaled by the string length
RSLEXPORT int ident(RslContext*, int, const RslArg** argv) {
  RslMatrixIter r(argv[0]);
  RslStringIter s(argv[1]);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) (*r)[i][j] = i == j ? float(std::strlen(*s)) : 0.0f;
  return 0;
}

// float rawsum(float): raw GetData access with the run flags; each result
// is the sum of the argument over all active points.
RSLEXPORT int rawsum(RslContext* ctx, int, const RslArg** argv) {
  float *r, *a;
  int rs, as;
  argv[0]->GetData(&r, &rs);
  argv[1]->GetData(&a, &as);
  unsigned int n = 0;
  const unsigned int* flags = ctx->GetRunFlags(&n);
  float total = 0;
  for (unsigned int i = 0; i < n; ++i)
    if (flags[i]) total += a[i * as];
  for (unsigned int i = 0; i < n; ++i)
    if (flags[i]) r[i * rs] = total;
  return 0;
}

RSLEXPORT int fails(RslContext* ctx, int, const RslArg**) {
  auto* msg = static_cast<RixMessages*>(ctx->GetRixInterface(k_RixMessages));
  if (msg) msg->Warning("about to fail with %d", 3);
  return 3;
}
RSLEXPORT int throws(RslContext*, int, const RslArg**) { throw std::runtime_error("boom"); }

static RslFunction functions[] = {
    {"float scale(float, uniform float)", scale, ScaleInit, ScaleCleanup},
    {"float sum(float[])", sum, NULL, NULL},
    {"void accumulate(output float[], vector)", accumulate, NULL, NULL},
    {"float twice(float)", twiceF, NULL, NULL},
    {"color twice(color)", twiceC, NULL, NULL},
    {"point twice(point)", twiceP, NULL, NULL},
    {"float len(string)", len, NULL, NULL},
    {"string upper(string)", upper, NULL, NULL},
    {"uniform matrix ident(uniform string)", ident, NULL, NULL, NULL, NULL},
    {"float rawsum(float)", rawsum, NULL, NULL},
    {"float rawsumv(varying float)", rawsum, NULL, NULL},  // host broadcasts uniform args
    {"float fails(float)", fails, NULL, NULL},
    {"float throws(float)", throws, NULL, NULL},
    {"float broken(float", scale, NULL, NULL},  // bad prototype: skipped with a warning
    NULL};
RSLEXPORT RslFunctionTable RslPublicFunctions(functions, TableInit, TableCleanup);
}
