// RslPlugin.h: the iterator-based shadeop plugin interface.
//
// Source-compatible with plugins written for the RslPlugin API of other
// RenderMan renderers. A plugin exports one RslFunctionTable named
// RslPublicFunctions listing its functions; each entry function processes a
// whole grid of shading points per call:
//
//   #include "RslPlugin.h"
//   extern "C" {
//   RSLEXPORT int sqr(RslContext* ctx, int argc, const RslArg** argv) {
//     RslFloatIter r(argv[0]), x(argv[1]);
//     int n = argv[0]->NumValues();
//     for (int i = 0; i < n; ++i, ++r, ++x) *r = *x * *x;
//     return 0;
//   }
//   static RslFunction fns[] = {{"float sqr(float)", sqr, NULL, NULL}, {NULL}};
//   RSLEXPORT RslFunctionTable RslPublicFunctions(fns);
//   }
//
// What the renderer (shadeops/host) guarantees:
// - argv[0] is the result (a dummy of type void for void functions), argv[1..]
//   the arguments in prototype order, with the types the prototype declares.
// - NumValues() is the number of active points for a varying argument and 1
//   for a uniform one. An iterator starts at the first active point and ++
//   moves to the next active point; a uniform argument's iterator never
//   moves. So "for n = argv[0]->NumValues() steps, ++ every iterator" visits
//   exactly the active points, and inactive points are never touched.
// - Raw access: GetData(&data, &stride) gives the first point's value and the
//   distance in floats (strings: in RtString slots) between consecutive grid
//   points (0 when uniform); combine it with RslContext::GetRunFlags.
//   Components of a value (x y z, the 16 matrix floats in row-major order,
//   the elements of an array) are contiguous.
// - Strings written to an output are read by the renderer right after the
//   call; point them at storage that stays valid until the next call.
// - Nothing may throw out of an entry function; a non-zero return is reported
//   as an error at the calling shader's position.
// Everything the iterators need is inline here: no call back into the
// renderer per point.
#ifndef SHL_RSLPLUGIN_H
#define SHL_RSLPLUGIN_H

#include "RixInterfaces.h"
#include "rx.h"

#if defined(_WIN32)
#define RSLEXPORT __declspec(dllexport)
#else
#define RSLEXPORT __attribute__((visibility("default")))
#endif

// Bumped when the layout of RslArg, RslContext or RslFunctionTable changes;
// the host refuses plugins built against another layout.
#define RSL_PLUGIN_VERSION 1
#define RSL_PLUGIN_MAGIC 0x53484c31u /* "SHL1" */

class RslContext;
class RslArg;

typedef int (*RslEntryFunc)(RslContext* context, int argc, const RslArg** argv);
typedef void (*RslVoidFunc)(RixContext* context);
typedef RixCleanupFunc RslCleanupFunc;

// Argument types as the renderer fills them into RslArg::m_type.
enum RslArgType {
  k_RslVoid = 0,
  k_RslFloat,
  k_RslPoint,
  k_RslVector,
  k_RslNormal,
  k_RslColor,
  k_RslMatrix,
  k_RslString
};

// The context of one call: the grid's run flags plus renderer services.
class RslContext : public RixContext {
 public:
  // One flag per grid point, non-zero when the point is active.
  const unsigned int* GetRunFlags(unsigned int* length) const {
    if (length) *length = static_cast<unsigned int>(m_gridSize);
    return m_runFlags;
  }
  virtual const char* GetPluginName() const = 0;
  // Storage shared by all plugins and threads of the renderer.
  virtual RixStorage* GetGlobalStorage() const = 0;
  // Per thread and per plugin.
  virtual void* GetThreadData() const = 0;
  virtual void SetThreadData(void* data, RslCleanupFunc cleanup = 0) = 0;
  // Per thread and per plugin function.
  virtual void* GetLocalData() const = 0;
  virtual void SetLocalData(void* data, RslCleanupFunc cleanup = 0) = 0;

  // Filled by the renderer.
  const unsigned int* m_runFlags = 0;
  int m_gridSize = 0;
  int m_numActive = 0;

 protected:
  ~RslContext() {}
};

// One argument of a call. The fields are filled by the renderer; plugins use
// the methods.
class RslArg {
 public:
  int NumValues() const { return m_varying ? m_context->m_numActive : 1; }
  bool IsFloat() const { return m_type == k_RslFloat; }
  bool IsPoint() const { return m_type == k_RslPoint; }
  bool IsVector() const { return m_type == k_RslVector; }
  bool IsNormal() const { return m_type == k_RslNormal; }
  bool IsColor() const { return m_type == k_RslColor; }
  bool IsMatrix() const { return m_type == k_RslMatrix; }
  bool IsString() const { return m_type == k_RslString; }
  bool IsArray() const { return m_isArray; }
  bool IsVarying() const { return m_varying; }
  bool IsWriteable() const { return m_writeable; }
  // Number of elements of an array argument, 0 for a non-array.
  int GetArrayLength() const { return m_isArray ? m_arrayLength : 0; }
  const RslContext* GetContext() const { return m_context; }
  // First grid point's value and the point-to-point distance in floats.
  void GetData(float** data, int* stride) const {
    *data = static_cast<float*>(m_data);
    *stride = m_varying ? m_byteStride / static_cast<int>(sizeof(float)) : 0;
  }
  void GetData(RtString** data, int* stride) const {
    *data = static_cast<RtString*>(m_data);
    *stride = m_varying ? m_byteStride / static_cast<int>(sizeof(RtString)) : 0;
  }

  // Filled by the renderer.
  const RslContext* m_context = 0;
  void* m_data = 0;       // value at grid point 0 (uniform: the value)
  int m_byteStride = 0;   // bytes from one grid point to the next
  int m_type = k_RslVoid; // RslArgType
  int m_arrayLength = 0;
  bool m_isArray = false;
  bool m_varying = false;
  bool m_writeable = false;
};

// Position shared by the iterators: a byte pointer to grid point 0, the
// byte stride between points (0 for uniform: never moves) and the run flags.
class RslIterBase {
 public:
  bool IsVarying() const { return m_stride != 0; }

 protected:
  RslIterBase(void* data, int stride, const RslContext* context)
      : m_ptr(static_cast<unsigned char*>(data)), m_stride(stride),
        m_flags(context->m_runFlags), m_n(context->m_gridSize) {
    if (m_stride) SkipInactive();
  }
  explicit RslIterBase(const RslArg* arg)
      : RslIterBase(arg->m_data, arg->m_varying ? arg->m_byteStride : 0, arg->m_context) {}
  unsigned char* Current() const { return m_ptr + static_cast<long>(m_i) * m_stride; }
  void Advance() {
    if (m_stride) {
      ++m_i;
      SkipInactive();
    }
  }

 private:
  void SkipInactive() {
    while (m_i < m_n && !m_flags[m_i]) ++m_i;
  }
  unsigned char* m_ptr;
  int m_stride;
  const unsigned int* m_flags;
  int m_n;
  int m_i = 0;
};

// Walks the active points of one argument; *it is the value (T& for
// RtFloat, RtPoint, RtColor, RtMatrix, RtString ...).
template <typename T>
class RslIter : public RslIterBase {
 public:
  explicit RslIter(const RslArg* arg) : RslIterBase(arg) {}
  // A uniform iterator over a value the plugin owns.
  RslIter(const T* data, const RslContext* context)
      : RslIterBase(const_cast<T*>(data), 0, context) {}

  T& operator*() const { return *reinterpret_cast<T*>(Current()); }
  RslIter& operator++() {
    Advance();
    return *this;
  }
  RslIter operator++(int) {
    RslIter old = *this;
    Advance();
    return old;
  }
};

// Walks the active points of an array argument; *it is a pointer to the
// current point's first element, it[k] / (*it)[k] its element k.
template <typename T>
class RslArrayIter : public RslIterBase {
 public:
  explicit RslArrayIter(const RslArg* arg) : RslIterBase(arg), m_length(arg->m_arrayLength) {}
  RslArrayIter(const T* data, int length, const RslContext* context)
      : RslIterBase(const_cast<T*>(data), 0, context), m_length(length) {}

  T* operator*() const { return reinterpret_cast<T*>(Current()); }
  T& operator[](int k) const { return (**this)[k]; }
  int GetLength() const { return m_length; }
  RslArrayIter& operator++() {
    Advance();
    return *this;
  }
  RslArrayIter operator++(int) {
    RslArrayIter old = *this;
    Advance();
    return old;
  }

 private:
  int m_length;
};

typedef RslIter<RtFloat> RslFloatIter;
typedef RslIter<RtPoint> RslPointIter;
typedef RslIter<RtVector> RslVectorIter;
typedef RslIter<RtNormal> RslNormalIter;
typedef RslIter<RtColor> RslColorIter;
typedef RslIter<RtMatrix> RslMatrixIter;
typedef RslIter<RtString> RslStringIter;
typedef RslArrayIter<RtFloat> RslFloatArrayIter;
typedef RslArrayIter<RtPoint> RslPointArrayIter;
typedef RslArrayIter<RtVector> RslVectorArrayIter;
typedef RslArrayIter<RtNormal> RslNormalArrayIter;
typedef RslArrayIter<RtColor> RslColorArrayIter;
typedef RslArrayIter<RtMatrix> RslMatrixArrayIter;
typedef RslArrayIter<RtString> RslStringArrayIter;

// One function. The prototype is SL syntax with optional uniform / varying /
// output qualifiers and [] or [N] arrays: "float shOcclusion(float[], vector)".
// init runs once before the function's first call, cleanup when the renderer
// unloads the plugin; renderbegin / renderend around each render. An array
// of RslFunction ends with an entry whose prototype is NULL.
struct RslFunction {
  const char* prototype = 0;
  RslEntryFunc entry = 0;
  RslVoidFunc init = 0;
  RslVoidFunc cleanup = 0;
  RslVoidFunc renderbegin = 0;  // optional: older plugins list four fields
  RslVoidFunc renderend = 0;
};

// What a plugin exports as RslPublicFunctions. init / cleanup are table-wide
// and run once per load / unload of the plugin.
struct RslFunctionTable {
  constexpr RslFunctionTable(const RslFunction* functions, RslVoidFunc init = 0,
                             RslVoidFunc cleanup = 0)
      : m_magic(RSL_PLUGIN_MAGIC), m_version(RSL_PLUGIN_VERSION), m_functions(functions),
        m_init(init), m_cleanup(cleanup) {}
  unsigned int m_magic;
  int m_version;
  const RslFunction* m_functions;
  RslVoidFunc m_init;
  RslVoidFunc m_cleanup;
};

// The exported table (C linkage, default visibility, so a plugin can define
// it inside or outside an extern "C" block and dlsym finds it).
extern "C" RSLEXPORT RslFunctionTable RslPublicFunctions;

#endif  // SHL_RSLPLUGIN_H
