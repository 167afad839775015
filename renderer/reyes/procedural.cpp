// Procedural primitives (RISpec 3.2 section 5.7), evaluated lazily: the
// request keeps its bound as a ProceduralPrimitive (procedural.h), and the
// first bucket its bound reaches runs it in the attribute and transform
// state of the request. DelayedReadArchive reads the archive into the front
// end that delivers the frame (so Declare'd names and the archive search
// path apply), RunProgram runs the program and reads the RIB it writes,
// DynamicLoad loads a DSO (dynamicload.h) whose Subdivide calls Ri*
// functions through a C API context lent to it.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <string>

#include "renderer/reyes/blurrate.h"
#include "renderer/reyes/displacement.h"
#include "renderer/reyes/dynamicload.h"
#include "renderer/reyes/procedural.h"
#include "renderer/reyes/rayscene.h"
#include "renderer/reyes/renderer.h"
#include "renderer/reyes/traceshadeops.h"
#include "renderer/ri/capi.h"
#include "renderer/ri/frontend.h"
#include "renderer/ri/requests.h"
#include "util/math.h"
#include "util/parallel.h"

namespace shl::reyes {
namespace {

constexpr int kMaxExpansionDepth = 32;
// What one RunProgram answer may be: bounded like any input.
constexpr size_t kMaxProgramOutput = size_t(1) << 31;

// Writes all of text to fd (false on a closed pipe).
bool WriteAll(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += size_t(n);
  }
  return true;
}

// Runs `program` through /bin/sh in `dir` with the RunProgram protocol:
// it reads "detail data\n" on its standard input and answers with RIB on
// its standard output, ended by a \377 byte (or by closing it). One request
// per run: its input is closed after the line. Returns the RIB, or an
// error naming what went wrong.
Expected<std::string> RunProgramOnce(const std::string& program, const std::string& dir, const std::string& request) {
  int toChild[2], fromChild[2];
  if (::pipe(toChild) != 0) return MakeError("cannot create a pipe");
  if (::pipe(fromChild) != 0) {
    ::close(toChild[0]), ::close(toChild[1]);
    return MakeError("cannot create a pipe");
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    for (int fd : {toChild[0], toChild[1], fromChild[0], fromChild[1]}) ::close(fd);
    return MakeError("cannot start a process");
  }
  if (pid == 0) {
    ::dup2(toChild[0], 0);
    ::dup2(fromChild[1], 1);
    for (int fd : {toChild[0], toChild[1], fromChild[0], fromChild[1]}) ::close(fd);
    if (!dir.empty() && ::chdir(dir.c_str()) != 0) ::_exit(127);
    ::execl("/bin/sh", "sh", "-c", program.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(toChild[0]);
  ::close(fromChild[1]);
  // A program that exits without reading must not kill the renderer.
  struct sigaction ignore = {}, previous = {};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGPIPE, &ignore, &previous);
  WriteAll(toChild[1], request);
  ::close(toChild[1]);
  ::sigaction(SIGPIPE, &previous, nullptr);
  std::string out;
  bool ended = false, tooLong = false;
  char buf[65536];
  while (!ended) {
    ssize_t n = ::read(fromChild[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    for (ssize_t k = 0; k < n; ++k)
      if (buf[k] == '\377') {
        n = k;
        ended = true;
        break;
      }
    out.append(buf, size_t(n));
    if (out.size() > kMaxProgramOutput) {
      tooLong = true;
      break;
    }
  }
  ::close(fromChild[0]);
  if (tooLong) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (tooLong) return MakeError("wrote more than " + std::to_string(kMaxProgramOutput) + " bytes");
  if (!ended && !(WIFEXITED(status) && WEXITSTATUS(status) == 0))
    return MakeError(WIFEXITED(status) && WEXITSTATUS(status) == 127 ? std::string("could not be run")
                     : WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                         : std::string("was killed by a signal"));
  return out;
}

std::string NumberText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

Box Union(Box a, const Box& b) {
  if (!b.Empty()) a.Add(b.lo), a.Add(b.hi);
  return a;
}

// Fills e.rangeBounds for the ranges [a, b) the splits of [a, b) make.
Box BuildRangeBounds(ProceduralExpansion& e, int a, int b) {
  if (b - a == 1) return e.pieceBounds[size_t(a)];
  const int mid = a + (b - a) / 2;
  const Box box = Union(BuildRangeBounds(e, a, mid), BuildRangeBounds(e, mid, b));
  e.rangeBounds[size_t(mid)] = box;
  return box;
}

// The name a warning gives a procedural.
std::string ProceduralName(const ProceduralCall& call) {
  return call.func.empty() ? std::string("RiProcedural (a DSO's own subdivide function)")
                           : "Procedural \"" + call.func + "\"";
}

}  // namespace

// The placeholder and the ranges of what it made --------------------------

const ProceduralPrimitive* AsUnexpandedProcedural(const Primitive& p) {
  if (!p.Aggregate()) return nullptr;
  const auto* proc = dynamic_cast<const ProceduralPrimitive*>(&p);
  return proc && proc->lo < 0 ? proc : nullptr;
}

Box ProceduralPrimitive::CameraBound() const {
  if (lo >= 0) return expansion->rangeBounds[size_t(lo + (hi - lo) / 2)];
  const ri::Bound& b = Call().bound;
  Box box;
  for (int k = 0; k < 8; ++k)
    box.Add(cameraFromObject.Point(DVec3(b[(k & 1) ? 1 : 0], b[(k & 2) ? 3 : 2], b[(k & 4) ? 5 : 4])));
  return box;
}

void ProceduralPrimitive::Expand() const {
  ProceduralExpansion& e = *expansion;
  std::call_once(e.once, [&] {
    e.made = e.expand(*this);
    const int n = int(e.made.size());
    e.pieceBounds.resize(size_t(n));
    for (int k = 0; k < n; ++k) e.pieceBounds[size_t(k)] = DisplacedBound(*e.made[size_t(k)]);
    e.rangeBounds.resize(size_t(n));
    if (n > 1) BuildRangeBounds(e, 0, n);
  });
}

// A range of one is its piece itself, handed over once: the split tree
// splits each node once.
void ProceduralPrimitive::AddRange(int a, int b, std::vector<std::unique_ptr<Primitive>>& out) const {
  if (b - a == 1) {
    if (std::unique_ptr<Primitive>& piece = expansion->made[size_t(a)]) out.push_back(std::move(piece));
    return;
  }
  auto range = std::make_unique<ProceduralPrimitive>();
  range->attributes = attributes;
  range->cameraFromObject = cameraFromObject;
  range->eyeSplits = eyeSplits;
  range->frameIndex = frameIndex;
  range->rayInstance = rayInstance;
  range->expansion = expansion;  // its bound holds its pieces' motion: no motion of its own
  range->lo = a, range->hi = b;
  out.push_back(std::move(range));
}

void ProceduralPrimitive::Split(bool, std::vector<std::unique_ptr<Primitive>>& out) const {
  if (lo >= 0) {
    const int mid = lo + (hi - lo) / 2;
    AddRange(lo, mid, out);
    AddRange(mid, hi, out);
    return;
  }
  Expand();
  const int n = int(expansion->made.size());
  if (n <= 2) {
    for (int k = 0; k < n; ++k) AddRange(k, k + 1, out);
  } else {
    AddRange(0, n / 2, out);
    AddRange(n / 2, n, out);
  }
}

// The request ---------------------------------------------------------------

void Renderer::Procedural(std::string_view subdivFunc, ri::Strings args, const ri::Bound& bound) {
  ProceduralCall call;
  call.func = std::string(subdivFunc);
  const std::string what = ProceduralName(call);
  if (config_.sandboxed) return Warn(what + ": not expanded in a sandboxed renderer, skipped");
  if (call.func != "DelayedReadArchive" && call.func != "RunProgram" && call.func != "DynamicLoad")
    return Warn(what + ": unknown procedural, skipped");
  if (args.empty() || (call.func != "DelayedReadArchive" && args.size() < 2))
    return Warn(what + ": needs " + (call.func == "DelayedReadArchive" ? "an archive name" : "a program and its data"));
  ri::Frontend* fe = Source();
  if (!fe) return Warn(what + ": no RIB front end to read into, skipped");
  if (expansionDepth_ >= kMaxExpansionDepth)
    return Warn(what + ": procedurals nested deeper than " + std::to_string(kMaxExpansionDepth) + ", skipped");
  call.args.assign(args.begin(), args.end());
  call.bound = bound;
  call.where = Where();
  call.depth = expansionDepth_;
  // Files are found now, with the search paths of the request.
  if (call.func == "DelayedReadArchive") {
    call.args[0] = fe->ResolveArchive(args[0], call.where.file);
    if (call.args[0].empty()) return Warn(what + ": archive \"" + std::string(args[0]) + "\" not found, skipped");
  } else if (call.func == "DynamicLoad") {
    call.args[0] = FindProceduralDso(args[0], ProceduralSearchPath());
    if (call.args[0].empty())
      return Warn(what + ": DSO \"" + std::string(args[0]) + "\" not found on the procedural search path, skipped");
  }
  AddProcedural(std::move(call));
}

// Option "searchpath" "procedural" (':'-separated; relative folders from
// the RIB's), then the RIB's folder.
std::vector<std::string> Renderer::ProceduralSearchPath() const {
  const std::string ribDir = config_.ribDir.empty() ? "." : config_.ribDir;
  std::vector<std::string> dirs;
  const auto& user = CurrentOptions().userOptions;
  if (auto it = user.find("searchpath:procedural"); it != user.end() && !it->second.s.empty()) {
    std::string_view sp = it->second.s[0];
    while (!sp.empty()) {
      const size_t colon = sp.find(':');
      const std::string dir(sp.substr(0, colon));
      sp = colon == std::string_view::npos ? std::string_view() : sp.substr(colon + 1);
      if (dir.empty() || dir == "&" || dir == "@") continue;
      dirs.push_back(dir[0] == '/' ? dir : ribDir + "/" + dir);
    }
  }
  dirs.push_back(ribDir);
  return dirs;
}

void Renderer::AddProcedural(ProceduralCall call) {
  // The keys of a motion block are primitives of one kind: a procedural
  // there is expanded at once, as ReadArchive is.
  if (InMotionBlock()) return ExpandHere(call);
  auto p = std::make_unique<ProceduralPrimitive>();
  p->expansion = std::make_shared<ProceduralExpansion>();
  p->expansion->call = std::move(call);
  p->expansion->expand = [this](const ProceduralPrimitive& placeholder) { return ExpandLazily(placeholder); };
  AddPrimitive(std::move(p));
}

// Running a procedural --------------------------------------------------------

// Runs call in the current state, its requests inside an attribute block
// (they see the attributes of the call and leave them unchanged).
void Renderer::ExpandHere(const ProceduralCall& call) {
  const std::string what = ProceduralName(call);
  ri::Frontend* fe = Source();
  if (!fe) return Warn(what + ": no RIB front end to read into, skipped");
  const double detail = RasterArea(call.bound);
  std::string rib;
  ProceduralDso dso;
  if (call.func == "RunProgram") {
    auto out = RunProgramOnce(call.args[0], config_.ribDir, NumberText(detail) + " " + call.args[1] + "\n");
    if (!out) return Warn(what + ": \"" + call.args[0] + "\" " + out.message() + ", skipped");
    rib = std::move(*out);
  } else if (call.func == "DynamicLoad") {
    auto loaded = LoadProceduralDso(call.args[0]);
    if (!loaded) return Warn(what + ": \"" + call.args[0] + "\" " + loaded.message() + ", skipped");
    dso = std::move(*loaded);
  }
  const int outerDepth = expansionDepth_;
  expansionDepth_ = call.depth + 1;
  AttributeBegin();
  if (call.func == "DelayedReadArchive") {
    fe->ParseFile(call.args[0], call.where);
  } else if (call.func == "RunProgram") {
    fe->ParseBuffer(rib, call.where.ToString() + ": RunProgram \"" + call.args[0] + "\"");
  } else if (call.func == "DynamicLoad") {
    RtPointer data = dso.convertParameters(call.args[1].c_str());
    SubdivideThroughCApi(*fe, dso.library, dso.subdivide, data, detail);
    dso.free(data);
  } else if (ProceduralFunctions* f = call.functions.get(); f && f->subdivide) {
    SubdivideThroughCApi(*fe, f->library, f->subdivide, f->data, detail);
    if (f->free) f->free(f->data);
    f->data = nullptr;
  }
  AttributeEnd();
  expansionDepth_ = outerDepth;
}

// A DSO's Subdivide with a C API context lent to it: its Ri* calls reach
// this renderer through fe; an RiProcedural with functions of its own
// becomes a lazy procedural like the others (the DSO stays loaded for it).
void Renderer::SubdivideThroughCApi(ri::Frontend& fe, const std::shared_ptr<void>& library,
                                    void (*subdivide)(void*, float), void* data, double detail) {
  auto onProcedural = [this, library](RtPointer d, const RtFloat b[6], RtProcSubdivFunc s, RtProcFreeFunc f) {
    ProceduralCall call;
    call.functions = std::make_shared<ProceduralFunctions>();
    call.functions->subdivide = s, call.functions->free = f, call.functions->data = d;
    call.functions->library = library;
    if (!s || !b) return Warn(ProceduralName(call) + ": no subdivide function or bound, skipped");
    if (expansionDepth_ >= kMaxExpansionDepth)
      return Warn(ProceduralName(call) + ": procedurals nested deeper than " + std::to_string(kMaxExpansionDepth) +
                  ", skipped");
    std::copy(b, b + 6, call.bound.begin());
    call.where = Where();
    call.depth = expansionDepth_;
    AddProcedural(std::move(call));
  };
  RtContextHandle context = ri::RiBeginBorrowed(*this, fe, onProcedural);
  subdivide(data, RtFloat(detail));
  ri::RiEndBorrowed(context);
}

// Runs a placeholder's procedural while the frame renders (from the bucket
// that reaches it first, on any worker): one at a time, in the state the
// request recorded (attributes, transform, motion, instance) instead of
// the renderer's, which is put back afterwards.
std::vector<std::unique_ptr<Primitive>> Renderer::ExpandLazily(const ProceduralPrimitive& p) {
  std::lock_guard<std::mutex> lock(expansionMutex_);
  ExpansionState state;
  state.attributes = {*p.attributes};
  state.transforms = {p.cameraFromObject};
  state.motion = {p.motion};
  state.shared = p.attributes;
  std::shared_ptr<const RayInstance> instance = p.rayInstance;
  std::vector<std::unique_ptr<Primitive>> made;
  std::vector<std::unique_ptr<Primitive>>* sink = &made;
  auto swapState = [&] {
    SwapExpansionState(state);
    std::swap(rayInstance_, instance);
    std::swap(expansionSink_, sink);
  };
  swapState();
  const SourceLocation* outerWhere = WhereSet();
  ri::Frontend* outerSource = Source();
  const bool outerRendering = expandingWhileRendering_;
  SetWhere(&p.Call().where);
  SetSource(frameSource_);
  expandingWhileRendering_ = true;
  // Isolated: this runs under expansionMutex_ and a split-tree node's
  // call_once, and what it makes may run parallel loops (Blobby's mesher).
  Isolated([&] { ExpandHere(p.Call()); });
  expandingWhileRendering_ = outerRendering;
  SetWhere(outerWhere);
  SetSource(outerSource);
  swapState();
  // What it made is part of the procedural: seeded with its frame index
  // (and split path); pieces with NaN or infinite points are dropped.
  // Their blur scales its ShadingRate as for the frame's own primitives
  // (blurrate.h), before any of them fixes a dicing rate.
  const reyes::Camera camera(CurrentOptions());
  size_t kept = 0, degenerate = 0;
  for (auto& piece : made) {
    const Box b = DisplacedBound(*piece);
    if (!IsFinite(b.lo) || !IsFinite(b.hi)) {
      ++degenerate;
      continue;
    }
    piece->frameIndex = p.frameIndex;
    if (!b.Empty()) piece->shadingRateScale = BlurShadingRateScale(CurrentOptions(), camera, *piece, b);
    made[kept++] = std::move(piece);
  }
  made.resize(kept);
  UnifyRateGroupScales(made);
  if (degenerate > 0) {
    SetWhere(&p.Call().where);
    Warn(ProceduralName(p.Call()) + ": " + std::to_string(degenerate) + " primitive(s) with NaN or infinite points skipped");
    SetWhere(outerWhere);
  }
  return made;
}

// Before the frame renders: the front end that delivers it (lazy
// procedurals read into it), and in a frame that traces rays, or has area
// lights, every procedural expanded now: rays may reach a procedural from
// anywhere, and the ray scene and the area lights' surfaces are built from
// the frame's primitives before the buckets start.
void Renderer::PrepareProcedurals() {
  frameSource_ = Source();
  std::vector<std::unique_ptr<Primitive>>& frame = FramePrimitives();
  auto hasProcedurals = [&] {
    return std::any_of(frame.begin(), frame.end(), [](const auto& p) { return AsUnexpandedProcedural(*p) != nullptr; });
  };
  if (!hasProcedurals()) return;
  const auto& lights = CurrentShading().lights;
  const bool areaLights = std::any_of(lights.begin(), lights.end(), [](const Light& l) { return l.area; });
  if (!areaLights && !FrameTraces(frame, lights) && !FrameTracesShadows(frame, lights)) return;
  for (int round = 0; round <= kMaxExpansionDepth && hasProcedurals(); ++round) {
    std::vector<std::unique_ptr<Primitive>> before = std::move(frame), prims;
    for (auto& p : before) {
      const ProceduralPrimitive* proc = AsUnexpandedProcedural(*p);
      if (!proc) {
        prims.push_back(std::move(p));
        continue;
      }
      for (auto& piece : ExpandLazily(*proc)) prims.push_back(std::move(piece));
    }
    frame = std::move(prims);
  }
}

// Requests that change what the frame is rendering with cannot come from a
// procedural run while it renders: one warning each, and they are dropped.
bool Renderer::RefusedWhileRendering(const ri::RiRequest& r) {
  using ri::RequestId;
  switch (r.id) {
    case RequestId::FrameBegin: case RequestId::FrameEnd: case RequestId::WorldBegin: case RequestId::WorldEnd:
    case RequestId::Format: case RequestId::FrameAspectRatio: case RequestId::ScreenWindow:
    case RequestId::CropWindow: case RequestId::Projection: case RequestId::Clipping: case RequestId::ClippingPlane:
    case RequestId::DepthOfField: case RequestId::Shutter: case RequestId::PixelVariance:
    case RequestId::PixelSamples: case RequestId::PixelFilter: case RequestId::Exposure: case RequestId::Imager:
    case RequestId::Quantize: case RequestId::Display: case RequestId::DisplayChannel: case RequestId::Hider:
    case RequestId::ColorSamples: case RequestId::RelativeDetail: case RequestId::Option: case RequestId::Camera:
    case RequestId::LightSource: case RequestId::AreaLightSource: case RequestId::CoordinateSystem:
    case RequestId::ScopedCoordinateSystem: case RequestId::MakeTexture: case RequestId::MakeBump:
    case RequestId::MakeLatLongEnvironment: case RequestId::MakeCubeFaceEnvironment: case RequestId::MakeShadow:
    case RequestId::MakeBrickMap: case RequestId::System: break;
    default: return false;
  }
  Warn(std::string(ri::RequestName(r.id)) +
       ": inside a procedural run while the frame renders, ignored (options, lights and coordinate systems "
       "must come before WorldEnd, outside procedurals)");
  return true;
}

}  // namespace shl::reyes
