/* A classic-table test plugin, written in C against shadeop.h only. */
#include <stdio.h>
#include <string.h>

#include "shadeop.h"

/* Counters the test reads through dlsym. */
SHADEOP_LINKAGE int classic_calls = 0;
SHADEOP_LINKAGE int classic_inits = 0;
SHADEOP_LINKAGE int classic_cleanups = 0;
SHADEOP_LINKAGE int noarg_inits = 0;

static float scale = 1.0f;

SHADEOP_TABLE(sqr) = {
    {"float sqr_f (float)", "sqr_init", "sqr_cleanup"},
    {"point sqr_p (point)", "", ""},
    {"", "", ""},
};

SHADEOP_INIT(sqr_init) {
  ++classic_inits;
  return &scale;
}
SHADEOP_CLEANUP(sqr_cleanup) {
  if (initdata == &scale) ++classic_cleanups;
}

SHADEOP(sqr_f) {
  float* r = (float*)argv[0];
  float x = *(float*)argv[1];
  ++classic_calls;
  *r = *(float*)initdata * x * x;
  return 0;
}

SHADEOP(sqr_p) {
  float* r = (float*)argv[0];
  float* x = (float*)argv[1];
  for (int i = 0; i < 3; ++i) r[i] = x[i] * x[i];
  return 0;
}

/* Output argument: the first argument accumulates the second. */
SHADEOP_TABLE(addto) = {{"void addto_f (float, float)", "", ""}, {"", "", ""}};
SHADEOP(addto_f) {
  *(float*)argv[1] += *(float*)argv[2];
  return 0;
}

/* Strings: written in place Pixar style (buflen) ... */
SHADEOP_TABLE(joinstr) = {{"string joinstr_s (string, string)", "", ""}, {"", "", ""}};
SHADEOP(joinstr_s) {
  STRING_DESC* r = (STRING_DESC*)argv[0];
  STRING_DESC* a = (STRING_DESC*)argv[1];
  STRING_DESC* b = (STRING_DESC*)argv[2];
  snprintf(r->s, (size_t)r->buflen, "%s+%s", a->s, b->s);
  return 0;
}
/* ... and Aqsis style (bufflen), returning a pointer to static storage, with
 * a 3Delight-style init that takes no arguments. */
SHADEOP_TABLE(tag) = {{"string tag_s (string)", "noarg_init", ""}, {"", "", ""}};
SHADEOP_LINKAGE void* noarg_init(void) {
  ++noarg_inits;
  return 0;
}
SHADEOP(tag_s) {
  static char buffer[64];
  STRING_DESC* r = (STRING_DESC*)argv[0];
  STRING_DESC* a = (STRING_DESC*)argv[1];
  snprintf(buffer, sizeof buffer, "<%s:%d>", a->s, a->bufflen > 0);
  r->s = buffer;
  return 0;
}

/* Matrix in, matrix out: the transpose. */
SHADEOP_TABLE(transpose) = {{"matrix transpose_m (matrix)", "", ""}, {"", "", ""}};
SHADEOP(transpose_m) {
  float* r = (float*)argv[0];
  float* m = (float*)argv[1];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r[4 * i + j] = m[4 * j + i];
  return 0;
}
