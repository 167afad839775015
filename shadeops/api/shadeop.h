/* shadeop.h: the classic DSO shadeop table interface.
 *
 * A plugin written against this header exports, for each shading-language
 * function name <slname>, a table `<slname>_shadeops` of
 * {prototype, init-symbol, cleanup-symbol} entries ending with {"", "", ""}:
 *
 *   SHADEOP_TABLE(sqr) = { {"float sqr_f (float)", "sqr_init", "sqr_cleanup"},
 *                          {"", "", ""} };
 *   SHADEOP_INIT(sqr_init) { return NULL; }
 *   SHADEOP(sqr_f) { float* r = (float*)argv[0]; float* x = (float*)argv[1];
 *                    *r = *x * *x; return 0; }
 *   SHADEOP_CLEANUP(sqr_cleanup) {}
 *
 * argv[0] is the result, argv[1..argc-1] the arguments: float -> float*,
 * point/vector/normal/color -> float[3], matrix -> float[16], string ->
 * STRING_DESC*. The renderer (shadeops/host) calls the function once per
 * active shading point and copies the result and every argument back, so
 * arguments may be used as outputs. To return a string, point `s` at storage
 * that outlives the call or write at most `buflen` bytes into `s`.
 *
 * Everything here has C linkage and default visibility, so the same source
 * builds as C or C++ and the symbols are found by dlsym.
 */
#ifndef SHL_SHADEOP_H
#define SHL_SHADEOP_H

#ifdef __cplusplus
#define SHADEOP_EXTERN_C extern "C"
#else
#define SHADEOP_EXTERN_C
#endif
#if defined(_WIN32)
#define SHADEOP_EXPORT __declspec(dllexport)
#else
#define SHADEOP_EXPORT __attribute__((visibility("default")))
#endif
/* Older plugin sources spell the linkage EXPORT. */
#ifndef EXPORT
#define EXPORT SHADEOP_EXTERN_C SHADEOP_EXPORT
#endif

/* One table entry. const so string literals initialise it in C++ too. */
typedef struct _shadeopspec {
  const char* definition; /* "float name (float, point)" */
  const char* init;       /* name of the SHADEOP_INIT function, or "" */
  const char* shutdown;   /* name of the SHADEOP_CLEANUP function, or "" */
} SHADEOP_SPEC;

/* A string argument or result. Renderers disagree on the spelling of the
 * buffer length (Pixar: buflen, Aqsis: bufflen; 3Delight code uses only s),
 * so both spellings name the same int through an anonymous union. The
 * padding keeps the size of Pixar's descriptor. */
typedef struct {
  char* s;
  union {
    int buflen;
    int bufflen;
  };
  char reserved[16];
} STRING_DESC;

#define SHADEOP_LINKAGE SHADEOP_EXTERN_C SHADEOP_EXPORT
/* In C++ the table is first declared with C linkage and then defined, so the
 * initialiser that follows the macro does not meet an extern "C" declarator. */
#ifdef __cplusplus
#define SHADEOP_TABLE(name)                          \
  SHADEOP_LINKAGE SHADEOP_SPEC name##_shadeops[];    \
  SHADEOP_EXPORT SHADEOP_SPEC name##_shadeops[]
#else
#define SHADEOP_TABLE(name) SHADEOP_EXPORT SHADEOP_SPEC name##_shadeops[]
#endif
#define SHADEOP(method) SHADEOP_LINKAGE int method(void* initdata, int argc, void** argv)
/* 3Delight-style code declares its init function without parameters; the
 * host always passes (ctx, texturectx), which such a function ignores. */
#define SHADEOP_INIT(initfunc) SHADEOP_LINKAGE void* initfunc(int ctx, void* texturectx)
#define SHADEOP_CLEANUP(cleanfunc) SHADEOP_LINKAGE void cleanfunc(void* initdata)
#define SHADEOP_SHUTDOWN(cleanfunc) SHADEOP_CLEANUP(cleanfunc)

#endif /* SHL_SHADEOP_H */
