// The Ri C API: each call builds an RiRequest (parameter value counts from
// the declarations and the primitive's class counts) and submits it to the
// current context's Frontend, which checks it and drives the target.
#include "renderer/ri/ri.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <list>
#include <memory>
#include <string>
#include <vector>

#include "renderer/ri/capi.h"
#include "renderer/ri/writer.h"

// Standard tokens.
#define SHL_TOKEN(var, text) RtToken var = text;
SHL_TOKEN(RI_FRAMEBUFFER, "framebuffer") SHL_TOKEN(RI_FILE, "file") SHL_TOKEN(RI_RGB, "rgb")
SHL_TOKEN(RI_RGBA, "rgba") SHL_TOKEN(RI_RGBZ, "rgbz") SHL_TOKEN(RI_RGBAZ, "rgbaz") SHL_TOKEN(RI_A, "a")
SHL_TOKEN(RI_Z, "z") SHL_TOKEN(RI_AZ, "az") SHL_TOKEN(RI_PERSPECTIVE, "perspective")
SHL_TOKEN(RI_ORTHOGRAPHIC, "orthographic") SHL_TOKEN(RI_HIDDEN, "hidden") SHL_TOKEN(RI_PAINT, "paint")
SHL_TOKEN(RI_CONSTANT, "constant") SHL_TOKEN(RI_SMOOTH, "smooth") SHL_TOKEN(RI_FLATNESS, "flatness")
SHL_TOKEN(RI_FOV, "fov") SHL_TOKEN(RI_AMBIENTLIGHT, "ambientlight") SHL_TOKEN(RI_POINTLIGHT, "pointlight")
SHL_TOKEN(RI_DISTANTLIGHT, "distantlight") SHL_TOKEN(RI_SPOTLIGHT, "spotlight")
SHL_TOKEN(RI_INTENSITY, "intensity") SHL_TOKEN(RI_LIGHTCOLOR, "lightcolor") SHL_TOKEN(RI_FROM, "from")
SHL_TOKEN(RI_TO, "to") SHL_TOKEN(RI_CONEANGLE, "coneangle") SHL_TOKEN(RI_CONEDELTAANGLE, "conedeltaangle")
SHL_TOKEN(RI_BEAMDISTRIBUTION, "beamdistribution") SHL_TOKEN(RI_MATTE, "matte") SHL_TOKEN(RI_METAL, "metal")
SHL_TOKEN(RI_SHINYMETAL, "shinymetal") SHL_TOKEN(RI_PLASTIC, "plastic")
SHL_TOKEN(RI_PAINTEDPLASTIC, "paintedplastic") SHL_TOKEN(RI_KA, "Ka") SHL_TOKEN(RI_KD, "Kd")
SHL_TOKEN(RI_KS, "Ks") SHL_TOKEN(RI_ROUGHNESS, "roughness") SHL_TOKEN(RI_KR, "Kr")
SHL_TOKEN(RI_TEXTURENAME, "texturename") SHL_TOKEN(RI_SPECULARCOLOR, "specularcolor")
SHL_TOKEN(RI_DEPTHCUE, "depthcue") SHL_TOKEN(RI_FOG, "fog") SHL_TOKEN(RI_BUMPY, "bumpy")
SHL_TOKEN(RI_MINDISTANCE, "mindistance") SHL_TOKEN(RI_MAXDISTANCE, "maxdistance")
SHL_TOKEN(RI_BACKGROUND, "background") SHL_TOKEN(RI_DISTANCE, "distance") SHL_TOKEN(RI_AMPLITUDE, "amplitude")
SHL_TOKEN(RI_RASTER, "raster") SHL_TOKEN(RI_SCREEN, "screen") SHL_TOKEN(RI_CAMERA, "camera")
SHL_TOKEN(RI_WORLD, "world") SHL_TOKEN(RI_OBJECT, "object") SHL_TOKEN(RI_INSIDE, "inside")
SHL_TOKEN(RI_OUTSIDE, "outside") SHL_TOKEN(RI_LH, "lh") SHL_TOKEN(RI_RH, "rh") SHL_TOKEN(RI_P, "P")
SHL_TOKEN(RI_PZ, "Pz") SHL_TOKEN(RI_PW, "Pw") SHL_TOKEN(RI_N, "N") SHL_TOKEN(RI_NP, "Np") SHL_TOKEN(RI_CS, "Cs")
SHL_TOKEN(RI_OS, "Os") SHL_TOKEN(RI_S, "s") SHL_TOKEN(RI_T, "t") SHL_TOKEN(RI_ST, "st")
SHL_TOKEN(RI_BILINEAR, "bilinear") SHL_TOKEN(RI_BICUBIC, "bicubic") SHL_TOKEN(RI_LINEAR, "linear")
SHL_TOKEN(RI_CUBIC, "cubic") SHL_TOKEN(RI_PRIMITIVE, "primitive") SHL_TOKEN(RI_INTERSECTION, "intersection")
SHL_TOKEN(RI_UNION, "union") SHL_TOKEN(RI_DIFFERENCE, "difference") SHL_TOKEN(RI_WRAP, "wrap")
SHL_TOKEN(RI_NOWRAP, "nowrap") SHL_TOKEN(RI_PERIODIC, "periodic") SHL_TOKEN(RI_NONPERIODIC, "nonperiodic")
SHL_TOKEN(RI_CLAMP, "clamp") SHL_TOKEN(RI_BLACK, "black") SHL_TOKEN(RI_IGNORE, "ignore")
SHL_TOKEN(RI_PRINT, "print") SHL_TOKEN(RI_ABORT, "abort") SHL_TOKEN(RI_HANDLER, "handler")
SHL_TOKEN(RI_ORIGIN, "origin") SHL_TOKEN(RI_IDENTIFIER, "identifier") SHL_TOKEN(RI_NAME, "name")
SHL_TOKEN(RI_COMMENT, "comment") SHL_TOKEN(RI_STRUCTURE, "structure") SHL_TOKEN(RI_VERBATIM, "verbatim")
SHL_TOKEN(RI_WIDTH, "width") SHL_TOKEN(RI_CONSTANTWIDTH, "constantwidth")
SHL_TOKEN(RI_CATMULLCLARK, "catmull-clark") SHL_TOKEN(RI_HOLE, "hole") SHL_TOKEN(RI_CREASE, "crease")
SHL_TOKEN(RI_CORNER, "corner") SHL_TOKEN(RI_INTERPOLATEBOUNDARY, "interpolateboundary")
SHL_TOKEN(RI_HANDLEID, "__handleid")
#undef SHL_TOKEN

RtBasis RiBezierBasis = {{-1, 3, -3, 1}, {3, -6, 3, 0}, {-3, 3, 0, 0}, {1, 0, 0, 0}};
RtBasis RiBSplineBasis = {{-1.f / 6, 3.f / 6, -3.f / 6, 1.f / 6},
                          {3.f / 6, -6.f / 6, 3.f / 6, 0},
                          {-3.f / 6, 0, 3.f / 6, 0},
                          {1.f / 6, 4.f / 6, 1.f / 6, 0}};
RtBasis RiCatmullRomBasis = {{-0.5f, 1.5f, -1.5f, 0.5f}, {1, -2.5f, 2, -0.5f}, {-0.5f, 0, 0.5f, 0}, {0, 1, 0, 0}};
RtBasis RiHermiteBasis = {{2, 1, -2, 1}, {-3, -2, 3, -1}, {0, 1, 0, 0}, {1, 0, 0, 0}};
RtBasis RiPowerBasis = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};

namespace shl::ri {
namespace {

struct Context {
  std::unique_ptr<RibWriter> writer;  // when RiBegin writes RIB
  RiTarget* target = nullptr;
  std::shared_ptr<Frontend> frontend;  // not owned in a borrowed context
  // --- lazyproc: a context lent to a DSO procedural (RiBeginBorrowed)
  bool borrowed = false;
  Context* previous = nullptr;  // current when it began, current again at its end
  ProceduralHook onProcedural;
  int nextLight = 1, nextObject = 1;
  std::list<std::string> names;  // string handles handed out (stable addresses)
  std::vector<RtPoint> transformed;
};

std::list<std::unique_ptr<Context>> gContexts;
Context* gCurrent = nullptr;

SourceLocation ApiWhere(std::string_view fn) {
  SourceLocation w;
  w.file = "Ri" + std::string(fn);
  return w;
}

bool Active(std::string_view fn) {
  if (gCurrent) return true;
  shl::Report(Severity::Error, ApiWhere(fn), "called outside RiBegin/RiEnd");
  return false;
}

// The request under construction by one C call.
class Call {
 public:
  explicit Call(RequestId id) : ok_(Active(RequestName(id))) { r_.id = id; }
  Call& F(float f) {
    Arg(ArgKind::Float).f = f;
    return *this;
  }
  Call& I(int i) {
    Arg(ArgKind::Int).i = i;
    return *this;
  }
  Call& S(RtToken s) {
    Arg(ArgKind::String).s = s ? s : "";
    return *this;
  }
  Call& H(const Handle& h) {
    RiArg& a = Arg(ArgKind::Handle);
    a.s = h.name, a.i = h.numeric;
    return *this;
  }
  Call& Fa(ArgKind kind, const float* v, size_t n) {
    RiArg& a = Arg(kind);
    if (v) a.floats.assign(v, v + n);
    return *this;
  }
  Call& Ia(const int* v, size_t n) {
    RiArg& a = Arg(ArgKind::IntArray);
    if (v) a.ints.assign(v, v + n);
    return *this;
  }
  Call& Sa(const RtToken* v, size_t n) {
    RiArg& a = Arg(ArgKind::StringArray);
    for (size_t k = 0; v && k < n; ++k) a.strings.emplace_back(v[k] ? v[k] : "");
    return *this;
  }
  Call& BasisArg(const RtBasis b) {
    RiArg& a = Arg(ArgKind::Basis);
    const float* m = &b[0][0];
    a.floats.assign(m, m + 16);
    static const std::pair<const char*, const RtBasis*> kNames[] = {
        {"bezier", &RiBezierBasis},   {"b-spline", &RiBSplineBasis}, {"catmull-rom", &RiCatmullRomBasis},
        {"hermite", &RiHermiteBasis}, {"power", &RiPowerBasis}};
    for (auto& [name, basis] : kNames)
      if (std::memcmp(&(*basis)[0][0], m, sizeof(float) * 16) == 0) a.s = name;
    return *this;
  }
  // The parameter list; counts from the arguments given so far, or, for
  // Polygon and Points, from the vertex count the C call names.
  Call& Params(RtInt n, const RtToken tokens[], const RtPointer values[], long fixedVertices = -1) {
    if (!ok_) return *this;
    ClassCounts counts;
    std::string why;
    if (fixedVertices >= 0) {
      counts.uniform = 1, counts.varying = counts.vertex = counts.faceVarying = size_t(fixedVertices);
    } else if (!gCurrent->frontend->Counts(r_, &counts, &why)) {
      Fail(why);
      return *this;
    }
    const Frontend& fe = *gCurrent->frontend;
    std::string_view scope;
    if (r_.id == RequestId::Option || r_.id == RequestId::Attribute) scope = r_.args[0].s;
    for (RtInt k = 0; k < n && ok_; ++k) {
      if (!tokens || !tokens[k]) break;
      std::string_view token = tokens[k];
      if ((r_.id == RequestId::LightSource || r_.id == RequestId::AreaLightSource) && token == RI_HANDLEID)
        continue;  // consumed as the light's handle
      Param p;
      if (token.find_first_of(" \t") != std::string_view::npos) {
        auto d = ParseDeclaration(token, true, &p.name, &why);
        if (!d) {
          Fail(why);
          break;
        }
        p.decl = *d;
        p.inlineDecl = true;
      } else if (const Declaration* d = fe.Dict().Find(scope, token)) {
        p.name = token;
        p.decl = *d;
      } else {
        Fail("undeclared parameter \"" + std::string(token) + "\"");
        break;
      }
      size_t count = counts.For(p.decl.storage) * size_t(p.decl.ValuesPerElement(fe.ColorSamples()));
      const void* v = values ? values[k] : nullptr;
      if (!v && count) {
        Fail("parameter \"" + p.name + "\" has no values");
        break;
      }
      if (IsStringType(p.decl.type)) {
        auto s = static_cast<const RtString*>(v);
        for (size_t i = 0; i < count; ++i) p.strings.emplace_back(s[i] ? s[i] : "");
      } else if (IsIntType(p.decl.type)) {
        auto s = static_cast<const RtInt*>(v);
        p.ints.assign(s, s + count);
      } else {
        auto s = static_cast<const RtFloat*>(v);
        p.floats.assign(s, s + count);
      }
      r_.params.params.push_back(std::move(p));
    }
    return *this;
  }
  void Submit() {
    if (!ok_) return;
    SourceLocation where = ApiWhere(RequestName(r_.id));
    gCurrent->frontend->Submit(r_, where);
  }
  void Fail(const std::string& why) {
    if (ok_) gCurrent->frontend->Error(ApiWhere(RequestName(r_.id)), RequestName(r_.id), why);
    ok_ = false;
  }
  bool ok() const { return ok_; }

 private:
  RiArg& Arg(ArgKind k) {
    RiArg& a = r_.args.emplace_back();
    a.kind = k;
    return a;
  }
  RiRequest r_;
  bool ok_;
};

// Gathers the RI_NULL-terminated token/value pairs of a varargs call.
struct VarParams {
  std::vector<RtToken> tokens;
  std::vector<RtPointer> values;
  void Collect(va_list ap) {
    for (int k = 0; k < 4096; ++k) {
      RtToken t = va_arg(ap, RtToken);
      if (!t) break;
      tokens.push_back(t);
      values.push_back(va_arg(ap, RtPointer));
    }
  }
  RtInt n() const { return RtInt(tokens.size()); }
  RtToken* t() { return tokens.data(); }
  RtPointer* v() { return values.data(); }
};

// RISpec's prototypes end several requests with a float before the "...";
// va_start on such a parameter is formally undefined (default promotion),
// but GCC and Clang locate the variable arguments from the call frame and
// ignore the named parameter, which is what every Ri binding relies on.
#if defined(__clang__)
#pragma clang diagnostic ignored "-Wvarargs"
#endif
#define SHL_VARARGS(last) \
  VarParams vp_;          \
  {                       \
    va_list ap;           \
    va_start(ap, last);   \
    vp_.Collect(ap);      \
    va_end(ap);           \
  }
#define SHL_PL vp_.n(), vp_.t(), vp_.v()

const char* FilterName(RtFilterFunc f) {
  if (f == RiBoxFilter) return "box";
  if (f == RiTriangleFilter) return "triangle";
  if (f == RiCatmullRomFilter) return "catmull-rom";
  if (f == RiSincFilter) return "sinc";
  return "gaussian";  // the default, and what unknown functions become
}

size_t Sum(const RtInt* v, RtInt n) {
  size_t s = 0;
  for (RtInt i = 0; v && i < n; ++i) s += v[i] > 0 ? size_t(v[i]) : 0;
  return s;
}

Handle NewHandle(int* counter, RtInt n, RtToken tokens[], RtPointer values[], RtPointer* out) {
  for (RtInt k = 0; k < n; ++k)
    if (tokens && tokens[k] && std::strcmp(tokens[k], RI_HANDLEID) == 0 && values[k]) {
      auto name = static_cast<const RtString*>(values[k])[0];
      gCurrent->names.emplace_back(name ? name : "");
      *out = const_cast<char*>(gCurrent->names.back().c_str());
      return Handle{gCurrent->names.back(), false};
    }
  int id = (*counter)++;
  *out = reinterpret_cast<RtPointer>(intptr_t(id));
  return Handle{std::to_string(id), true};
}

Handle LookupHandle(RtPointer p) {
  for (const std::string& s : gCurrent->names)
    if (s.c_str() == p) return Handle{s, false};
  return Handle{std::to_string(intptr_t(p)), true};
}

void StartContext(std::unique_ptr<Context> c) {
  gContexts.push_back(std::move(c));
  gCurrent = gContexts.back().get();
}

}  // namespace

void RiBeginTarget(RiTarget* target, const FrontendOptions& options) {
  auto c = std::make_unique<Context>();
  c->target = target;
  c->frontend = std::make_shared<Frontend>(*target, options);
  StartContext(std::move(c));
}

RtContextHandle RiBeginBorrowed(RiTarget& target, Frontend& frontend, ProceduralHook onProcedural) {
  auto c = std::make_unique<Context>();
  c->target = &target;
  c->frontend = std::shared_ptr<Frontend>(std::shared_ptr<Frontend>(), &frontend);
  c->borrowed = true;
  c->previous = gCurrent;
  c->onProcedural = std::move(onProcedural);
  StartContext(std::move(c));
  return gCurrent;
}

void RiEndBorrowed(RtContextHandle context) {
  auto it = std::find_if(gContexts.begin(), gContexts.end(),
                         [&](const std::unique_ptr<Context>& c) { return c.get() == context; });
  if (it == gContexts.end()) return;
  Context* previous = (*it)->previous;
  gContexts.erase(it);
  gCurrent = previous;
}

}  // namespace shl::ri

using namespace shl::ri;

extern "C" {

// ---- Filters (RISpec 3.2 appendix E) and handlers ----
RtFloat RiGaussianFilter(RtFloat x, RtFloat y, RtFloat xw, RtFloat yw) {
  x *= 2 / xw;
  y *= 2 / yw;
  return std::exp(-2 * (x * x + y * y));
}
RtFloat RiBoxFilter(RtFloat, RtFloat, RtFloat, RtFloat) { return 1; }
RtFloat RiTriangleFilter(RtFloat x, RtFloat y, RtFloat xw, RtFloat yw) {
  return std::max(0.f, 1 - std::fabs(x) / (xw / 2)) * std::max(0.f, 1 - std::fabs(y) / (yw / 2));
}
RtFloat RiCatmullRomFilter(RtFloat x, RtFloat y, RtFloat, RtFloat) {
  float r2 = x * x + y * y, r = std::sqrt(r2);
  if (r < 1) return 1.5f * r * r2 - 2.5f * r2 + 1;
  if (r < 2) return -0.5f * r * r2 + 2.5f * r2 - 4 * r + 2;
  return 0;
}
RtFloat RiSincFilter(RtFloat x, RtFloat y, RtFloat, RtFloat) {
  auto sinc = [](float t) { return t == 0 ? 1.f : std::sin(float(M_PI) * t) / (float(M_PI) * t); };
  return sinc(x) * sinc(y);
}
RtVoid RiErrorIgnore(RtInt, RtInt, const char*) {}
RtVoid RiErrorPrint(RtInt, RtInt, const char* message) { std::fprintf(stderr, "%s\n", message ? message : ""); }
RtVoid RiErrorAbort(RtInt, RtInt, const char* message) { RiErrorPrint(0, 0, message); }
RtVoid RiProcDelayedReadArchive(RtPointer, RtFloat) {}
RtVoid RiProcRunProgram(RtPointer, RtFloat) {}
RtVoid RiProcDynamicLoad(RtPointer, RtFloat) {}

// ---- Contexts ----
RtVoid RiBegin(RtToken name) {
  auto c = std::make_unique<Context>();
  std::string path = name && *name ? name : "-";
  auto w = RibWriter::Open(path);
  if (!w) {
    shl::Report(shl::Severity::Error, ApiWhere("Begin"), w.message());
    return;
  }
  c->writer = std::move(*w);
  c->target = c->writer.get();
  FrontendOptions o;
  o.expandArchives = false;  // a RIB writer keeps ReadArchive as written
  c->frontend = std::make_shared<Frontend>(*c->target, o);
  StartContext(std::move(c));
}

RtVoid RiEnd(void) {
  if (!Active("End")) return;
  Context* c = gCurrent;
  if (c->borrowed) {
    // A DSO procedural's context ends when the renderer is done with it.
    shl::Report(shl::Severity::Error, ApiWhere("End"), "called inside a procedural: ignored");
    return;
  }
  c->frontend->Finish();
  if (c->writer) {
    shl::Status s = c->writer->Close();
    if (!s) shl::Report(shl::Severity::Error, ApiWhere("End"), s.message());
  }
  gContexts.remove_if([&](const std::unique_ptr<Context>& p) { return p.get() == c; });
  gCurrent = nullptr;
}

RtContextHandle RiGetContext(void) { return gCurrent; }
RtVoid RiContext(RtContextHandle context) {
  for (auto& c : gContexts)
    if (c.get() == context) gCurrent = c.get();
}

RtToken RiDeclare(const char* name, const char* declaration) {
  Call(RequestId::Declare).S(name).S(declaration).Submit();
  return name;
}

RtVoid RiErrorHandler(RtErrorHandler handler) {
  const char* name = handler == RiErrorIgnore ? "ignore" : handler == RiErrorAbort ? "abort" : "print";
  Call(RequestId::ErrorHandler).S(name).Submit();
}

RtVoid RiArchiveRecord(RtToken type, const char* format, ...) {
  char buf[4096];
  va_list ap;
  va_start(ap, format);
  std::vsnprintf(buf, sizeof buf, format ? format : "", ap);
  va_end(ap);
  Call(RequestId::ArchiveRecord).S(type).S(buf).Submit();
}

RtVoid RiReadArchive(RtToken name, RtArchiveCallback callback, ...) {
  SHL_VARARGS(callback);
  RiReadArchiveV(name, callback, SHL_PL);
}
RtVoid RiReadArchiveV(RtToken name, RtArchiveCallback, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::ReadArchive).S(name).Params(n, tokens, values).Submit();
}
RtArchiveHandle RiArchiveBegin(RtToken name, ...) {
  SHL_VARARGS(name);
  return RiArchiveBeginV(name, SHL_PL);
}
RtArchiveHandle RiArchiveBeginV(RtToken name, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::ArchiveBegin).S(name).Params(n, tokens, values).Submit();
  return const_cast<char*>(name);
}

#define SHL_NOARGS(fn) \
  RtVoid Ri##fn(void) { Call(RequestId::fn).Submit(); }
SHL_NOARGS(ArchiveEnd)
SHL_NOARGS(FrameEnd)
SHL_NOARGS(WorldBegin)
SHL_NOARGS(WorldEnd)
SHL_NOARGS(AttributeBegin)
SHL_NOARGS(AttributeEnd)
SHL_NOARGS(TransformBegin)
SHL_NOARGS(TransformEnd)
SHL_NOARGS(SolidEnd)
SHL_NOARGS(ObjectEnd)
SHL_NOARGS(MotionEnd)
SHL_NOARGS(ResourceBegin)
SHL_NOARGS(ResourceEnd)
SHL_NOARGS(ReverseOrientation)
SHL_NOARGS(Identity)
#undef SHL_NOARGS

// Requests taking one name and a parameter list.
#define SHL_NAMED(fn)                                                             \
  RtVoid Ri##fn(RtToken name, ...) {                                              \
    SHL_VARARGS(name);                                                            \
    Ri##fn##V(name, SHL_PL);                                                      \
  }                                                                               \
  RtVoid Ri##fn##V(RtToken name, RtInt n, RtToken tokens[], RtPointer values[]) { \
    Call(RequestId::fn).S(name).Params(n, tokens, values).Submit();              \
  }
SHL_NAMED(Projection)
SHL_NAMED(Imager)
SHL_NAMED(DisplayChannel)
SHL_NAMED(Hider)
SHL_NAMED(Option)
SHL_NAMED(Camera)
SHL_NAMED(Attribute)
SHL_NAMED(Surface)
SHL_NAMED(Displacement)
SHL_NAMED(Atmosphere)
SHL_NAMED(Interior)
SHL_NAMED(Exterior)
SHL_NAMED(Deformation)
SHL_NAMED(Patch)
SHL_NAMED(Geometry)
#undef SHL_NAMED

// Requests taking one string.
#define SHL_STRING(fn) \
  RtVoid Ri##fn(RtToken s) { Call(RequestId::fn).S(s).Submit(); }
SHL_STRING(SolidBegin)
SHL_STRING(ShadingInterpolation)
SHL_STRING(Orientation)
SHL_STRING(CoordinateSystem)
SHL_STRING(ScopedCoordinateSystem)
SHL_STRING(CoordSysTransform)
SHL_STRING(System)
#undef SHL_STRING

RtVoid RiFrameBegin(RtInt frame) { Call(RequestId::FrameBegin).I(frame).Submit(); }

RtObjectHandle RiObjectBegin(void) {
  if (!Active("ObjectBegin")) return nullptr;
  RtPointer h;
  Handle handle = NewHandle(&gCurrent->nextObject, 0, nullptr, nullptr, &h);
  Call(RequestId::ObjectBegin).H(handle).Submit();
  return h;
}
RtVoid RiObjectInstance(RtObjectHandle handle) {
  if (!Active("ObjectInstance")) return;
  Call(RequestId::ObjectInstance).H(LookupHandle(handle)).Submit();
}

RtVoid RiMotionBegin(RtInt n, ...) {
  std::vector<RtFloat> times;
  va_list ap;
  va_start(ap, n);
  for (RtInt i = 0; i < n && i < 4096; ++i) times.push_back(RtFloat(va_arg(ap, double)));  // floats promote
  va_end(ap);
  RiMotionBeginV(RtInt(times.size()), times.data());
}
RtVoid RiMotionBeginV(RtInt n, RtFloat times[]) {
  Call(RequestId::MotionBegin).Fa(ArgKind::FloatArray, times, size_t(std::max(n, 0))).Submit();
}

RtVoid RiResource(RtToken handle, RtToken type, ...) {
  SHL_VARARGS(type);
  RiResourceV(handle, type, SHL_PL);
}
RtVoid RiResourceV(RtToken handle, RtToken type, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::Resource).S(handle).S(type).Params(n, tokens, values).Submit();
}

// ---- Options ----
RtVoid RiFormat(RtInt x, RtInt y, RtFloat a) { Call(RequestId::Format).I(x).I(y).F(a).Submit(); }
RtVoid RiFrameAspectRatio(RtFloat a) { Call(RequestId::FrameAspectRatio).F(a).Submit(); }
RtVoid RiScreenWindow(RtFloat l, RtFloat r, RtFloat b, RtFloat t) {
  Call(RequestId::ScreenWindow).F(l).F(r).F(b).F(t).Submit();
}
RtVoid RiCropWindow(RtFloat x0, RtFloat x1, RtFloat y0, RtFloat y1) {
  Call(RequestId::CropWindow).F(x0).F(x1).F(y0).F(y1).Submit();
}
RtVoid RiClipping(RtFloat h, RtFloat y) { Call(RequestId::Clipping).F(h).F(y).Submit(); }
RtVoid RiClippingPlane(RtFloat x, RtFloat y, RtFloat z, RtFloat nx, RtFloat ny, RtFloat nz) {
  Call(RequestId::ClippingPlane).F(x).F(y).F(z).F(nx).F(ny).F(nz).Submit();
}
RtVoid RiDepthOfField(RtFloat f, RtFloat l, RtFloat d) { Call(RequestId::DepthOfField).F(f).F(l).F(d).Submit(); }
RtVoid RiShutter(RtFloat o, RtFloat c) { Call(RequestId::Shutter).F(o).F(c).Submit(); }
RtVoid RiPixelVariance(RtFloat v) { Call(RequestId::PixelVariance).F(v).Submit(); }
RtVoid RiPixelSamples(RtFloat x, RtFloat y) { Call(RequestId::PixelSamples).F(x).F(y).Submit(); }
RtVoid RiPixelFilter(RtFilterFunc f, RtFloat xw, RtFloat yw) {
  Call(RequestId::PixelFilter).S(FilterName(f)).F(xw).F(yw).Submit();
}
RtVoid RiExposure(RtFloat gain, RtFloat gamma) { Call(RequestId::Exposure).F(gain).F(gamma).Submit(); }
RtVoid RiQuantize(RtToken type, RtInt one, RtInt mn, RtInt mx, RtFloat d) {
  Call(RequestId::Quantize).S(type).I(one).I(mn).I(mx).F(d).Submit();
}
RtVoid RiDisplay(RtToken name, RtToken type, RtToken mode, ...) {
  SHL_VARARGS(mode);
  RiDisplayV(name, type, mode, SHL_PL);
}
RtVoid RiDisplayV(RtToken name, RtToken type, RtToken mode, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::Display).S(name).S(type).S(mode).Params(n, tokens, values).Submit();
}
RtVoid RiColorSamples(RtInt n, RtFloat nRGB[], RtFloat RGBn[]) {
  size_t k = size_t(std::max(n, 0)) * 3;
  Call(RequestId::ColorSamples).Fa(ArgKind::FloatArray, nRGB, k).Fa(ArgKind::FloatArray, RGBn, k).Submit();
}
RtVoid RiRelativeDetail(RtFloat d) { Call(RequestId::RelativeDetail).F(d).Submit(); }

// ---- Attributes ----
RtVoid RiColor(RtColor c) {
  if (!Active("Color")) return;
  Call(RequestId::Color).Fa(ArgKind::FloatArray, c, size_t(gCurrent->frontend->ColorSamples())).Submit();
}
RtVoid RiOpacity(RtColor c) {
  if (!Active("Opacity")) return;
  Call(RequestId::Opacity).Fa(ArgKind::FloatArray, c, size_t(gCurrent->frontend->ColorSamples())).Submit();
}
RtVoid RiTextureCoordinates(RtFloat s1, RtFloat t1, RtFloat s2, RtFloat t2, RtFloat s3, RtFloat t3, RtFloat s4,
                            RtFloat t4) {
  Call(RequestId::TextureCoordinates).F(s1).F(t1).F(s2).F(t2).F(s3).F(t3).F(s4).F(t4).Submit();
}
RtLightHandle RiLightSource(RtToken name, ...) {
  SHL_VARARGS(name);
  return RiLightSourceV(name, SHL_PL);
}
RtLightHandle RiLightSourceV(RtToken name, RtInt n, RtToken tokens[], RtPointer values[]) {
  if (!Active("LightSource")) return nullptr;
  RtPointer h;
  Handle handle = NewHandle(&gCurrent->nextLight, n, tokens, values, &h);
  Call(RequestId::LightSource).S(name).H(handle).Params(n, tokens, values).Submit();
  return h;
}
RtLightHandle RiAreaLightSource(RtToken name, ...) {
  SHL_VARARGS(name);
  return RiAreaLightSourceV(name, SHL_PL);
}
RtLightHandle RiAreaLightSourceV(RtToken name, RtInt n, RtToken tokens[], RtPointer values[]) {
  if (!Active("AreaLightSource")) return nullptr;
  RtPointer h;
  Handle handle = NewHandle(&gCurrent->nextLight, n, tokens, values, &h);
  Call(RequestId::AreaLightSource).S(name).H(handle).Params(n, tokens, values).Submit();
  return h;
}
RtVoid RiIlluminate(RtLightHandle light, RtBoolean onoff) {
  if (!Active("Illuminate")) return;
  Call(RequestId::Illuminate).H(LookupHandle(light)).I(onoff).Submit();
}
RtVoid RiShadingRate(RtFloat s) { Call(RequestId::ShadingRate).F(s).Submit(); }
RtVoid RiMatte(RtBoolean onoff) { Call(RequestId::Matte).I(onoff).Submit(); }
RtVoid RiBound(RtBound b) { Call(RequestId::Bound).Fa(ArgKind::Bound, b, 6).Submit(); }
RtVoid RiDetail(RtBound b) { Call(RequestId::Detail).Fa(ArgKind::Bound, b, 6).Submit(); }
RtVoid RiDetailRange(RtFloat a, RtFloat b, RtFloat c, RtFloat d) {
  Call(RequestId::DetailRange).F(a).F(b).F(c).F(d).Submit();
}
RtVoid RiGeometricApproximation(RtToken type, RtFloat value) {
  Call(RequestId::GeometricApproximation).S(type).F(value).Submit();
}
RtVoid RiSides(RtInt n) { Call(RequestId::Sides).I(n).Submit(); }
RtVoid RiBasis(RtBasis u, RtInt us, RtBasis v, RtInt vs) {
  Call(RequestId::Basis).BasisArg(u).I(us).BasisArg(v).I(vs).Submit();
}
RtVoid RiTrimCurve(RtInt nloops, RtInt ncurves[], RtInt order[], RtFloat knot[], RtFloat mn[], RtFloat mx[],
                   RtInt n[], RtFloat u[], RtFloat v[], RtFloat w[]) {
  size_t curves = Sum(ncurves, nloops);
  size_t knots = 0, points = 0;
  for (size_t i = 0; order && n && i < curves; ++i)
    knots += size_t(std::max(order[i], 0) + std::max(n[i], 0)), points += size_t(std::max(n[i], 0));
  Call(RequestId::TrimCurve)
      .Ia(ncurves, size_t(std::max(nloops, 0)))
      .Ia(order, curves)
      .Fa(ArgKind::FloatArray, knot, knots)
      .Fa(ArgKind::FloatArray, mn, curves)
      .Fa(ArgKind::FloatArray, mx, curves)
      .Ia(n, curves)
      .Fa(ArgKind::FloatArray, u, points)
      .Fa(ArgKind::FloatArray, v, points)
      .Fa(ArgKind::FloatArray, w, points)
      .Submit();
}

// ---- Transformations ----
RtVoid RiTransform(RtMatrix m) { Call(RequestId::Transform).Fa(ArgKind::Matrix, &m[0][0], 16).Submit(); }
RtVoid RiConcatTransform(RtMatrix m) {
  Call(RequestId::ConcatTransform).Fa(ArgKind::Matrix, &m[0][0], 16).Submit();
}
RtVoid RiPerspective(RtFloat fov) { Call(RequestId::Perspective).F(fov).Submit(); }
RtVoid RiTranslate(RtFloat x, RtFloat y, RtFloat z) { Call(RequestId::Translate).F(x).F(y).F(z).Submit(); }
RtVoid RiRotate(RtFloat a, RtFloat x, RtFloat y, RtFloat z) { Call(RequestId::Rotate).F(a).F(x).F(y).F(z).Submit(); }
RtVoid RiScale(RtFloat x, RtFloat y, RtFloat z) { Call(RequestId::Scale).F(x).F(y).F(z).Submit(); }
RtVoid RiSkew(RtFloat a, RtFloat x1, RtFloat y1, RtFloat z1, RtFloat x2, RtFloat y2, RtFloat z2) {
  Call(RequestId::Skew).F(a).F(x1).F(y1).F(z1).F(x2).F(y2).F(z2).Submit();
}
RtPoint* RiTransformPoints(RtToken from, RtToken to, RtInt n, RtPoint* points) {
  if (!Active("TransformPoints") || !points || n < 0) return nullptr;
  std::span<float> p(&points[0][0], size_t(n) * 3);
  return gCurrent->target->TransformPoints(from ? from : "", to ? to : "", p) ? points : nullptr;
}

// ---- Primitives ----
RtVoid RiPolygon(RtInt nv, ...) {
  SHL_VARARGS(nv);
  RiPolygonV(nv, SHL_PL);
}
RtVoid RiPolygonV(RtInt nv, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::Polygon).Params(n, tokens, values, std::max(nv, 0)).Submit();
}
RtVoid RiGeneralPolygon(RtInt nloops, RtInt nverts[], ...) {
  SHL_VARARGS(nverts);
  RiGeneralPolygonV(nloops, nverts, SHL_PL);
}
RtVoid RiGeneralPolygonV(RtInt nloops, RtInt nverts[], RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::GeneralPolygon).Ia(nverts, size_t(std::max(nloops, 0))).Params(n, tokens, values).Submit();
}
RtVoid RiPointsPolygons(RtInt npolys, RtInt nverts[], RtInt verts[], ...) {
  SHL_VARARGS(verts);
  RiPointsPolygonsV(npolys, nverts, verts, SHL_PL);
}
RtVoid RiPointsPolygonsV(RtInt npolys, RtInt nverts[], RtInt verts[], RtInt n, RtToken tokens[], RtPointer values[]) {
  size_t np = size_t(std::max(npolys, 0));
  Call(RequestId::PointsPolygons).Ia(nverts, np).Ia(verts, Sum(nverts, npolys)).Params(n, tokens, values).Submit();
}
RtVoid RiPointsGeneralPolygons(RtInt npolys, RtInt nloops[], RtInt nverts[], RtInt verts[], ...) {
  SHL_VARARGS(verts);
  RiPointsGeneralPolygonsV(npolys, nloops, nverts, verts, SHL_PL);
}
RtVoid RiPointsGeneralPolygonsV(RtInt npolys, RtInt nloops[], RtInt nverts[], RtInt verts[], RtInt n,
                                RtToken tokens[], RtPointer values[]) {
  size_t loops = Sum(nloops, npolys);
  size_t total = Sum(nverts, RtInt(loops));
  Call(RequestId::PointsGeneralPolygons)
      .Ia(nloops, size_t(std::max(npolys, 0)))
      .Ia(nverts, loops)
      .Ia(verts, total)
      .Params(n, tokens, values)
      .Submit();
}
RtVoid RiPatchMesh(RtToken type, RtInt nu, RtToken uwrap, RtInt nv, RtToken vwrap, ...) {
  SHL_VARARGS(vwrap);
  RiPatchMeshV(type, nu, uwrap, nv, vwrap, SHL_PL);
}
RtVoid RiPatchMeshV(RtToken type, RtInt nu, RtToken uwrap, RtInt nv, RtToken vwrap, RtInt n, RtToken tokens[],
                    RtPointer values[]) {
  Call(RequestId::PatchMesh).S(type).I(nu).S(uwrap).I(nv).S(vwrap).Params(n, tokens, values).Submit();
}
RtVoid RiNuPatch(RtInt nu, RtInt uo, RtFloat uk[], RtFloat umin, RtFloat umax, RtInt nv, RtInt vo, RtFloat vk[],
                 RtFloat vmin, RtFloat vmax, ...) {
  SHL_VARARGS(vmax);
  RiNuPatchV(nu, uo, uk, umin, umax, nv, vo, vk, vmin, vmax, SHL_PL);
}
RtVoid RiNuPatchV(RtInt nu, RtInt uo, RtFloat uk[], RtFloat umin, RtFloat umax, RtInt nv, RtInt vo, RtFloat vk[],
                  RtFloat vmin, RtFloat vmax, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::NuPatch)
      .I(nu)
      .I(uo)
      .Fa(ArgKind::FloatArray, uk, size_t(std::max(nu + uo, 0)))
      .F(umin)
      .F(umax)
      .I(nv)
      .I(vo)
      .Fa(ArgKind::FloatArray, vk, size_t(std::max(nv + vo, 0)))
      .F(vmin)
      .F(vmax)
      .Params(n, tokens, values)
      .Submit();
}
RtVoid RiSubdivisionMesh(RtToken scheme, RtInt nfaces, RtInt nvertices[], RtInt vertices[], RtInt ntags,
                         RtToken tags[], RtInt nargs[], RtInt intargs[], RtFloat floatargs[], ...) {
  SHL_VARARGS(floatargs);
  RiSubdivisionMeshV(scheme, nfaces, nvertices, vertices, ntags, tags, nargs, intargs, floatargs, SHL_PL);
}
RtVoid RiSubdivisionMeshV(RtToken scheme, RtInt nfaces, RtInt nvertices[], RtInt vertices[], RtInt ntags,
                          RtToken tags[], RtInt nargs[], RtInt intargs[], RtFloat floatargs[], RtInt n,
                          RtToken tokens[], RtPointer values[]) {
  size_t nt = size_t(std::max(ntags, 0));
  size_t ni = 0, nf = 0;
  for (size_t k = 0; nargs && k < nt; ++k)
    ni += size_t(std::max(nargs[2 * k], 0)), nf += size_t(std::max(nargs[2 * k + 1], 0));
  Call(RequestId::SubdivisionMesh)
      .S(scheme)
      .Ia(nvertices, size_t(std::max(nfaces, 0)))
      .Ia(vertices, Sum(nvertices, nfaces))
      .Sa(tags, nt)
      .Ia(nargs, 2 * nt)
      .Ia(intargs, ni)
      .Fa(ArgKind::FloatArray, floatargs, nf)
      .Params(n, tokens, values)
      .Submit();
}

#define SHL_QUADRIC4(fn, a, b, c, d)                                                                       \
  RtVoid Ri##fn(RtFloat a, RtFloat b, RtFloat c, RtFloat d, ...) {                                        \
    SHL_VARARGS(d);                                                                                      \
    Ri##fn##V(a, b, c, d, SHL_PL);                                                                       \
  }                                                                                                      \
  RtVoid Ri##fn##V(RtFloat a, RtFloat b, RtFloat c, RtFloat d, RtInt n, RtToken tokens[], RtPointer values[]) { \
    Call(RequestId::fn).F(a).F(b).F(c).F(d).Params(n, tokens, values).Submit();                         \
  }
SHL_QUADRIC4(Sphere, radius, zmin, zmax, thetamax)
SHL_QUADRIC4(Cylinder, radius, zmin, zmax, thetamax)
SHL_QUADRIC4(Paraboloid, rmax, zmin, zmax, thetamax)
#undef SHL_QUADRIC4
#define SHL_QUADRIC3(fn)                                                                                  \
  RtVoid Ri##fn(RtFloat a, RtFloat b, RtFloat c, ...) {                                                  \
    SHL_VARARGS(c);                                                                                      \
    Ri##fn##V(a, b, c, SHL_PL);                                                                          \
  }                                                                                                      \
  RtVoid Ri##fn##V(RtFloat a, RtFloat b, RtFloat c, RtInt n, RtToken tokens[], RtPointer values[]) {     \
    Call(RequestId::fn).F(a).F(b).F(c).Params(n, tokens, values).Submit();                              \
  }
SHL_QUADRIC3(Cone)
SHL_QUADRIC3(Disk)
#undef SHL_QUADRIC3

RtVoid RiHyperboloid(RtPoint p1, RtPoint p2, RtFloat thetamax, ...) {
  SHL_VARARGS(thetamax);
  RiHyperboloidV(p1, p2, thetamax, SHL_PL);
}
RtVoid RiHyperboloidV(RtPoint p1, RtPoint p2, RtFloat thetamax, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::Hyperboloid)
      .F(p1[0]).F(p1[1]).F(p1[2]).F(p2[0]).F(p2[1]).F(p2[2]).F(thetamax)
      .Params(n, tokens, values)
      .Submit();
}
RtVoid RiTorus(RtFloat a, RtFloat b, RtFloat c, RtFloat d, RtFloat e, ...) {
  SHL_VARARGS(e);
  RiTorusV(a, b, c, d, e, SHL_PL);
}
RtVoid RiTorusV(RtFloat a, RtFloat b, RtFloat c, RtFloat d, RtFloat e, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::Torus).F(a).F(b).F(c).F(d).F(e).Params(n, tokens, values).Submit();
}
RtVoid RiPoints(RtInt npoints, ...) {
  SHL_VARARGS(npoints);
  RiPointsV(npoints, SHL_PL);
}
RtVoid RiPointsV(RtInt npoints, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::Points).Params(n, tokens, values, std::max(npoints, 0)).Submit();
}
RtVoid RiCurves(RtToken type, RtInt ncurves, RtInt nvertices[], RtToken wrap, ...) {
  SHL_VARARGS(wrap);
  RiCurvesV(type, ncurves, nvertices, wrap, SHL_PL);
}
RtVoid RiCurvesV(RtToken type, RtInt ncurves, RtInt nvertices[], RtToken wrap, RtInt n, RtToken tokens[],
                 RtPointer values[]) {
  Call(RequestId::Curves).S(type).Ia(nvertices, size_t(std::max(ncurves, 0))).S(wrap).Params(n, tokens, values).Submit();
}
RtVoid RiBlobby(RtInt nleaf, RtInt ncode, RtInt code[], RtInt nflt, RtFloat flt[], RtInt nstr, RtToken str[], ...) {
  SHL_VARARGS(str);
  RiBlobbyV(nleaf, ncode, code, nflt, flt, nstr, str, SHL_PL);
}
RtVoid RiBlobbyV(RtInt nleaf, RtInt ncode, RtInt code[], RtInt nflt, RtFloat flt[], RtInt nstr, RtToken str[],
                 RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::Blobby)
      .I(nleaf)
      .Ia(code, size_t(std::max(ncode, 0)))
      .Fa(ArgKind::FloatArray, flt, size_t(std::max(nflt, 0)))
      .Sa(str, size_t(std::max(nstr, 0)))
      .Params(n, tokens, values)
      .Submit();
}
RtVoid RiProcedural(RtPointer data, RtBound bound, RtProcSubdivFunc subdiv, RtProcFreeFunc freefunc) {
  // Only the three standard procedurals can be expressed as requests; their
  // data is an array of strings (1 for DelayedReadArchive, 2 otherwise).
  const char* name = subdiv == RiProcDelayedReadArchive ? "DelayedReadArchive"
                     : subdiv == RiProcRunProgram       ? "RunProgram"
                     : subdiv == RiProcDynamicLoad      ? "DynamicLoad"
                                                        : nullptr;
  if (!name && gCurrent && gCurrent->onProcedural) {
    // A DSO procedural's own functions: the renderer keeps them (and frees
    // the data) until it subdivides them.
    ProceduralHook hook = gCurrent->onProcedural;  // may start contexts of its own
    hook(data, bound, subdiv, freefunc);
    return;
  }
  Call c(RequestId::Procedural);
  if (!name) {
    c.Fail("only RiProcDelayedReadArchive, RiProcRunProgram and RiProcDynamicLoad are supported");
  } else {
    c.S(name).Sa(static_cast<const RtToken*>(data), subdiv == RiProcDelayedReadArchive ? 1 : 2)
        .Fa(ArgKind::Bound, bound, 6)
        .Submit();
  }
  if (freefunc) freefunc(data);
}

// ---- Textures ----
RtVoid RiMakeTexture(RtString pic, RtString tex, RtToken sw, RtToken tw, RtFilterFunc f, RtFloat swidth,
                     RtFloat twidth, ...) {
  SHL_VARARGS(twidth);
  RiMakeTextureV(pic, tex, sw, tw, f, swidth, twidth, SHL_PL);
}
RtVoid RiMakeTextureV(RtString pic, RtString tex, RtToken sw, RtToken tw, RtFilterFunc f, RtFloat swidth,
                      RtFloat twidth, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::MakeTexture).S(pic).S(tex).S(sw).S(tw).S(FilterName(f)).F(swidth).F(twidth)
      .Params(n, tokens, values).Submit();
}
RtVoid RiMakeBump(RtString pic, RtString tex, RtToken sw, RtToken tw, RtFilterFunc f, RtFloat swidth,
                  RtFloat twidth, ...) {
  SHL_VARARGS(twidth);
  RiMakeBumpV(pic, tex, sw, tw, f, swidth, twidth, SHL_PL);
}
RtVoid RiMakeBumpV(RtString pic, RtString tex, RtToken sw, RtToken tw, RtFilterFunc f, RtFloat swidth,
                   RtFloat twidth, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::MakeBump).S(pic).S(tex).S(sw).S(tw).S(FilterName(f)).F(swidth).F(twidth)
      .Params(n, tokens, values).Submit();
}
RtVoid RiMakeLatLongEnvironment(RtString pic, RtString tex, RtFilterFunc f, RtFloat sw, RtFloat tw, ...) {
  SHL_VARARGS(tw);
  RiMakeLatLongEnvironmentV(pic, tex, f, sw, tw, SHL_PL);
}
RtVoid RiMakeLatLongEnvironmentV(RtString pic, RtString tex, RtFilterFunc f, RtFloat sw, RtFloat tw, RtInt n,
                                 RtToken tokens[], RtPointer values[]) {
  Call(RequestId::MakeLatLongEnvironment).S(pic).S(tex).S(FilterName(f)).F(sw).F(tw).Params(n, tokens, values)
      .Submit();
}
RtVoid RiMakeCubeFaceEnvironment(RtString px, RtString nx, RtString py, RtString ny, RtString pz, RtString nz,
                                 RtString tex, RtFloat fov, RtFilterFunc f, RtFloat sw, RtFloat tw, ...) {
  SHL_VARARGS(tw);
  RiMakeCubeFaceEnvironmentV(px, nx, py, ny, pz, nz, tex, fov, f, sw, tw, SHL_PL);
}
RtVoid RiMakeCubeFaceEnvironmentV(RtString px, RtString nx, RtString py, RtString ny, RtString pz, RtString nz,
                                  RtString tex, RtFloat fov, RtFilterFunc f, RtFloat sw, RtFloat tw, RtInt n,
                                  RtToken tokens[], RtPointer values[]) {
  Call(RequestId::MakeCubeFaceEnvironment).S(px).S(nx).S(py).S(ny).S(pz).S(nz).S(tex).F(fov).S(FilterName(f))
      .F(sw).F(tw).Params(n, tokens, values).Submit();
}
RtVoid RiMakeShadow(RtString pic, RtString tex, ...) {
  SHL_VARARGS(tex);
  RiMakeShadowV(pic, tex, SHL_PL);
}
RtVoid RiMakeShadowV(RtString pic, RtString tex, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::MakeShadow).S(pic).S(tex).Params(n, tokens, values).Submit();
}
RtVoid RiMakeBrickMap(RtInt nptc, RtString ptcnames[], RtString bkm, ...) {
  SHL_VARARGS(bkm);
  RiMakeBrickMapV(nptc, ptcnames, bkm, SHL_PL);
}
RtVoid RiMakeBrickMapV(RtInt nptc, RtString ptcnames[], RtString bkm, RtInt n, RtToken tokens[], RtPointer values[]) {
  Call(RequestId::MakeBrickMap).Sa(ptcnames, size_t(std::max(nptc, 0))).S(bkm).Params(n, tokens, values).Submit();
}

}  // extern "C"
