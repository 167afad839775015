#include "renderer/sl/bake3d.h"

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "brickmap/brickmap.h"
#include "ptc/ptclookup.h"
#include "renderer/sl/services.h"
#include "renderer/sl/vmstate.h"

namespace shl::sl {

// ---- the registry ----------------------------------------------------------

BakeRegistry& BakeRegistry::Global() {
  static BakeRegistry* registry = new BakeRegistry;  // outlives every static user
  return *registry;
}

Status BakeRegistry::Append(const std::string& file, const PtcHeader& header, const Vec3* positions,
                            const Vec3* normals, const float* radii, const float* data, size_t count) {
  for (size_t i = 0; i < count; ++i) {
    if (!std::isfinite(positions[i].x) || !std::isfinite(positions[i].y) || !std::isfinite(positions[i].z) ||
        !std::isfinite(radii[i]))
      return Error{file + ": non-finite position or radius"};
  }
  Piece piece;
  piece.positions.assign(positions, positions + count);
  if (normals) piece.normals.assign(normals, normals + count);
  else piece.normals.assign(count, Vec3(0));
  piece.radii.assign(radii, radii + count);
  piece.data.assign(data, data + count * size_t(header.datasize));
  std::lock_guard<std::mutex> lock(mutex_);
  auto [it, fresh] = files_.try_emplace(file);
  PendingFile& pending = it->second;
  if (fresh) {
    pending.header = header;
  } else if (!pending.header.SameVariables(header)) {
    std::string a, b;
    for (const auto& v : pending.header.variables) a += (a.empty() ? "" : ", ") + std::string(PtcTypeName(v.type)) + " " + v.name;
    for (const auto& v : header.variables) b += (b.empty() ? "" : ", ") + std::string(PtcTypeName(v.type)) + " " + v.name;
    return Error{file + ": channels (" + b + ") differ from the earlier bake's (" + a + ")"};
  }
  pending.points += count;
  if (count > 0) pending.pieces.push_back(std::move(piece));
  return {};
}

namespace {

// -1, 0, 1 as the bytes of two float arrays compare (a total order, NaN
// and -0 included, that does not depend on which thread baked first).
template <typename T>
int CompareBytes(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return a.size() < b.size() ? -1 : 1;
  const int c = a.empty() ? 0 : std::memcmp(a.data(), b.data(), a.size() * sizeof(T));
  return c < 0 ? -1 : c > 0 ? 1 : 0;
}

}  // namespace

bool BakeRegistry::PieceBefore(const Piece& a, const Piece& b) {
  // Mostly the first positions decide; whole pieces break ties.
  if (!a.positions.empty() && !b.positions.empty())
    if (const int c = std::memcmp(&a.positions[0], &b.positions[0], sizeof(Vec3)); c != 0) return c < 0;
  for (int c : {CompareBytes(a.positions, b.positions), CompareBytes(a.normals, b.normals),
                CompareBytes(a.radii, b.radii), CompareBytes(a.data, b.data)})
    if (c != 0) return c < 0;
  return false;
}

Status BakeRegistry::Write(const std::string& path, PendingFile& file, const PtcWriteOptions& options) {
  // Grids finish in any order on several threads: the pieces are written
  // in an order of their own content, so a bake is the same file for any
  // --threads and run.
  std::sort(file.pieces.begin(), file.pieces.end(), PieceBefore);
  Expected<PtcWriter> w = PtcWriter::Create(path, file.header, options);
  if (!w) return w.status();
  const size_t stride = size_t(file.header.datasize);
  for (const Piece& p : file.pieces)
    for (size_t i = 0; i < p.radii.size(); ++i)
      if (Status s = w->WritePoint(&p.positions[i].x, &p.normals[i].x, p.radii[i], p.data.data() + i * stride); !s)
        return s;
  return w->Finish();
}

Status BakeRegistry::Flush(const PtcWriteOptions& options) {
  std::map<std::string, PendingFile> files;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    files.swap(files_);
  }
  std::string errors;
  for (auto& [path, pending] : files) {
    if (Status s = Write(path, pending, options); !s)
      errors += (errors.empty() ? "" : "; ") + s.message();
  }
  ForgetTexture3dFiles();  // the files just written may have been read before
  if (!errors.empty()) return Error{errors};
  return {};
}

void BakeRegistry::Discard() {
  std::lock_guard<std::mutex> lock(mutex_);
  files_.clear();
}

std::vector<std::string> BakeRegistry::PendingFiles() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> names;
  for (const auto& f : files_) names.push_back(f.first);
  return names;
}

size_t BakeRegistry::PendingPoints(const std::string& file) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = files_.find(file);
  return it == files_.end() ? 0 : it->second.points;
}

// ---- bake3d ----------------------------------------------------------------

namespace {

bool ToPtcType(BaseType t, PtcType& out) {
  switch (t) {
    case BaseType::Float: out = PtcType::Float; return true;
    case BaseType::Color: out = PtcType::Color; return true;
    case BaseType::Point: out = PtcType::Point; return true;
    case BaseType::Vector: out = PtcType::Vector; return true;
    case BaseType::Normal: out = PtcType::Normal; return true;
    case BaseType::Matrix: out = PtcType::Matrix; return true;
    default: return false;
  }
}

std::vector<std::string> SplitChannels(const std::string& list) {
  std::vector<std::string> names;
  std::string cur;
  auto push = [&] {
    size_t b = cur.find_first_not_of(" \t"), e = cur.find_last_not_of(" \t");
    if (b != std::string::npos) names.push_back(cur.substr(b, e - b + 1));
    cur.clear();
  };
  for (char ch : list) {
    if (ch == ',') push();
    else cur += ch;
  }
  push();
  return names;
}

const std::vector<std::string> kBakeOptions = {"radius", "coordsystem", "interpolate"};

bool IsBakeOption(const std::string& name) {
  return std::find(kBakeOptions.begin(), kBakeOptions.end(), name) != kBakeOptions.end();
}

}  // namespace

void Bake3dBuiltin(CallContext& c, ArgRef* a, int count) {
  const std::string fn = "bake3d";
  ForPoints(c, a[0], [&](int i) { SetF(a[0], i, 0.f); });
  if (!a[1].s || !a[2].s) {
    c.error = "file name and channel list must be strings";
    return;
  }
  const std::string file = a[1].s[0];
  CallOptions opts(a, count, 4);
  const ArgRef* radiusArg = opts.Find("radius");
  if (radiusArg && (radiusArg->type != BaseType::Float || radiusArg->len >= 0)) {
    c.error = "option \"radius\" takes a float";
    return;
  }
  const bool namedSpace = opts.Find("coordsystem") != nullptr;
  const std::string space = opts.String(c, fn, "coordsystem", "world");
  const bool interpolate = opts.Float(c, fn, "interpolate", 0, 0) != 0;
  if (!c.error.empty()) return;
  if (file.empty()) return;  // PRMan bakes nothing without a file name

  // The channels, in the order of the display channel list (or of the call).
  struct Value {
    std::string name;
    const ArgRef* arg;
    int comps;
  };
  std::vector<Value> values;
  for (const CallOption& o : opts.all()) {
    if (IsBakeOption(o.name)) continue;
    PtcType t = PtcType::Float;
    if (o.value->len >= 0 || !ToPtcType(o.value->type, t)) {
      c.error = "channel \"" + o.name + "\" must be a float, colour, point, vector, normal or matrix (not " +
                (o.value->len >= 0 ? "an array" : "a string") + ")";
      return;
    }
    values.push_back({o.name, o.value, Components(o.value->type)});
  }
  std::vector<std::string> order = SplitChannels(a[2].s[0]);
  const auto inCall = [&](const std::string& name) {
    return std::any_of(values.begin(), values.end(), [&](const Value& v) { return v.name == name; });
  };
  if (!order.empty() && !values.empty() && std::none_of(order.begin(), order.end(), inCall)) {
    // Aqsis' examples pass a display mode ("rgba") where PRMan wants channel
    // names; Aqsis bakes what the call passes, and so do we, saying so once.
    std::string passed;
    for (const Value& v : values) passed += (passed.empty() ? "" : ",") + v.name;
    WarnOnce("bake3d-channels:" + file + ":" + a[2].s[0],
             "bake3d: " + file + ": no value in the call is named by the channel list \"" + a[2].s[0] +
                 "\"; baking the call's values \"" + passed + "\"");
    order.clear();
  }
  if (order.empty())
    for (const Value& v : values) order.push_back(v.name);
  PtcHeader header;
  std::vector<const Value*> chosen;
  for (const std::string& name : order) {
    const Value* found = nullptr;
    for (const Value& v : values)
      if (v.name == name) found = &v;
    if (!found) {
      c.error = "display channel \"" + name + "\" has no value in the call";
      return;
    }
    PtcType t = PtcType::Float;
    ToPtcType(found->arg->type, t);
    if (Status s = header.AddVariable(t, name); !s) {
      c.error = s.message();
      return;
    }
    chosen.push_back(found);
  }
  Matrix16 toSpace, worldToCurrent;
  if (!CurrentToSpace(c, fn, space, namedSpace, toSpace)) return;
  if (c.state && c.state->SpaceMatrix("world", worldToCurrent))
    std::memcpy(header.world2eye.data(), worldToCurrent.m, sizeof(worldToCurrent.m));
  Matrix16 normalInverse;
  MatInverse(toSpace, normalInverse);

  const ArgRef& P = a[3];
  const ArgRef& N = a[4];
  std::vector<Vec3> pos, nrm;
  std::vector<float> rad, data;
  auto valuesAt = [&](int i, float w) {  // adds w * the channel values of point i
    size_t base = data.size() - size_t(header.datasize);
    int k = 0;
    for (const Value* v : chosen)
      for (int q = 0; q < v->comps; ++q, ++k) data[base + size_t(k)] += w * v->arg->f[size_t(i) * v->arg->stride + q];
  };
  auto emit = [&](const Vec3& p, const Vec3& n, float r) {
    pos.push_back(TransformPoint(toSpace, p));
    Vec3 nn = TransformNormal(normalInverse, n);
    float len = glm::length(nn);
    nrm.push_back(len > 0 ? nn / len : Vec3(0));
    rad.push_back(r);
    data.resize(data.size() + size_t(header.datasize), 0.f);
  };
  const bool grid = c.uSize >= 2 && c.vSize >= 2 && c.uSize * c.vSize == c.n && P.varying;
  // --- rendersh: a grid of mesh vertices names its micropolygons' corners
  const std::vector<int>* cells = c.host && P.varying ? c.host->Micropolygons() : nullptr;
  if (interpolate && (grid || cells)) {
    // One point per micropolygon: the average of its four corners.
    const int rows = cells ? 2 : c.vSize, cols = cells ? int(cells->size() / 4) + 1 : c.uSize;
    for (int v = 0; v + 1 < rows; ++v)
      for (int u = 0; u + 1 < cols; ++u) {
        int q[4] = {v * c.uSize + u, v * c.uSize + u + 1, (v + 1) * c.uSize + u, (v + 1) * c.uSize + u + 1};
        if (cells) std::copy_n(cells->data() + size_t(u) * 4, 4, q);
        bool all = true;
        for (int k : q) all = all && k >= 0 && k < c.n && c.Active(k);
        if (!all) continue;
        Vec3 p(0), n(0);
        for (int k : q) p += 0.25f * GetT(P, k), n += 0.25f * GetT(N, k);
        float r = 0.5f * std::max(glm::length(GetT(P, q[3]) - GetT(P, q[0])), glm::length(GetT(P, q[2]) - GetT(P, q[1])));
        if (radiusArg) r = 0.25f * (GetF(*radiusArg, q[0]) + GetF(*radiusArg, q[1]) + GetF(*radiusArg, q[2]) + GetF(*radiusArg, q[3]));
        emit(p, n, r);
        for (int k : q) valuesAt(k, 0.25f);
      }
  } else {
    const int n = P.varying ? c.n : 1;
    for (int i = 0; i < n; ++i) {
      if (P.varying && !c.Active(i)) continue;
      float r = 0;
      if (radiusArg) r = GetF(*radiusArg, i);
      else if (grid) r = 0.5f * std::sqrt(glm::dot(DiffUT(c, P, i), DiffUT(c, P, i)) + glm::dot(DiffVT(c, P, i), DiffVT(c, P, i)));
      emit(GetT(P, i), GetT(N, i), r);
      valuesAt(i, 1.f);
    }
  }
  if (Status s = BakeRegistry::Global().Append(file, header, pos.data(), nrm.data(), rad.data(), data.data(), pos.size());
      !s) {
    c.error = s.message();
    return;
  }
  ForPoints(c, a[0], [&](int i) { SetF(a[0], i, 1.f); });
}

// ---- texture3d -------------------------------------------------------------

namespace {

struct PointFile {
  std::unique_ptr<PtcCloud> cloud;
  std::unique_ptr<PtcLookup> lookup;
  std::unique_ptr<BrickMap> bkm;
  int64_t mtime = 0, size = 0;
};
// A path's file as last opened (null: missing or unreadable) and the frame
// in which it was last checked against the file system.
struct CachedFile {
  std::shared_ptr<const PointFile> file;
  int64_t mtime = -1, size = -1;
  uint64_t checkedInFrame = 0;
};
std::mutex gFilesMutex;
std::map<std::string, CachedFile, std::less<>> gFiles;
// Loads one file at a time, so that threads asking for the same file at
// once read it (and build its trees) once, the others waiting for it.
std::mutex gLoadMutex;
// The open Texture3dFrame's number; 0 when none is open.
std::atomic<uint64_t> gFrame{0};
std::atomic<uint64_t> gFrames{0};

// Reads the file at path (a brick map or a point cloud, told by its first
// bytes); null after one warning when it cannot.
std::shared_ptr<const PointFile> LoadPointFile(const std::string& path, int64_t mtime, int64_t size) {
  auto f = std::make_shared<PointFile>();
  f->mtime = mtime, f->size = size;
  char magic[8] = {};
  if (FILE* in = std::fopen(path.c_str(), "rb")) {
    size_t got = std::fread(magic, 1, sizeof(magic), in);
    (void)got;
    std::fclose(in);
  }
  if (std::memcmp(magic, "SHLBRICK", 8) == 0) {
    auto map = BrickMap::Open(path);
    if (!map) {
      WarnOnce("texture3d:" + path, "texture3d: " + map.message() + " (lookups return 0)");
      return nullptr;
    }
    f->bkm = std::move(*map);
  } else {
    auto cloud = LoadPtc(path);
    if (!cloud) {
      WarnOnce("texture3d:" + path, "texture3d: " + cloud.message() + " (lookups return 0)");
      return nullptr;
    }
    f->cloud = std::make_unique<PtcCloud>(std::move(*cloud));
    f->lookup = std::make_unique<PtcLookup>(*f->cloud);
  }
  return f;
}

// The file at path, from the cache while it is unchanged. Inside a
// Texture3dFrame a path is checked (stat) once per frame, not once per
// grid: a million grids of a bake once spent a tenth of their time in
// the kernel's path lookups.
std::shared_ptr<const PointFile> OpenPointFile(const std::string& path) {
  const uint64_t frame = gFrame.load(std::memory_order_relaxed);
  {
    std::lock_guard<std::mutex> lock(gFilesMutex);
    auto it = gFiles.find(path);
    if (frame != 0 && it != gFiles.end() && it->second.checkedInFrame == frame) return it->second.file;
  }
  auto remember = [&](std::shared_ptr<const PointFile> file, int64_t mtime, int64_t size) {
    std::lock_guard<std::mutex> lock(gFilesMutex);
    gFiles[path] = CachedFile{file, mtime, size, frame};
    return file;
  };
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    WarnOnce("texture3d:" + path, "texture3d: " + path + ": no such file (lookups return 0)");
    return remember(nullptr, -1, -1);
  }
  if (!S_ISREG(st.st_mode)) {  // a FIFO or device would block or never end
    WarnOnce("texture3d:" + path, "texture3d: " + path + ": not a regular file (lookups return 0)");
    return remember(nullptr, -1, -1);
  }
  const int64_t mtime = int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec, size = int64_t(st.st_size);
  // Whether the cache holds the file as it is now (then into file).
  auto cached = [&](std::shared_ptr<const PointFile>& file) {
    std::lock_guard<std::mutex> lock(gFilesMutex);
    auto it = gFiles.find(path);
    if (it == gFiles.end() || it->second.mtime != mtime || it->second.size != size) return false;
    it->second.checkedInFrame = frame;
    file = it->second.file;
    return true;
  };
  std::shared_ptr<const PointFile> file;
  if (cached(file)) return file;
  std::lock_guard<std::mutex> loading(gLoadMutex);
  if (cached(file)) return file;  // another thread loaded it meanwhile
  return remember(LoadPointFile(path, mtime, size), mtime, size);
}

const std::vector<std::string> kTexture3dInputs = {"filterradius", "filterscale", "radius", "lerp", "coordsystem",
                                                   "maxdist", "interpolate", "blur", "width", "fill"};

}  // namespace

Texture3dFrame::Texture3dFrame() { gFrame.store(++gFrames); }
Texture3dFrame::~Texture3dFrame() { gFrame.store(0); }

void ForgetTexture3dFiles() {
  std::lock_guard<std::mutex> lock(gFilesMutex);
  gFiles.clear();
}

void Texture3dBuiltin(CallContext& c, ArgRef* a, int count) {
  const std::string fn = "texture3d";
  ForPoints(c, a[0], [&](int i) { SetF(a[0], i, 0.f); });
  if (!a[1].s) {
    c.error = "file name must be a string";
    return;
  }
  const std::string path = a[1].s[0];
  CallOptions opts(a, count, 3);
  const ArgRef* fr = opts.Find("filterradius");
  const ArgRef* radius = opts.Find("radius");
  const ArgRef* scale = opts.Find("filterscale");
  for (const ArgRef* r : {fr, radius, scale})
    if (r && (r->type != BaseType::Float || r->len >= 0)) {
      c.error = "options \"filterradius\", \"radius\" and \"filterscale\" take a float";
      return;
    }
  const bool lerp = opts.Float(c, fn, "lerp", 0, 0) != 0;
  const bool namedSpace = opts.Find("coordsystem") != nullptr;
  const std::string space = opts.String(c, fn, "coordsystem", "world");
  if (!c.error.empty()) return;
  struct Out {
    std::string name;
    const ArgRef* arg;
    int comps, offset;  // offset into the lookup's output
  };
  std::vector<Out> outs;
  for (const CallOption& o : opts.all()) {
    if (std::find(kTexture3dInputs.begin(), kTexture3dInputs.end(), o.name) != kTexture3dInputs.end()) continue;
    if (o.value->len >= 0 || o.value->type == BaseType::String) {
      c.error = "channel \"" + o.name + "\" needs a float, colour, point, vector, normal or matrix variable";
      return;
    }
    outs.push_back({o.name, o.value, Components(o.value->type), 0});
  }
  if (path.empty() || outs.empty()) return;
  auto file = OpenPointFile(path);
  if (!file) return;
  Matrix16 toSpace, normalInverse;
  if (!CurrentToSpace(c, fn, space, namedSpace, toSpace)) return;
  MatInverse(toSpace, normalInverse);

  // Where each output's channel lives in the file.
  std::vector<int> ptcChannels;
  int total = 0;
  for (Out& o : outs) {
    int size = -1;
    if (file->cloud) {
      int idx = file->cloud->ChannelIndex(o.name);
      if (idx >= 0) {
        ptcChannels.push_back(idx);
        size = file->cloud->header.variables[size_t(idx)].size();
      }
      o.offset = total;
    } else {
      o.offset = file->bkm->Info().ChannelOffset(o.name);
      for (const Channel& ch : file->bkm->Info().channels)
        if (ch.name == o.name) size = ChannelTypeSize(ch.type);
    }
    if (size < 0) {
      WarnOnce("texture3d:" + path + ":" + o.name,
               "texture3d: " + path + ": no channel \"" + o.name + "\" (lookups return 0)");
      return;
    }
    if (size != o.comps) {
      c.error = path + ": channel \"" + o.name + "\" has " + std::to_string(size) +
                " floats per point, the variable " + std::to_string(o.comps);
      return;
    }
    total += size;
  }
  std::vector<float> buf(size_t(file->bkm ? file->bkm->Info().stride : total));
  ForPoints(c, a[0], [&](int i) {
    Vec3 P = TransformPoint(toSpace, GetT(a[2], i));
    Vec3 N = TransformNormal(normalInverse, GetT(a[3], i));
    float len = glm::length(N);
    N = len > 0 ? N / len : Vec3(0);
    float r = fr ? GetF(*fr, i) : radius ? GetF(*radius, i) : 0.f;
    if (scale) r *= GetF(*scale, i);
    bool ok;
    if (file->cloud) {
      file->lookup->Lookup(P, N, r, ptcChannels, buf.data());
      ok = file->cloud->size() > 0;
    } else {
      ok = file->bkm->Lookup(P, N, r, lerp, buf.data());
    }
    if (!ok) return;
    for (const Out& o : outs)
      for (int q = 0; q < o.comps; ++q) o.arg->f[size_t(i) * o.arg->stride + q] = buf[size_t(o.offset + q)];
    SetF(a[0], i, 1.f);
  });
}

}  // namespace shl::sl
