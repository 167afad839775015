#include "renderer/ri/frontend.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "renderer/ri/parser.h"

namespace shl::ri {

namespace fs = std::filesystem;

namespace {

// Which End closes which Begin.
RequestId OpenerOf(RequestId end) {
  switch (end) {
    case RequestId::FrameEnd: return RequestId::FrameBegin;
    case RequestId::WorldEnd: return RequestId::WorldBegin;
    case RequestId::AttributeEnd: return RequestId::AttributeBegin;
    case RequestId::TransformEnd: return RequestId::TransformBegin;
    case RequestId::SolidEnd: return RequestId::SolidBegin;
    case RequestId::ObjectEnd: return RequestId::ObjectBegin;
    case RequestId::MotionEnd: return RequestId::MotionBegin;
    case RequestId::ArchiveEnd: return RequestId::ArchiveBegin;
    case RequestId::ResourceEnd: return RequestId::ResourceBegin;
    case RequestId::IfEnd: return RequestId::IfBegin;
    default: return RequestId::Count;
  }
}

bool IsOpener(RequestId id) {
  switch (id) {
    case RequestId::FrameBegin:
    case RequestId::WorldBegin:
    case RequestId::AttributeBegin:
    case RequestId::TransformBegin:
    case RequestId::SolidBegin:
    case RequestId::ObjectBegin:
    case RequestId::MotionBegin:
    case RequestId::ArchiveBegin:
    case RequestId::ResourceBegin:
    case RequestId::IfBegin: return true;
    default: return false;
  }
}

// Blocks that save the attribute state (and so the Basis steps).
bool SavesAttributes(RequestId id) {
  return id == RequestId::FrameBegin || id == RequestId::WorldBegin || id == RequestId::AttributeBegin;
}

size_t Sum(Ints v, bool* negative) {
  size_t s = 0;
  for (int x : v) {
    if (x < 0) *negative = true;
    else s += size_t(x);
  }
  return s;
}

size_t VertexCount(Ints vertices, bool* negative) {
  int m = -1;
  for (int x : vertices) {
    if (x < 0) *negative = true;
    m = std::max(m, x);
  }
  return size_t(m + 1);
}

// vertex / varying / facevarying counts of an indexed polygon mesh.
bool MeshCounts(Ints nverts, Ints verts, ClassCounts* c, std::string* why) {
  bool negative = false;
  size_t total = Sum(nverts, &negative);
  if (negative) return *why = "negative vertex count", false;
  if (total != verts.size())
    return *why = "the vertex counts sum to " + std::to_string(total) + " but " + std::to_string(verts.size()) +
                  " vertex indices are given",
           false;
  c->vertex = c->varying = VertexCount(verts, &negative);
  if (negative) return *why = "negative vertex index", false;
  c->faceVarying = total;
  return true;
}

// Vertices given by "P" (3 per point), "Pw" (4) or, for patches, "Pz" (1).
bool PositionCount(const ParamList& params, bool allowPz, size_t* n, std::string* why) {
  if (const Param* p = params.Find("P")) return *n = p->floats.size() / 3, true;
  if (const Param* p = params.Find("Pw")) return *n = p->floats.size() / 4, true;
  if (allowPz)
    if (const Param* p = params.Find("Pz")) return *n = p->floats.size(), true;
  *why = allowPz ? "requires \"P\", \"Pw\" or \"Pz\"" : "requires \"P\" or \"Pw\"";
  return false;
}

bool HasPositions(const ParamList& params, bool allowPz) {
  return params.Find("P") || params.Find("Pw") || (allowPz && params.Find("Pz"));
}

// Patches along one parametric direction of a patch mesh or a cubic curve.
bool Segments(int n, int step, bool cubic, bool periodic, size_t* segs, size_t* varying, std::string* why) {
  if (!cubic) {
    if (n < (periodic ? 1 : 2)) return *why = "too few vertices for a linear/bilinear segment", false;
    *segs = size_t(periodic ? n : n - 1);
  } else if (periodic) {
    if (n < 1 || n % step != 0)
      return *why = "periodic cubic: " + std::to_string(n) + " vertices is not a multiple of the basis step " +
                    std::to_string(step),
             false;
    *segs = size_t(n / step);
  } else {
    if (n < 4 || (n - 4) % step != 0)
      return *why = "cubic: " + std::to_string(n) + " vertices does not fit the basis step " + std::to_string(step) +
                    " (needs 4 + k*step)",
             false;
    *segs = size_t((n - 4) / step + 1);
  }
  *varying = periodic ? *segs : *segs + 1;
  return true;
}

bool Wrap(std::string_view w, bool* periodic, std::string* why) {
  if (w == "periodic") return *periodic = true, true;
  if (w == "nonperiodic") return *periodic = false, true;
  *why = "wrap must be \"periodic\" or \"nonperiodic\", not \"" + std::string(w) + "\"";
  return false;
}

bool Cubic(std::string_view type, const char* linear, const char* cubic, bool* isCubic, std::string* why) {
  if (type == linear) return *isCubic = false, true;
  if (type == cubic) return *isCubic = true, true;
  *why = "type must be \"" + std::string(linear) + "\" or \"" + std::string(cubic) + "\", not \"" +
         std::string(type) + "\"";
  return false;
}

}  // namespace

Frontend::Frontend(RiTarget& target, FrontendOptions options) : target_(target), options_(std::move(options)) {}
Frontend::~Frontend() = default;

Status Frontend::Result() const { return first_; }

void Frontend::Error(const SourceLocation& where, std::string_view request, std::string_view message) {
  ++errors_;
  std::string what = request.empty() ? std::string(message) : std::string(request) + ": " + std::string(message);
  if (first_.ok()) first_ = MakeError(where, what);
  if (options_.policy != ErrorPolicy::Ignore) {
    // A flood of errors (garbage input, 200000 unclosed blocks) would bury
    // the first ones, which are what a user needs: count the rest.
    if (options_.maxReportedErrors > 0 && reported_ >= options_.maxReportedErrors && !aborted_) {
      if (unreported_++ == 0) firstUnreported_ = where;
    } else {
      ++reported_;
      shl::Report(Severity::Error, where, what);
    }
  }
  if (options_.policy == ErrorPolicy::Abort) aborted_ = true;
}

void Frontend::Warn(const SourceLocation& where, std::string_view request, std::string_view message) {
  if (options_.policy == ErrorPolicy::Ignore) return;
  std::string what = request.empty() ? std::string(message) : std::string(request) + ": " + std::string(message);
  if (warned_.insert(what).second) shl::Report(Severity::Warning, where, what);
}

// An error after which nothing more is parsed: always printed, past the
// error limit too, since it says why the input was not read to the end.
void Frontend::Stop(const SourceLocation& where, std::string_view request, std::string_view message) {
  aborted_ = true;
  Error(where, request, message);
}

void Frontend::Comment(bool structural, std::string_view text, const SourceLocation& where) {
  if (!options_.keepComments) return;
  RiRequest r;
  r.id = RequestId::ArchiveRecord;
  r.args.resize(2);
  r.args[0].kind = r.args[1].kind = ArgKind::String;
  r.args[0].s = structural ? "structure" : "comment";
  r.args[1].s.assign(text);
  Submit(r, where);
}

bool Frontend::Counts(const RiRequest& r, ClassCounts* c, std::string* why) const {
  *c = ClassCounts{};
  const auto& a = r.args;
  const ParamList& params = r.params;
  bool negative = false;
  auto quadric = [&] {
    c->uniform = 1, c->varying = c->vertex = c->faceVarying = 4;
    return true;
  };
  switch (r.id) {
    case RequestId::Sphere:
    case RequestId::Cone:
    case RequestId::Cylinder:
    case RequestId::Hyperboloid:
    case RequestId::Paraboloid:
    case RequestId::Disk:
    case RequestId::Torus: return quadric();
    case RequestId::Polygon:
    case RequestId::Points: {
      size_t n;
      if (!PositionCount(params, false, &n, why)) return false;
      for (const char* pos : {"P", "Pw"})
        if (const Param* p = params.Find(pos); p && p->floats.size() % size_t(Components(p->decl.type)) != 0)
          return *why = "parameter \"" + p->name + "\" has " + std::to_string(p->floats.size()) +
                        " values, not whole " + std::string(ParamTypeName(p->decl.type)) + "s",
                 false;
      c->uniform = 1, c->varying = c->vertex = c->faceVarying = n;
      return true;
    }
    case RequestId::GeneralPolygon: {
      size_t n = Sum(a[0].ints, &negative);
      if (negative) return *why = "negative loop vertex count", false;
      c->uniform = 1, c->varying = c->vertex = c->faceVarying = n;
      return true;
    }
    case RequestId::PointsPolygons:
    case RequestId::SubdivisionMesh: {
      size_t at = r.id == RequestId::SubdivisionMesh ? 1 : 0;
      Ints nverts = a[at].ints, verts = a[at + 1].ints;
      if (!MeshCounts(nverts, verts, c, why)) return false;
      c->uniform = nverts.size();
      if (r.id == RequestId::SubdivisionMesh) {
        // tags, nargs (2 per tag: integer and float argument counts), intargs, floatargs
        size_t ntags = a[3].strings.size();
        Ints nargs = a[4].ints;
        if (nargs.size() != 2 * ntags)
          return *why = std::to_string(ntags) + " tags need " + std::to_string(2 * ntags) + " argument counts, got " +
                        std::to_string(nargs.size()),
                 false;
        size_t ni = 0, nf = 0;
        for (size_t k = 0; k < ntags; ++k) {
          if (nargs[2 * k] < 0 || nargs[2 * k + 1] < 0) return *why = "negative tag argument count", false;
          ni += size_t(nargs[2 * k]), nf += size_t(nargs[2 * k + 1]);
        }
        if (ni != a[5].ints.size() || nf != a[6].floats.size())
          return *why = "tag arguments: expected " + std::to_string(ni) + " integers and " + std::to_string(nf) +
                        " floats, got " + std::to_string(a[5].ints.size()) + " and " +
                        std::to_string(a[6].floats.size()),
                 false;
      }
      return true;
    }
    case RequestId::PointsGeneralPolygons: {
      Ints nloops = a[0].ints, nverts = a[1].ints, verts = a[2].ints;
      size_t loops = Sum(nloops, &negative);
      if (negative) return *why = "negative loop count", false;
      if (loops != nverts.size())
        return *why = "the loop counts sum to " + std::to_string(loops) + " but " + std::to_string(nverts.size()) +
                      " loop vertex counts are given",
               false;
      if (!MeshCounts(nverts, verts, c, why)) return false;
      c->uniform = nloops.size();
      return true;
    }
    case RequestId::Patch: {
      bool cubic;
      if (!Cubic(a[0].s, "bilinear", "bicubic", &cubic, why)) return false;
      c->uniform = 1, c->varying = c->faceVarying = 4, c->vertex = cubic ? 16 : 4;
      return true;
    }
    case RequestId::PatchMesh: {
      bool cubic, uPeriodic, vPeriodic;
      if (!Cubic(a[0].s, "bilinear", "bicubic", &cubic, why) || !Wrap(a[2].s, &uPeriodic, why) ||
          !Wrap(a[4].s, &vPeriodic, why))
        return false;
      size_t us, uv, vs, vv;
      if (!Segments(a[1].i, steps_.back().u, cubic, uPeriodic, &us, &uv, why) ||
          !Segments(a[3].i, steps_.back().v, cubic, vPeriodic, &vs, &vv, why))
        return false;
      c->uniform = us * vs, c->varying = c->faceVarying = uv * vv, c->vertex = size_t(a[1].i) * size_t(a[3].i);
      return true;
    }
    case RequestId::NuPatch: {
      int nu = a[0].i, uo = a[1].i, nv = a[5].i, vo = a[6].i;
      if (uo < 1 || vo < 1 || nu < uo || nv < vo) return *why = "needs order >= 1 and at least order vertices", false;
      if (a[2].floats.size() != size_t(nu + uo) || a[7].floats.size() != size_t(nv + vo))
        return *why = "knot vectors need nu+uorder and nv+vorder values", false;
      size_t su = size_t(nu - uo + 1), sv = size_t(nv - vo + 1);
      c->uniform = su * sv, c->varying = c->faceVarying = (su + 1) * (sv + 1), c->vertex = size_t(nu) * size_t(nv);
      return true;
    }
    case RequestId::Curves: {
      bool cubic, periodic;
      if (!Cubic(a[0].s, "linear", "cubic", &cubic, why) || !Wrap(a[2].s, &periodic, why)) return false;
      size_t vertex = 0, varying = 0;
      for (int n : a[1].ints) {
        size_t segs, var;
        if (!Segments(n, steps_.back().v, cubic, periodic, &segs, &var, why)) return false;
        vertex += size_t(n), varying += var;
      }
      c->uniform = a[1].ints.size(), c->vertex = vertex, c->varying = c->faceVarying = varying;
      return true;
    }
    case RequestId::Blobby: {
      if (a[0].i < 0) return *why = "negative leaf count", false;
      c->uniform = 1, c->varying = c->vertex = c->faceVarying = size_t(a[0].i);
      return true;
    }
    default: return true;
  }
}

namespace {

// The RIB lexer refuses non-finite numbers where it reads them; this
// catches those of other sources (the C API) before a target sees them.
bool AllFinite(const RiRequest& r, std::string* why) {
  auto bad = [&](std::string what, float v) {
    *why = what + " is " + (std::isnan(v) ? "nan" : "infinite");
    return false;
  };
  for (size_t k = 0; k < r.args.size(); ++k) {
    const RiArg& a = r.args[k];
    if (a.kind == ArgKind::Float && !std::isfinite(a.f)) return bad("argument " + std::to_string(k + 1), a.f);
    for (size_t i = 0; i < a.floats.size(); ++i)
      if (!std::isfinite(a.floats[i]))
        return bad("value " + std::to_string(i) + " of argument " + std::to_string(k + 1), a.floats[i]);
  }
  for (const Param& p : r.params)
    for (size_t i = 0; i < p.floats.size(); ++i)
      if (!std::isfinite(p.floats[i]))
        return bad("value " + std::to_string(i) + " of parameter \"" + p.name + "\"", p.floats[i]);
  return true;
}

}  // namespace

bool Frontend::Validate(const RiRequest& r, std::string* why) {
  if (!AllFinite(r, why)) return false;
  switch (r.id) {
    case RequestId::Color:
    case RequestId::Opacity:
      if (r.args[0].floats.size() != size_t(nColor_))
        return *why = "expected " + std::to_string(nColor_) + " color components, found " +
                      std::to_string(r.args[0].floats.size()),
               false;
      break;
    case RequestId::ColorSamples: {
      size_t n = r.args[0].floats.size();
      if (n == 0 || n % 3 != 0 || r.args[1].floats.size() != n)
        return *why = "both matrices need 3*n values (n samples)", false;
      break;
    }
    case RequestId::Basis:
      if (r.args[1].i < 1 || r.args[3].i < 1) return *why = "basis steps must be positive", false;
      break;
    case RequestId::Declare: {
      std::string reason;
      if (!ParseDeclaration(r.args[1].s, false, nullptr, &reason)) return *why = reason, false;
      if (r.args[0].s.empty()) return *why = "empty name", false;
      break;
    }
    case RequestId::ErrorHandler:
      if (r.args[0].s != "ignore" && r.args[0].s != "print" && r.args[0].s != "abort")
        return *why = "unknown error handler \"" + r.args[0].s + "\"", false;
      break;
    case RequestId::Procedural:
      if (r.args[0].s == "DelayedReadArchive" && r.args[1].strings.size() != 1)
        return *why = "DelayedReadArchive takes one archive name", false;
      break;
    default: break;
  }
  ClassCounts counts;
  if (!Counts(r, &counts, why)) return false;
  switch (r.id) {
    case RequestId::PointsPolygons:
    case RequestId::PointsGeneralPolygons:
    case RequestId::GeneralPolygon:
    case RequestId::SubdivisionMesh:
    case RequestId::NuPatch:
    case RequestId::Curves:
      if (!HasPositions(r.params, false)) return *why = "requires \"P\" or \"Pw\"", false;
      break;
    case RequestId::Patch:
    case RequestId::PatchMesh:
      if (!HasPositions(r.params, true)) return *why = "requires \"P\", \"Pw\" or \"Pz\"", false;
      break;
    default: break;
  }
  std::string bad = CheckParamSizes(r.params, counts, nColor_);
  if (!bad.empty()) return *why = bad, false;
  return true;
}

bool Frontend::CheckBlocks(const RiRequest& r, const SourceLocation& where) {
  std::string_view name = RequestName(r.id);
  if (IsOpener(r.id)) {
    if (int(blocks_.size()) >= options_.maxBlockDepth) {
      Error(where, name, "blocks nested deeper than " + std::to_string(options_.maxBlockDepth));
      return false;
    }
    if (r.id == RequestId::WorldBegin || r.id == RequestId::FrameBegin)
      for (const Block& b : blocks_)
        if (b.opener == r.id) {
          Error(where, name, "nested inside the " + std::string(name) + " at " + b.where.ToString());
          return false;
        }
    blocks_.push_back({r.id, where});
    if (SavesAttributes(r.id)) steps_.push_back(steps_.back());
    return true;
  }
  RequestId opener = OpenerOf(r.id);
  if (opener == RequestId::Count) return true;
  if (blocks_.empty()) {
    Error(where, name, "without " + std::string(RequestName(opener)));
    return false;
  }
  if (blocks_.back().opener != opener) {
    Error(where, name,
          "closes the " + std::string(RequestName(blocks_.back().opener)) + " at " + blocks_.back().where.ToString());
    return false;
  }
  blocks_.pop_back();
  if (SavesAttributes(opener) && steps_.size() > 1) steps_.pop_back();
  return true;
}

// RISpec: a motion block holds one request per time, all of the same kind.
bool Frontend::CheckMotion(const RiRequest& r, const SourceLocation& where) {
  std::string_view name = RequestName(r.id);
  bool inMotion = !blocks_.empty() && blocks_.back().opener == RequestId::MotionBegin;
  if (r.id == RequestId::MotionBegin) {
    if (inMotion) return Error(where, name, "nested motion block"), false;
    if (r.args[0].floats.empty()) return Error(where, name, "needs at least one time"), false;
    motionTimes_ = r.args[0].floats.size(), motionCount_ = 0, motionRequest_ = RequestId::Count;
    return true;
  }
  if (!inMotion || r.id == RequestId::ArchiveRecord) return true;
  if (r.id == RequestId::MotionEnd) {
    // Reported, but still delivered so the target's blocks stay balanced.
    if (motionCount_ != motionTimes_)
      Error(where, name, std::to_string(motionTimes_) + " times but " + std::to_string(motionCount_) + " requests");
    return true;
  }
  if (motionRequest_ != RequestId::Count && r.id != motionRequest_)
    return Error(where, name, "differs from the " + std::string(RequestName(motionRequest_)) +
                                  " earlier in this motion block"),
           false;
  if (motionCount_ == motionTimes_)
    return Error(where, name, "more requests than the " + std::to_string(motionTimes_) + " motion times"), false;
  motionRequest_ = r.id;
  ++motionCount_;
  return true;
}

void Frontend::ApplyState(const RiRequest& r) {
  switch (r.id) {
    case RequestId::Declare:
      dict_.Declare(r.args[0].s, *ParseDeclaration(r.args[1].s, false, nullptr, nullptr));
      break;
    case RequestId::ColorSamples: nColor_ = int(r.args[0].floats.size() / 3); break;
    case RequestId::Basis: steps_.back() = {r.args[1].i, r.args[3].i}; break;
    case RequestId::ErrorHandler:
      options_.policy = r.args[0].s == "ignore" ? ErrorPolicy::Ignore
                        : r.args[0].s == "abort" ? ErrorPolicy::Abort
                                                 : ErrorPolicy::Print;
      break;
    case RequestId::Option:
      if (r.args[0].s == "searchpath")
        if (const Param* p = r.params.Find("archive"); p && !p->strings.empty()) {
          // '&' stands for the previous path.
          std::string v = p->strings[0], out;
          for (char ch : v) {
            if (ch == '&') out += archiveSearchPath_;
            else out += ch;
          }
          archiveSearchPath_ = out;
        }
      break;
    default: break;
  }
}

void Frontend::DeliverNow(const RiRequest& r, const SourceLocation& where) {
  // Restored afterwards: a target may parse more RIB into this frontend
  // from inside a request (a procedural), which delivers requests of its own.
  const SourceLocation* outerWhere = target_.WhereSet();
  Frontend* outerSource = target_.Source();
  target_.SetWhere(&where);
  target_.SetSource(this);
  Deliver(target_, r);
  target_.SetWhere(outerWhere);
  target_.SetSource(outerSource);
}

bool Frontend::CountExpanded(const RiRequest& r) {
  size_t values = r.params.size();
  // A scalar argument (or an empty array) counts as one value.
  for (const RiArg& a : r.args) values += std::max<size_t>(1, a.floats.size() + a.ints.size() + a.strings.size());
  for (const Param& p : r.params) values += p.Size();
  expanded_ += 1 + values;
  if (expanded_ <= options_.maxExpandedValues) return true;
  std::string what = "archive expansion exceeds " + std::to_string(options_.maxExpandedValues) +
                     " requests plus values (--max-expanded raises the limit)";
  if (archiveCalls_.size() > 1) what += "; expanding the ReadArchive at " + archiveCalls_.front().ToString();
  Stop(archiveCalls_.back(), "ReadArchive", what);
  return false;
}

void Frontend::Submit(const RiRequest& r, const SourceLocation& where) {
  if (aborted_) return;
  // Inside ReadArchive: what the expansion delivers is budgeted.
  if (!archiveCalls_.empty() && !CountExpanded(r)) return;
  std::string_view name = RequestName(r.id);
  if (recording_) {
    // Inside an inline archive definition that we expand later: keep the
    // request (declarations take effect now, so later lines parse).
    if (r.id == RequestId::ArchiveBegin) ++recordDepth_;
    if (r.id == RequestId::ArchiveEnd && --recordDepth_ == 0) {
      inlineArchives_[recordingName_] = std::move(recording_);
      recording_ = nullptr;
      return;
    }
    if (r.id == RequestId::Declare) {
      std::string why;
      if (!Validate(r, &why)) return Error(where, name, why);
      ApplyState(r);
    }
    recording_->requests.push_back({r, where});
    return;
  }
  std::string why;
  if (!Validate(r, &why)) return Error(where, name, why);

  if (options_.expandArchives) {
    if (r.id == RequestId::ArchiveBegin) {
      recording_ = std::make_shared<ArchiveBody>();
      recordingName_ = r.args[0].s;
      recordDepth_ = 1;
      return;
    }
    if (r.id == RequestId::ReadArchive) return ReadArchive(r.args[0].s, where);
  }
  if (options_.expandDelayedReadArchive && r.id == RequestId::Procedural && r.args[0].s == "DelayedReadArchive")
    return ReadArchive(r.args[1].strings[0], where);
  if (!CheckMotion(r, where) || !CheckBlocks(r, where)) return;
  ApplyState(r);
  DeliverNow(r, where);
}

void Frontend::Finish() {
  if (recording_) {
    recording_ = nullptr;
    Error(SourceLocation{}, "ArchiveBegin", "inline archive not closed by ArchiveEnd");
  }
  // After a stop the input was not read to its end: its open blocks say nothing.
  if (aborted_) blocks_.clear();
  // The innermost few are what a user needs to see.
  int shown = 0;
  for (auto it = blocks_.rbegin(); it != blocks_.rend() && shown < 8; ++it, ++shown)
    Error(it->where, RequestName(it->opener), "block not closed at the end of the input");
  if (blocks_.size() > size_t(shown))
    Error(blocks_.front().where, RequestName(blocks_.front().opener),
          "and " + std::to_string(blocks_.size() - size_t(shown)) + " more blocks not closed");
  blocks_.clear();
  if (unreported_ > 0)
    shl::Report(Severity::Error, firstUnreported_,
                "and " + std::to_string(unreported_) + " more error(s) from here on, not shown (only the first " +
                    std::to_string(options_.maxReportedErrors) + " are)");
  unreported_ = 0;
}

std::string Frontend::ResolveArchive(std::string_view name, const std::string& includingFile) const {
  std::error_code ec;
  fs::path p{std::string(name)};
  auto usable = [&](const fs::path& q) { return fs::is_regular_file(q, ec); };
  if (p.is_absolute()) return usable(p) ? p.string() : std::string();
  if (!includingFile.empty()) {
    fs::path beside = fs::path(includingFile).parent_path() / p;
    if (usable(beside)) return beside.string();
  }
  std::string_view sp = archiveSearchPath_;
  while (!sp.empty()) {
    size_t colon = sp.find(':');
    std::string_view dir = sp.substr(0, colon);
    sp = colon == std::string_view::npos ? std::string_view() : sp.substr(colon + 1);
    if (dir.empty()) continue;
    fs::path q = fs::path(std::string(dir)) / p;
    if (usable(q)) return q.string();
  }
  if (includingFile.empty() && usable(p)) return p.string();
  return {};
}

void Frontend::ReadArchive(const std::string& name, const SourceLocation& where) {
  // Deeper nesting is a broken (or hostile) file: reading on would repeat
  // the error for every call at that depth.
  if (int(archiveStack_.size()) >= options_.maxArchiveDepth)
    return Stop(where, "ReadArchive", "archives nested deeper than " + std::to_string(options_.maxArchiveDepth));
  if (auto it = inlineArchives_.find(name); it != inlineArchives_.end()) {
    std::string key = "inline:" + name;
    if (std::find(archiveStack_.begin(), archiveStack_.end(), key) != archiveStack_.end())
      return Error(where, "ReadArchive", "archive \"" + name + "\" reads itself");
    std::shared_ptr<const ArchiveBody> body = it->second;  // survives a redefinition during the replay
    archiveStack_.push_back(key);
    archiveCalls_.push_back(where);
    for (const Recorded& rec : body->requests) {
      if (aborted_) break;
      Submit(rec.request, rec.where);
    }
    archiveCalls_.pop_back();
    archiveStack_.pop_back();
    return;
  }
  if (!options_.allowFiles) return Error(where, "ReadArchive", "archive \"" + name + "\" not found (file access disabled)");
  std::string path = ResolveArchive(name, where.file);
  if (path.empty()) return Error(where, "ReadArchive", "archive \"" + name + "\" not found");
  if (path == "-") path = "./-";  // a file of that name, not standard input
  archiveCalls_.push_back(where);
  ParseFile(path, where);
  archiveCalls_.pop_back();
}

void Frontend::ParseFile(const std::string& path, const SourceLocation& from) {
  bool standardInput = path == "-";
  std::string name = standardInput ? "<stdin>" : path;
  std::error_code ec;
  std::string key = standardInput ? name : fs::weakly_canonical(path, ec).string();
  if (ec) key = path;
  if (std::find(archiveStack_.begin(), archiveStack_.end(), key) != archiveStack_.end())
    return Error(from, "ReadArchive", "recursion: \"" + path + "\" is already being read");
  auto source = OpenRibSource(path);
  if (!source) {
    if (!from.Known()) return Error(SourceLocation{}, {}, source.message());
    return Error(from, "ReadArchive", source.message());
  }
  archiveStack_.push_back(key);
  Lexer lexer(std::move(*source), name, options_.maxFileBytes);
  ParseRib(lexer, *this);
  archiveStack_.pop_back();
}

void Frontend::ParseBuffer(std::string_view bytes, const std::string& name) {
  if (IsGzip(bytes)) {
    Lexer lexer(BufferSource(bytes), name, options_.maxFileBytes);
    ParseRib(lexer, *this);
    return;
  }
  Lexer lexer(bytes, name);
  ParseRib(lexer, *this);
}

}  // namespace shl::ri
