#include "renderer/sl/texturing.h"

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>

#include "renderer/sl/services.h"
#include "renderer/sl/vmstate.h"
#include "util/texture.h"

namespace shl::sl {
namespace {

// The float options shared by the three lookups, fetched once per call
// (values may be varying: read per point).
struct FilterOptions {
  const ArgRef *blur = nullptr, *sblur = nullptr, *tblur = nullptr;
  const ArgRef *width = nullptr, *swidth = nullptr, *twidth = nullptr;
  const ArgRef *fill = nullptr, *samples = nullptr, *bias = nullptr, *lerp = nullptr;
  std::string filter;
  TextureInterp interp = TextureInterp::Smart;  // from filter, decided once per call
  TextureWrap swrap = TextureWrap::Default, twrap = TextureWrap::Default;

  bool Parse(CallContext& c, const std::string& fn, CallOptions& o) {
    auto fl = [&](const char* name, const ArgRef*& out) {
      out = o.Find(name);
      if (out && (out->type != BaseType::Float || out->len >= 0)) {
        c.error = std::string("option \"") + name + "\" takes a float";
        return false;
      }
      return true;
    };
    if (!fl("blur", blur) || !fl("sblur", sblur) || !fl("tblur", tblur) || !fl("width", width) ||
        !fl("swidth", swidth) || !fl("twidth", twidth) || !fl("fill", fill) || !fl("samples", samples) ||
        !fl("bias", bias) || !fl("lerp", lerp))
      return false;
    filter = o.String(c, fn, "filter", "gaussian");
    if (!c.error.empty()) return false;
    if (filter != "gaussian" && filter != "box" && filter != "triangle" && filter != "disk" && filter != "radial-bspline" &&
        filter != "closest" && filter != "bilinear" && filter != "bicubic") {
      c.error = "unknown filter \"" + filter + "\"";
      return false;
    }
    if (filter == "closest") interp = TextureInterp::Closest;
    else if (filter == "bilinear") interp = TextureInterp::Bilinear;
    else if (filter == "bicubic") interp = TextureInterp::Bicubic;
    auto wrap = [&](const char* name, TextureWrap& w) {
      std::string s = o.String(c, fn, name, "");
      if (!c.error.empty()) return false;
      if (s.empty()) return true;
      if (!ParseTextureWrap(s, &w)) {
        c.error = "unknown wrap mode \"" + s + "\" (black, clamp, periodic, mirror)";
        return false;
      }
      return true;
    };
    if (!wrap("wrap", swrap) || !wrap("swrap", swrap) || !wrap("twrap", twrap)) return false;
    if (o.Find("wrap") && !o.Find("twrap")) twrap = swrap;
    return true;
  }
  static float At(const ArgRef* r, int i, float def) { return r ? GetF(*r, i) : def; }
  // True when no option differs between points: At(0) then holds for all.
  bool Uniform() const {
    for (const ArgRef* r : {blur, sblur, tblur, width, swidth, twidth, fill, lerp})
      if (r && r->stride != 0) return false;  // GetF reads point i only with a stride
    return true;
  }
  TextureLookupOptions At(int i) const {
    TextureLookupOptions t;
    float b = At(blur, i, 0), w = At(width, i, 1);
    t.sblur = At(sblur, i, b);
    t.tblur = At(tblur, i, b);
    t.swidth = At(swidth, i, w);
    t.twidth = At(twidth, i, w);
    t.fill = At(fill, i, 0);
    t.swrap = swrap;
    t.twrap = twrap;
    t.lerp = At(lerp, i, 1) != 0;
    t.interp = interp;
    return t;
  }
};

// Accepted for compatibility and ignored.
const std::vector<std::string> kIgnoredTextureOptions = {"interpolate"};

// The weight of a named filter at (a, b) in [-0.5, 0.5]^2 of the footprint
// (the interpolation names weigh as a box).
float FilterWeight(const std::string& filter, float a, float b) {
  const float r2 = 4 * (a * a + b * b);  // squared radius, 1 at the footprint's edge
  if (filter == "gaussian") return std::exp(-2 * r2);  // e^-2 at the edge (sigma = a quarter of the width)
  if (filter == "triangle") return std::max(0.f, 1 - 2 * std::abs(a)) * std::max(0.f, 1 - 2 * std::abs(b));
  if (filter == "disk") return r2 <= 1 ? 1.f : 0.f;
  if (filter == "radial-bspline") {
    const float r = 2 * std::sqrt(r2);  // the cubic B-spline reaches 0 at r = 2
    return r < 1 ? (4 - 6 * r * r + 3 * r * r * r) / 6 : r < 2 ? (2 - r) * (2 - r) * (2 - r) / 6 : 0.f;
  }
  return 1;
}

// "samples" n > 1: the footprint (width and blur included) split into
// about n stratified cells, jittered by a hash of the point (repeatable),
// each looked up with its own small footprint and weighted by the named
// filter. Without it OpenImageIO's own anisotropic filter does the work.
void SupersampledLookup(const TextureFile& file, TextureLookupOptions o, const std::string& filter, int samples,
                        int point, float s, float t, float dsdx, float dtdx, float dsdy, float dtdy, int comps,
                        float* out) {
  const int side = std::clamp(int(std::lround(std::sqrt(float(samples)))), 1, 32);
  const float ax = o.swidth * dsdx, ay = o.twidth * dtdx, bx = o.swidth * dsdy, by = o.twidth * dtdy;
  const float sblur = o.sblur, tblur = o.tblur;
  o.sblur = o.tblur = 0;
  o.swidth = o.twidth = 1;
  float acc[4] = {0, 0, 0, 0}, total = 0, v[4];
  const int n = std::min(comps, 4);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const uint32_t h = HashInts(point, x, y, 0x7e47);
      const float a = (x + float(h & 0xffff) / 65536.f) / side - 0.5f;
      const float b = (y + float(h >> 16) / 65536.f) / side - 0.5f;
      const float w = FilterWeight(filter, a, b);
      if (w <= 0) continue;
      file.Lookup(o, s + a * (ax + sblur) + b * bx, t + a * ay + b * (by + tblur), ax / side, ay / side, bx / side,
                  by / side, n, v);
      for (int k = 0; k < n; ++k) acc[k] += w * v[k];
      total += w;
    }
  for (int k = 0; k < n; ++k) out[k] = total > 0 ? acc[k] / total : o.fill;
}

// One lookup of point i: supersampled when "samples" asks for more than one.
void FilteredLookup(const TextureFile& file, const TextureLookupOptions& o, const FilterOptions& fo, int i, float s,
                    float t, float dsdx, float dtdx, float dsdy, float dtdy, int comps, float* out) {
  const int samples = fo.samples ? int(std::clamp(GetF(*fo.samples, i), 0.f, 1024.f)) : 1;
  if (samples > 1) SupersampledLookup(file, o, fo.filter, samples, i, s, t, dsdx, dtdx, dsdy, dtdy, comps, out);
  else file.Lookup(o, s, t, dsdx, dtdx, dsdy, dtdy, comps, out);
}

// Opens the file named by a[1] (with an optional "[channel]" suffix). A
// missing or unreadable file is warned about once and gives fill values.
bool OpenTexture(CallContext& c, const std::string& fn, const ArgRef& name, TextureFile& file, int& channel) {
  if (!name.s) {
    c.error = "texture name is not a string";
    return false;
  }
  std::string path;
  SplitTextureChannel(name.s[0], path, channel);
  if (path.empty()) return false;
  auto f = TextureFile::Open(path);
  if (!f) {
    WarnOnce(fn + ":" + path, fn + ": " + f.message() + " (lookups return the fill value)");
    return false;
  }
  file = *f;
  return true;
}

// Centre and axes of a quadrilateral given as (s,t) pairs in RenderMan
// corner order: corners 1, 2 along u, corners 3, 4 the next row.
void QuadFootprint(const float* st, float& s, float& t, float& dsdx, float& dtdx, float& dsdy, float& dtdy) {
  s = 0.25f * (st[0] + st[2] + st[4] + st[6]);
  t = 0.25f * (st[1] + st[3] + st[5] + st[7]);
  dsdx = 0.5f * ((st[2] - st[0]) + (st[6] - st[4]));
  dtdx = 0.5f * ((st[3] - st[1]) + (st[7] - st[5]));
  dsdy = 0.5f * ((st[4] - st[0]) + (st[6] - st[2]));
  dtdy = 0.5f * ((st[5] - st[1]) + (st[7] - st[3]));
}

void FillResult(const CallContext& c, ArgRef* a, float value) {
  int comps = Components(a[0].type);
  ForPoints(c, a[0], [&](int i) {
    for (int k = 0; k < comps; ++k) a[0].f[size_t(i) * a[0].stride + k] = value;
  });
}

// Parses the options and opens the file. False when the call is over: an
// error (c.error) or an unreadable file (result = the fill value).
bool BeginLookup(CallContext& c, ArgRef* a, int count, int fixed, const std::string& fn, FilterOptions& fo,
                 TextureFile& file, int& channel) {
  CallOptions opts(a, count, fixed);
  if (!fo.Parse(c, fn, opts) || !opts.CheckAllUsed(c, fn, kIgnoredTextureOptions)) return false;
  if (!OpenTexture(c, fn, a[1], file, channel)) {
    FillResult(c, a, fo.At(0).fill);
    return false;
  }
  return true;
}

}  // namespace

void SplitTextureChannel(const std::string& name, std::string& file, int& channel) {
  file = name;
  channel = 0;
  if (name.size() < 3 || name.back() != ']') return;
  size_t open = name.rfind('[');
  if (open == std::string::npos || open == 0 || open + 2 >= name.size()) return;  // needs a digit
  std::string digits = name.substr(open + 1, name.size() - open - 2);
  if (digits.empty() || digits.size() > 6 || digits.find_first_not_of("0123456789") != std::string::npos) return;
  file = name.substr(0, open);
  channel = std::stoi(digits);
}

void TextureChannelBuiltin(CallContext& c, ArgRef* a, int) {
  float k = GetF(a[2], 0);
  if (!(k >= 0 && k < 1e6f)) {
    c.error = "texture channel " + std::to_string(k) + " is not a channel number";
    return;
  }
  a[0].s[0] = a[1].s[0] + "[" + std::to_string(int(k)) + "]";
}

template <int Coords>
void TextureBuiltin(CallContext& c, ArgRef* a, int count) {
  static_assert(Coords == 0 || Coords == 2 || Coords == 8);
  FilterOptions fo;
  TextureFile file;
  int channel = 0;
  if (!BeginLookup(c, a, count, 1 + Coords, "texture", fo, file, channel)) return;
  ArgRef sArg, tArg;
  if (Coords == 0) {
    sArg = GlobalArg(c, "s");
    tArg = GlobalArg(c, "t");
  } else if (Coords == 2) {
    sArg = a[2];
    tArg = a[3];
  }
  const int comps = Components(a[0].type);
  const bool uniformOptions = fo.Uniform();
  TextureLookupOptions uniform = fo.At(0);
  uniform.firstChannel = channel;
  ForPoints(c, a[0], [&](int i) {
    float s, t, dsdx, dtdx, dsdy, dtdy;
    if (Coords == 8) {
      float st[8];
      for (int k = 0; k < 4; ++k) st[2 * k] = GetF(a[2 + 2 * k], i), st[2 * k + 1] = GetF(a[3 + 2 * k], i);
      QuadFootprint(st, s, t, dsdx, dtdx, dsdy, dtdy);
    } else {
      s = GetF(sArg, i);
      t = GetF(tArg, i);
      const GridNeighbours grid(c, i);
      dsdx = grid.U(sArg, i, 0), dtdx = grid.U(tArg, i, 0);
      dsdy = grid.V(sArg, i, 0), dtdy = grid.V(tArg, i, 0);
    }
    float* out = a[0].f + size_t(i) * a[0].stride;
    if (uniformOptions) return FilteredLookup(file, uniform, fo, i, s, t, dsdx, dtdx, dsdy, dtdy, comps, out);
    TextureLookupOptions o = fo.At(i);
    o.firstChannel = channel;
    FilteredLookup(file, o, fo, i, s, t, dsdx, dtdx, dsdy, dtdy, comps, out);
  });
}

void LatLongFromDirection(const Vec3& d, float& s, float& t) {
  float len = glm::length(d);
  if (!(len > 0)) {
    s = t = 0.5f;
    return;
  }
  Vec3 n = d / len;
  float lon = std::atan2(n.y, n.x);
  if (lon < 0) lon += float(2 * kPi);
  s = lon / float(2 * kPi);
  t = std::acos(std::clamp(n.z, -1.f, 1.f)) / float(kPi);
}

namespace {

// The camera of each cube face (RenderMan's MakeCubeFaceEnvironment: a
// left-handed camera at the centre; image right and up).
struct CubeFaceFrame {
  Vec3 forward, right, up;
};
const CubeFaceFrame kCubeFrames[6] = {
    {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}},  {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},  // px nx
    {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},  {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},  // py ny
    {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},   {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}}, // pz nz
};

}  // namespace

int CubeFaceOf(const Vec3& d) {
  Vec3 m = glm::abs(d);
  if (m.x >= m.y && m.x >= m.z) return d.x >= 0 ? 0 : 1;
  if (m.y >= m.z) return d.y >= 0 ? 2 : 3;
  return d.z >= 0 ? 4 : 5;
}

void CubeFaceCoords(int face, const Vec3& d, float cot, float& s, float& t) {
  const CubeFaceFrame& f = kCubeFrames[face];
  float z = glm::dot(d, f.forward);
  float u = glm::dot(d, f.right) / z * cot, v = glm::dot(d, f.up) / z * cot;
  s = (float(face / 2) + 0.5f * (u + 1)) / 3;
  t = (float(face % 2) + 0.5f * (1 - v)) / 2;
}

void CubeFaceFromDirection(const Vec3& d, float cot, int faceTexels, int& face, float& s, float& t) {
  face = CubeFaceOf(d);
  if (!(glm::length(d) > 0)) face = 4;
  CubeFaceCoords(face, glm::length(d) > 0 ? d : Vec3(0, 0, 1), cot, s, t);
  // Half a texel inside the face, so a lookup does not reach its neighbour.
  const float margin = 0.5f / float(std::max(faceTexels, 1));
  const float col = float(face / 2), row = float(face % 2);
  s = (col + std::clamp(3 * s - col, margin, 1 - margin)) / 3;
  t = (row + std::clamp(2 * t - row, margin, 1 - margin)) / 2;
}

template <int Dirs>
void EnvironmentBuiltin(CallContext& c, ArgRef* a, int count) {
  static_assert(Dirs == 1 || Dirs == 4);
  FilterOptions fo;
  TextureFile file;
  int channel = 0;
  if (!BeginLookup(c, a, count, 1 + Dirs, "environment", fo, file, channel)) return;
  const int comps = Components(a[0].type);
  // Lat-long: s wraps around (longitude), t clamps at the poles, unless
  // told otherwise. Cube faces: clamped inside the atlas.
  const bool cube = file.cubeFov() > 0;
  const float cot = cube ? 1 / std::tan(float(kPi) / 180 * file.cubeFov() / 2) : 1;
  if (cube) fo.swrap = fo.twrap = TextureWrap::Clamp;
  if (fo.swrap == TextureWrap::Default) fo.swrap = TextureWrap::Periodic;
  if (fo.twrap == TextureWrap::Default) fo.twrap = TextureWrap::Clamp;
  auto delta = [](float a0, float a1) {  // periodic difference in s
    float d = a1 - a0;
    return d - std::round(d);
  };
  ForPoints(c, a[0], [&](int i) {
    Vec3 D, Du, Dv;
    if (Dirs == 4) {
      Vec3 d[4];
      for (int k = 0; k < 4; ++k) {
        d[k] = GetT(a[2 + k], i);
        float len = glm::length(d[k]);
        d[k] = len > 0 ? d[k] / len : Vec3(0);
      }
      D = d[0] + d[1] + d[2] + d[3];
      Du = 0.5f * ((d[1] - d[0]) + (d[3] - d[2]));
      Dv = 0.5f * ((d[2] - d[0]) + (d[3] - d[1]));
    } else {
      D = GetT(a[2], i);
      float len = glm::length(D);
      if (len > 0) D /= len;
      // Differences of the unit direction over the grid.
      Du = DiffUT(c, a[2], i) / std::max(len, 1e-20f);
      Dv = DiffVT(c, a[2], i) / std::max(len, 1e-20f);
    }
    float s, t, su, tu, sv, tv;
    Vec3 Dn = glm::length(D) > 0 ? glm::normalize(D) : D;
    TextureLookupOptions o = fo.At(i);
    o.firstChannel = channel;
    float* out = a[0].f + size_t(i) * a[0].stride;
    if (cube) {
      // The footprint on the centre's face (a neighbour seen from it is
      // still a plane), or none when a corner points behind the face.
      int face;
      CubeFaceFromDirection(Dn, cot, file.width() / 3, face, s, t);
      float ds[2] = {0, 0}, dt[2] = {0, 0};
      const Vec3 corners[2] = {Dn + Du, Dn + Dv};
      float ms, mt;
      CubeFaceCoords(face, Dn, cot, ms, mt);
      for (int k = 0; k < 2; ++k) {
        if (glm::dot(corners[k], kCubeFrames[face].forward) <= 0) continue;
        float cs, ct;
        CubeFaceCoords(face, corners[k], cot, cs, ct);
        ds[k] = cs - ms, dt[k] = ct - mt;
      }
      FilteredLookup(file, o, fo, i, s, t, ds[0], dt[0], ds[1], dt[1], comps, out);
      return;
    }
    LatLongFromDirection(D, s, t);
    LatLongFromDirection(Dn + Du, su, tu);
    LatLongFromDirection(Dn + Dv, sv, tv);
    FilteredLookup(file, o, fo, i, s, t, delta(s, su), tu - t, delta(s, sv), tv - t, comps, out);
  });
}

// ---- shadow maps -----------------------------------------------------------

namespace {

// Every view of the file (one for a shadow map, several for an occlusion map).
struct CachedDepthMap {
  std::vector<DepthMap> views;
  int64_t mtime = 0;
  int64_t size = 0;
};
std::mutex gShadowMutex;
std::map<std::string, std::shared_ptr<const CachedDepthMap>> gShadowMaps;

bool FileStamp(const std::string& path, int64_t& mtime, int64_t& size) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  mtime = int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  size = int64_t(st.st_size);
  return true;
}

// The depth map at path, reloaded when the file changed; null (and warned
// about once) when it cannot be read.
std::shared_ptr<const CachedDepthMap> DepthMapAt(const std::string& path, const std::string& fn = "shadow") {
  int64_t mtime = 0, size = 0;
  bool exists = FileStamp(path, mtime, size);
  {
    std::lock_guard<std::mutex> lock(gShadowMutex);
    auto it = gShadowMaps.find(path);
    if (it != gShadowMaps.end() && it->second->mtime == mtime && it->second->size == size) return it->second;
  }
  if (!exists) {
    WarnOnce("shadow:" + path, fn + ": " + path + ": no such regular file (points are taken to be lit)");
    return nullptr;
  }
  auto m = ReadDepthMapViews(path);
  if (!m) {
    WarnOnce("shadow:" + path, fn + ": " + m.message() + " (points are taken to be lit)");
    return nullptr;
  }
  auto entry = std::make_shared<CachedDepthMap>();
  entry->views = std::move(*m);
  entry->mtime = mtime;
  entry->size = size;
  std::lock_guard<std::mutex> lock(gShadowMutex);
  gShadowMaps[path] = entry;
  return entry;
}

Vec3 Mul(const std::array<float, 16>& m, const Vec3& p, float& w) {
  // Row vector times matrix (RenderMan convention).
  Vec3 r(p.x * m[0] + p.y * m[4] + p.z * m[8] + m[12], p.x * m[1] + p.y * m[5] + p.z * m[9] + m[13],
         p.x * m[2] + p.y * m[6] + p.z * m[10] + m[14]);
  w = p.x * m[3] + p.y * m[7] + p.z * m[11] + m[15];
  return r;
}

// Projects a world-space point into the map: (s, t) in [0,1]^2 when in
// front of the light, depth = camera-space z.
bool Project(const DepthMap& m, const Vec3& Pw, float& s, float& t, float& depth) {
  float w1, w2;
  Vec3 cam = Mul(m.worldToCamera, Pw, w1);
  Vec3 scr = Mul(m.worldToScreen, Pw, w2);
  if (!(w2 > 0) || !(w1 != 0)) return false;
  depth = cam.z / w1;
  s = 0.5f * (scr.x / w2 + 1);
  t = 0.5f * (1 - scr.y / w2);
  return std::isfinite(s) && std::isfinite(t) && std::isfinite(depth);
}

// 1 when the texel at (x, y) is nearer the light than depth - bias.
float Occluded(const Image& d, int x, int y, float depth, float bias) {
  if (x < 0 || y < 0 || x >= d.width || y >= d.height) return 0;
  float z = d.pixels[size_t(y) * d.width + x];
  return depth - bias > z ? 1.f : 0.f;
}

// Percentage-closer filtering: the bilinearly weighted fraction of the 2x2
// texels around (s, t) that occlude the point.
float Pcf2x2(const Image& d, float s, float t, float depth, float bias) {
  float x = s * d.width - 0.5f, y = t * d.height - 0.5f;
  int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  float fx = x - x0, fy = y - y0;
  return (1 - fx) * (1 - fy) * Occluded(d, x0, y0, depth, bias) + fx * (1 - fy) * Occluded(d, x0 + 1, y0, depth, bias) +
         (1 - fx) * fy * Occluded(d, x0, y0 + 1, depth, bias) + fx * fy * Occluded(d, x0 + 1, y0 + 1, depth, bias);
}

// The fraction of `samples` stratified, jittered texels of the box of
// half-extent (hs, ht) around (s, t) that lie nearer the view than
// depth - bias: how much of the point is hidden from that direction. A box
// under half a texel takes the 2x2 percentage-closer filter; the jitter is
// a hash of the point and seed, so results are repeatable.
float OccludedFraction(const Image& d, float s, float t, float hs, float ht, float depth, float bias, int samples,
                       int point, int32_t seed) {
  if (hs * d.width <= 0.5f && ht * d.height <= 0.5f) return Pcf2x2(d, s, t, depth, bias);
  const int side = std::max(1, int(std::lround(std::sqrt(float(samples)))));
  float acc = 0;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const uint32_t h = HashInts(point, x, y, seed);
      const float jx = float(h & 0xffff) / 65536.f, jy = float(h >> 16) / 65536.f;
      const float ss = s + hs * (2 * (x + jx) / side - 1), tt = t + ht * (2 * (y + jy) / side - 1);
      acc += Occluded(d, int(std::floor(ss * d.width)), int(std::floor(tt * d.height)), depth, bias);
    }
  return acc / float(side * side);
}

}  // namespace

void ForgetShadowMaps() {
  std::lock_guard<std::mutex> lock(gShadowMutex);
  gShadowMaps.clear();
}

template <int Points>
void ShadowBuiltin(CallContext& c, ArgRef* a, int count) {
  static_assert(Points == 1 || Points == 4);
  const std::string fn = "shadow";
  CallOptions opts(a, count, 1 + Points);
  FilterOptions fo;
  if (!fo.Parse(c, fn, opts) || !opts.CheckAllUsed(c, fn, {"interpolate"})) return;
  FillResult(c, a, 0);
  if (!a[1].s) return;
  std::string path;
  int channel = 0;
  SplitTextureChannel(a[1].s[0], path, channel);
  if (path.empty()) return;
  auto entry = DepthMapAt(path);
  if (!entry) return;
  const DepthMap& m = entry->views[0];
  Matrix16 toWorld;
  if (!CurrentToSpace(c, fn, "world", false, toWorld)) return;

  // Map coordinates of every point first, so the footprint can come from
  // their differences over the grid.
  const int n = a[0].varying ? c.n : 1;
  std::vector<float> st(size_t(n) * 2 * Points, 0.f), depth(size_t(n), 0.f);
  std::vector<uint8_t> valid(size_t(n), 0);
  ForPoints(c, a[0], [&](int i) {
    bool ok = true;
    float dsum = 0;
    for (int k = 0; k < Points; ++k) {
      float s = 0, t = 0, d = 0;
      ok = ok && Project(m, TransformPoint(toWorld, GetT(a[2 + k], i)), s, t, d);
      st[(size_t(i) * Points + k) * 2] = s, st[(size_t(i) * Points + k) * 2 + 1] = t;
      dsum += d;
    }
    valid[size_t(i)] = ok;
    depth[size_t(i)] = dsum / Points;
  });
  ArgRef sArg, tArg;
  sArg.f = st.data(), tArg.f = st.data() + 1;
  sArg.stride = tArg.stride = 2;
  sArg.varying = tArg.varying = a[0].varying;
  ForPoints(c, a[0], [&](int i) {
    if (!valid[size_t(i)]) return;
    float s, t, dsdx, dtdx, dsdy, dtdy;
    const float* q = &st[size_t(i) * Points * 2];
    if (Points == 4) {
      QuadFootprint(q, s, t, dsdx, dtdx, dsdy, dtdy);
    } else {
      s = q[0], t = q[1];
      const GridNeighbours grid(c, i);
      dsdx = grid.U(sArg, i, 0), dtdx = grid.U(tArg, i, 0);
      dsdy = grid.V(sArg, i, 0), dtdy = grid.V(tArg, i, 0);
    }
    TextureLookupOptions o = fo.At(i);
    float bias = FilterOptions::At(fo.bias, i, 0.01f);
    // Half-extent of the filter box in s and t: the footprint scaled by
    // width, plus blur.
    float hs = 0.5f * (o.swidth * std::max(std::abs(dsdx), std::abs(dsdy)) + o.sblur);
    float ht = 0.5f * (o.twidth * std::max(std::abs(dtdx), std::abs(dtdy)) + o.tblur);
    const Image& d = m.depth;
    const int samples = std::clamp(int(FilterOptions::At(fo.samples, i, 16)), 1, 1024);
    const float result = OccludedFraction(d, s, t, hs, ht, depth[size_t(i)], bias, samples, i, 0x5eed);
    int comps = Components(a[0].type);
    for (int k = 0; k < comps; ++k) a[0].f[size_t(i) * a[0].stride + k] = result;
  });
}

// ---- occlusion maps ----------------------------------------------------------

bool IsImageFile(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  unsigned char m[4] = {0, 0, 0, 0};
  const size_t got = std::fread(m, 1, 4, f);
  std::fclose(f);
  if (got != 4) return false;
  const bool tiff = (m[0] == 'I' && m[1] == 'I' && m[2] == 42 && m[3] == 0) ||
                    (m[0] == 'M' && m[1] == 'M' && m[2] == 0 && m[3] == 42);
  const bool exr = m[0] == 0x76 && m[1] == 0x2f && m[2] == 0x31 && m[3] == 0x01;
  return tiff || exr;
}

namespace {

// One view of an occlusion map, as the lookups use it: the direction from
// the scene towards the view's camera (in the shader's current space) and
// the map itself.
struct OcclusionView {
  const DepthMap* map;
  Vec3 towardCamera;
};
}  // namespace

void OcclusionMapBuiltin(CallContext& c, ArgRef* a, int count) {
  const std::string fn = "occlusion";
  CallOptions opts(a, count, 4);
  FilterOptions fo;
  // Options of the ray-traced and point-based forms mean nothing to a map.
  if (!fo.Parse(c, fn, opts) ||
      !opts.CheckAllUsed(c, fn, {"coneangle", "maxdist", "hitsides", "hitmode", "subset", "label", "distribution",
                                 "adaptive", "maxvariation", "falloff", "falloffmode", "pointbased", "filename",
                                 "maxsolidangle", "clamp", "environmentcolor", "environmentmap"}))
    return;
  FillResult(c, a, 0);
  std::string path;
  int channel = 0;
  SplitTextureChannel(a[1].s ? a[1].s[0] : std::string(), path, channel);
  if (path.empty()) return;
  auto entry = DepthMapAt(path, fn);
  if (!entry) return;
  Matrix16 toWorld, toCurrent;
  if (!CurrentToSpace(c, fn, "world", false, toWorld) || !MatInverse(toWorld, toCurrent)) return;
  // A view's camera looks down its +z: world direction (m[2], m[6], m[10])
  // of the row-vector matrix; the scene is seen from the opposite one.
  std::vector<OcclusionView> views;
  for (const DepthMap& m : entry->views) {
    const Vec3 look = TransformVector(toCurrent, Vec3(m.worldToCamera[2], m.worldToCamera[6], m.worldToCamera[10]));
    const float len = glm::length(look);
    if (len > 0) views.push_back({&m, -look / len});
  }
  ForPoints(c, a[0], [&](int i) {
    Vec3 n = GetT(a[3], i);
    const float nl = glm::length(n);
    if (!(nl > 0)) return;
    n = n / nl;
    const Vec3 Pw = TransformPoint(toWorld, GetT(a[2], i));
    const TextureLookupOptions o = fo.At(i);
    const float bias = FilterOptions::At(fo.bias, i, 0.01f);
    // "samples" for the whole hemisphere (else the positional count), shared
    // by the views in proportion to their weight, as Aqsis does: on average
    // 4 samples / views per unit of weight.
    const float positional = GetF(a[4], i);
    const float total = std::clamp(FilterOptions::At(fo.samples, i, positional > 0 ? positional : 16), 1.f, 4096.f);
    // Each view facing the point is weighted by the cosine between N and the
    // direction it was rendered from: the map's Monte Carlo estimate of the
    // cosine-weighted occluded fraction of the hemisphere.
    float weighted = 0, weights = 0;
    for (size_t v = 0; v < views.size(); ++v) {
      const float w = glm::dot(n, views[v].towardCamera);
      if (!(w > 0)) continue;
      float s = 0, t = 0, depth = 0;
      weights += w;
      if (!Project(*views[v].map, Pw, s, t, depth)) continue;
      const Image& d = views[v].map->depth;
      const int samples = std::max(1, int(std::lround(4 * total * w / float(views.size()))));
      weighted += w * OccludedFraction(d, s, t, 0.5f * o.sblur, 0.5f * o.tblur, depth, bias, samples, i, 0x0cc1 + int(v));
    }
    SetF(a[0], i, weights > 0 ? weighted / weights : 0.f);
  });
}

template void TextureBuiltin<0>(CallContext&, ArgRef*, int);
template void TextureBuiltin<2>(CallContext&, ArgRef*, int);
template void TextureBuiltin<8>(CallContext&, ArgRef*, int);
template void EnvironmentBuiltin<1>(CallContext&, ArgRef*, int);
template void EnvironmentBuiltin<4>(CallContext&, ArgRef*, int);
template void ShadowBuiltin<1>(CallContext&, ArgRef*, int);
template void ShadowBuiltin<4>(CallContext&, ArgRef*, int);

}  // namespace shl::sl
