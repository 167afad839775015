// The RenderMan Interface as a C++ interface.
//
// A RiTarget receives RenderMan requests, one virtual per request, with typed
// arguments. The RIB parser (renderer/ri/parser.h) and the C API
// (renderer/ri/ri.h) both drive a target; implementations are the RIB writer
// (renderer/ri/writer.h), test recorders, filters and the renderer itself.
//
// Guarantees a target can rely on when driven by the parser or the C API:
//  * Every parameter in a ParamList has a known declaration and exactly the
//    number of values its storage class and type require for that request
//    (RISpec's uniform / varying / vertex / facevarying counts for the
//    primitive, nColor numbers per color). A request with any bad argument is
//    reported and not delivered at all.
//  * Fixed-length arguments have their length (Matrix 16, Bound 6; Color and
//    Opacity have nColor values).
//  * Begin/End requests arrive balanced and properly nested; a block left
//    open at the end of input is reported.
//  * Spans, string_views and ParamLists are only valid during the call; copy
//    what you keep.
// Every virtual has an empty default, so a target overrides what it supports.
// Where() is the location of the request being delivered (for the target's
// own diagnostics, e.g. "shader not found").
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "renderer/ri/params.h"
#include "util/error.h"

namespace shl::ri {

using Floats = std::span<const float>;
using Ints = std::span<const int>;
using Strings = std::span<const std::string>;
// Row-major 4x4 as in RISpec: points are row vectors, p' = p * M, the
// translation is elements 12, 13, 14.
using Matrix = std::array<float, 16>;
// xmin xmax ymin ymax zmin zmax.
using Bound = std::array<float, 6>;

// A light or object handle: RIB gives an integer (numeric) or, since RISpec
// 3.3, a string. name holds the text in both cases ("1" or "keyLight").
struct Handle {
  std::string name;
  bool numeric = false;
  bool operator==(const Handle&) const = default;
};

// A spline basis: a standard name ("bezier", "b-spline", "catmull-rom",
// "hermite", "power") with its matrix, or an explicit matrix (name empty).
struct Basis {
  std::string name;
  Matrix matrix{};
};
// The matrix of a standard basis name, or false if the name is unknown.
bool StandardBasis(std::string_view name, Matrix* m);

class Frontend;
struct RiRequest;

class RiTarget {
 public:
  virtual ~RiTarget() = default;

#define SHL_RI_REQUEST(name, params, args) virtual void name params {}
#include "renderer/ri/requests.def"
#undef SHL_RI_REQUEST

  // C-API-only request: transforms points between named spaces. Returns
  // false (the default) if the target keeps no transformation state.
  virtual bool TransformPoints(std::string_view fromSpace, std::string_view toSpace, std::span<float> points) {
    return false;
  }

  // Location of the request being delivered; set by the driver.
  const SourceLocation& Where() const { return where_ ? *where_ : noWhere_; }
  void SetWhere(const SourceLocation* where) { where_ = where; }
  const SourceLocation* WhereSet() const { return where_; }  // null between requests

  // Called by Deliver() before the typed call: a target that returns true
  // has taken the request itself (the renderer records the requests of an
  // ObjectBegin block this way). The request is valid only during the call.
  virtual bool Intercept(const RiRequest& request) { return false; }

  // The front end delivering the current request (null from other drivers):
  // a target may parse more RIB into it (Procedural "DelayedReadArchive"),
  // with the same declarations, archive search path and error policy.
  Frontend* Source() const { return source_; }
  void SetSource(Frontend* source) { source_ = source; }

 private:
  const SourceLocation* where_ = nullptr;
  Frontend* source_ = nullptr;
  SourceLocation noWhere_;
};

// Request identifiers in requests.def order.
enum class RequestId : int {
#define SHL_RI_REQUEST(name, params, args) name,
#include "renderer/ri/requests.def"
#undef SHL_RI_REQUEST
  Count
};

// A request in generic form: what the parser builds before dispatching and
// what a GenericTarget receives.
enum class ArgKind : unsigned char { Float, Int, String, Handle, FloatArray, IntArray, StringArray, Matrix, Bound, Basis, Params };

struct RiArg {
  ArgKind kind = ArgKind::Float;
  float f = 0;  // Float
  int i = 0;    // Int, numeric Handle
  std::string s;  // String, Handle, Basis name (empty for a matrix)
  std::vector<float> floats;  // FloatArray, Matrix (16), Bound (6), Basis matrix (16)
  std::vector<int> ints;
  std::vector<std::string> strings;
  // Compares what the kind uses (sources may leave other fields stale).
  bool operator==(const RiArg& o) const;
};

struct RiRequest {
  RequestId id = RequestId::Count;
  std::vector<RiArg> args;  // without the parameter list
  ParamList params;         // empty unless the request takes one
  bool operator==(const RiRequest& o) const { return id == o.id && args == o.args && params == o.params; }
};

// A target that sees every request in generic form: override Request(). The
// RIB writer and test recorders are GenericTargets; the parser hands them its
// RiRequest directly (no typed round trip).
class GenericTarget : public RiTarget {
 public:
  virtual void Request(const RiRequest& r) = 0;

#define SHL_RI_UNPAREN(...) __VA_ARGS__
#define SHL_RI_REQUEST(name, params, args) \
  void name params override { Emit(RequestId::name, std::forward_as_tuple args); }
#include "renderer/ri/requests.def"
#undef SHL_RI_REQUEST
#undef SHL_RI_UNPAREN

 private:
  template <typename Tuple>
  void Emit(RequestId id, const Tuple& args);
  RiRequest scratch_;
};

}  // namespace shl::ri

#include "renderer/ri/target_impl.h"
