#include "util/nativetexture.h"

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <mutex>
#include <unordered_map>

#include "util/filecheck.h"
#include "util/nativetiff.h"

namespace shl::detail {
namespace {

// ---- Reading ------------------------------------------------------------

// The next header field of a PNM: whitespace and '#' comments skipped.
bool PnmField(const std::string& b, size_t& at, long long& value) {
  for (;;) {
    while (at < b.size() && std::isspace(static_cast<unsigned char>(b[at]))) ++at;
    if (at < b.size() && b[at] == '#') {
      while (at < b.size() && b[at] != '\n') ++at;
      continue;
    }
    break;
  }
  if (at >= b.size() || !std::isdigit(static_cast<unsigned char>(b[at]))) return false;
  value = 0;
  while (at < b.size() && std::isdigit(static_cast<unsigned char>(b[at]))) {
    value = value * 10 + (b[at++] - '0');
    if (value > (1LL << 40)) return false;
  }
  return true;
}

bool IsPnm(const std::string& head) { return head.size() >= 2 && head[0] == 'P' && (head[1] == '5' || head[1] == '6'); }

// ---- MIP pyramid --------------------------------------------------------

// The next level: each texel the mean of the 2x2 block above it (the last
// row or column of an odd size folded into its neighbour's block).
NativeTextureLevel HalfLevel(const NativeTextureLevel& up, int channels) {
  NativeTextureLevel l;
  l.width = std::max(1, up.width / 2);
  l.height = std::max(1, up.height / 2);
  l.texels.assign(size_t(l.width) * l.height * channels, 0.f);
  for (int y = 0; y < up.height; ++y) {
    const int ly = std::min(y / 2, l.height - 1);
    for (int x = 0; x < up.width; ++x) {
      const int lx = std::min(x / 2, l.width - 1);
      const float* src = &up.texels[(size_t(y) * up.width + x) * channels];
      float* dst = &l.texels[(size_t(ly) * l.width + lx) * channels];
      for (int k = 0; k < channels; ++k) dst[k] += src[k];
    }
  }
  // How many texels of the level above fell into each one.
  for (int ly = 0; ly < l.height; ++ly) {
    const int rows = ly == l.height - 1 ? up.height - 2 * ly : 2;
    for (int lx = 0; lx < l.width; ++lx) {
      const int cols = lx == l.width - 1 ? up.width - 2 * lx : 2;
      const float inv = 1.f / float(std::max(1, rows * cols));
      float* dst = &l.texels[(size_t(ly) * l.width + lx) * channels];
      for (int k = 0; k < channels; ++k) dst[k] *= inv;
    }
  }
  return l;
}

// ---- Filtering ----------------------------------------------------------

// Index of texel i of n under a wrap mode; -1 for black outside the image.
int WrapIndex(int i, int n, TextureWrap w) {
  if (i >= 0 && i < n) return i;
  switch (w) {
    case TextureWrap::Clamp: return std::clamp(i, 0, n - 1);
    case TextureWrap::Periodic: return ((i % n) + n) % n;
    case TextureWrap::Mirror: {
      const int m = ((i % (2 * n)) + 2 * n) % (2 * n);
      return m < n ? m : 2 * n - 1 - m;
    }
    case TextureWrap::Black:
    case TextureWrap::Default: break;  // plain files name no wrap: black
  }
  return -1;
}

enum class Kernel { Closest, Bilinear, BSpline };

// Sums weight * the filtered texel at (s, t) of one level into acc.
struct Prober {
  const NativeTexture& tex;
  TextureWrap swrap, twrap;
  int first, have;
  float* acc;

  void Add(const NativeTextureLevel& l, int x, int y, float w) const {
    if (x < 0 || y < 0 || w == 0) return;
    const float* p = &l.texels[(size_t(y) * l.width + x) * tex.channels + first];
    for (int k = 0; k < have; ++k) acc[k] += w * p[k];
  }

  // Taps of C channels inside the level, row by row into locals (the
  // compiler keeps them in registers; acc may alias nothing it can prove).
  template <int N, int C>
  void Inside(const NativeTextureLevel& l, const float* row, const float* wx, const float* wy, float weight) const {
    const int ch = tex.channels;
    float sum[C] = {};
    for (int j = 0; j < N; ++j, row += size_t(l.width) * ch) {
      float r[C] = {};
#pragma GCC unroll 4
      for (int i = 0; i < N; ++i)
#pragma GCC unroll 4
        for (int k = 0; k < C; ++k) r[k] += wx[i] * row[i * ch + k];
      for (int k = 0; k < C; ++k) sum[k] += wy[j] * r[k];
    }
    for (int k = 0; k < C; ++k) acc[k] += weight * sum[k];
  }

  // Taps x0 .. x0+count-1 wrapped into idx.
  void Wrapped(int x0, int count, int n, TextureWrap w, int* idx) const {
    for (int k = 0; k < count; ++k) idx[k] = WrapIndex(x0 + k, n, w);
  }

  // The separable N x N taps from (x0, y0) with weights weight * wx[i] *
  // wy[j]: straight from the level's rows when every tap is inside it (the
  // usual case), through the wrap modes otherwise.
  template <int N>
  void Taps(const NativeTextureLevel& l, int x0, int y0, const float* wx, const float* wy, float weight) const {
    if (x0 >= 0 && y0 >= 0 && x0 + N <= l.width && y0 + N <= l.height) {
      const float* row = &l.texels[(size_t(y0) * l.width + x0) * tex.channels + first];
      if (have == 3) return Inside<N, 3>(l, row, wx, wy, weight);
      if (have == 1) return Inside<N, 1>(l, row, wx, wy, weight);
      for (int j = 0; j < N; ++j, row += size_t(l.width) * tex.channels)
        for (int i = 0; i < N; ++i) {
          const float w = weight * wy[j] * wx[i];
          for (int k = 0; k < have; ++k) acc[k] += w * row[i * tex.channels + k];
        }
      return;
    }
    int xs[N], ys[N];
    Wrapped(x0, N, l.width, swrap, xs);
    Wrapped(y0, N, l.height, twrap, ys);
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) Add(l, xs[i], ys[j], weight * wx[i] * wy[j]);
  }

  void Probe(const NativeTextureLevel& l, Kernel kernel, float s, float t, float weight) const {
    if (kernel == Kernel::Closest) {
      const int x = WrapIndex(int(std::floor(s * l.width)), l.width, swrap);
      const int y = WrapIndex(int(std::floor(t * l.height)), l.height, twrap);
      Add(l, x, y, weight);
      return;
    }
    const float u = s * l.width - 0.5f, v = t * l.height - 0.5f;
    const float fu = std::floor(u), fv = std::floor(v);
    const float a = u - fu, b = v - fv;
    if (kernel == Kernel::Bilinear) {
      const float wx[2] = {1 - a, a}, wy[2] = {1 - b, b};
      Taps<2>(l, int(fu), int(fv), wx, wy, weight);
      return;
    }
    float wx[4], wy[4];
    BSplineWeights(a, wx);
    BSplineWeights(b, wy);
    Taps<4>(l, int(fu) - 1, int(fv) - 1, wx, wy, weight);
  }

  // The uniform cubic B-spline's weights of taps -1, 0, 1, 2 at fraction f.
  static void BSplineWeights(float f, float* w) {
    const float f2 = f * f, f3 = f2 * f, g = 1 - f;
    w[0] = g * g * g / 6;
    w[1] = (3 * f3 - 6 * f2 + 4) / 6;
    w[2] = (-3 * f3 + 3 * f2 + 3 * f + 1) / 6;
    w[3] = f3 / 6;
  }
};

// ---- Registry -----------------------------------------------------------

struct Registry {
  std::mutex mutex;
  TextureCacheStats stats;  // under mutex
  // nullptr: the file is not one we read (asked once per path).
  std::unordered_map<std::string, std::unique_ptr<NativeTexture>> byPath;
  // Forgotten textures stay alive: TextureFile handles may still point here.
  std::vector<std::unique_ptr<NativeTexture>> forgotten;
};

Registry& TheRegistry() {
  static Registry* r = new Registry;  // never destroyed: handles outlive static destruction
  return *r;
}

// Reads path when it is a PPM/PGM we hold natively; nullptr otherwise.
// blocks gets how many tiles or strips were decoded (1 for a PPM).
Expected<std::unique_ptr<NativeTexture>> Load(const std::string& path, int64_t& blocks) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::unique_ptr<NativeTexture>();  // OpenImageIO says why
  char magic[4] = {0, 0, 0, 0};
  in.read(magic, 4);
  const std::string head(magic, size_t(in.gcount()));
  const bool pnm = IsPnm(head), tiff = IsTiff(head);
  if (!pnm && !tiff) return std::unique_ptr<NativeTexture>();
  in.clear();
  in.seekg(0, std::ios::end);
  const long long size = in.tellg();
  // 16-bit RGB (a PPM) or 4-channel float levels (a TIFF) of the largest
  // size held natively, plus a generous header.
  if (size < 0 || size > kMaxNativeTexels * (pnm ? 6 : 22) + 4096) return std::unique_ptr<NativeTexture>();
  in.seekg(0);
  std::string bytes(static_cast<size_t>(size), '\0');
  in.read(bytes.data(), size);
  if (!in) return Error{path + ": cannot read the file"};
  auto tex = std::make_unique<NativeTexture>();
  if (tiff) {
    NativeTiff t;
    if (!ReadNativeTiff(bytes, t)) return std::unique_ptr<NativeTexture>();  // OpenImageIO's
    blocks = t.blocks;
    tex->channels = t.channels;
    tex->levels = std::move(t.levels);
    tex->swrap = t.swrap, tex->twrap = t.twrap;
  } else {
    auto level = DecodePnm(bytes, path, tex->channels);
    if (!level) return level.status();
    if (level->width == 0) return std::unique_ptr<NativeTexture>();  // too large: OpenImageIO's tile cache
    tex->levels.push_back(std::move(*level));
    blocks = 1;
  }
  if (tex->levels.size() == 1)  // a plain image: the pyramid is ours
    while (tex->levels.back().width > 1 || tex->levels.back().height > 1)
      tex->levels.push_back(HalfLevel(tex->levels.back(), tex->channels));
  return tex;
}

}  // namespace

Expected<NativeTextureLevel> DecodePnm(const std::string& b, const std::string& name, int& channels) {
  if (!IsPnm(b)) return Error{name + ": not a binary PPM/PGM file"};
  channels = b[1] == '6' ? 3 : 1;
  size_t at = 2;
  long long w = 0, h = 0, maxval = 0;
  if (!PnmField(b, at, w) || !PnmField(b, at, h) || !PnmField(b, at, maxval))
    return Error{name + ": malformed PPM/PGM header"};
  if (w <= 0 || h <= 0 || maxval <= 0 || maxval > 65535) return Error{name + ": unsupported PPM/PGM dimensions or maxval"};
  if (at >= b.size() || !std::isspace(static_cast<unsigned char>(b[at])))
    return Error{name + ": malformed PPM/PGM header"};
  ++at;  // the one whitespace byte before the pixels
  NativeTextureLevel l;
  // width 0: not held natively (each side first, so the product cannot overflow)
  if (w > kMaxNativeTexels || h > kMaxNativeTexels || w * h > kMaxNativeTexels) return l;
  const int bytesPerSample = maxval < 256 ? 1 : 2;
  const size_t samples = size_t(w) * size_t(h) * channels;
  if (b.size() - at < samples * bytesPerSample)
    return Error{name + ": PPM/PGM file is short by " + std::to_string(samples * bytesPerSample - (b.size() - at)) +
                 " bytes"};
  l.width = int(w);
  l.height = int(h);
  l.texels.resize(samples);
  const float scale = 1.f / float(maxval);
  const auto* p = reinterpret_cast<const unsigned char*>(b.data() + at);
  for (size_t k = 0; k < samples; ++k)
    l.texels[k] = scale * float(bytesPerSample == 1 ? p[k] : (p[2 * k] << 8 | p[2 * k + 1]));
  return l;
}

void NativeTexture::Lookup(const TextureLookupOptions& o, float s, float t, float dsdx, float dtdx, float dsdy,
                           float dtdy, int nchannels, float* result) const {
  const bool grey = channels == 1 && o.firstChannel == 0;
  const int have = grey ? 1 : std::clamp(channels - o.firstChannel, 0, nchannels);
  for (int k = 0; k < nchannels; ++k) result[k] = k < have ? 0.f : o.fill;
  if (have == 0) return;
  // Coordinates that are not finite (or so far out that texel indices
  // would leave int) look up nothing.
  constexpr float kFarthest = 1e5f;
  if (!(std::abs(s) <= kFarthest && std::abs(t) <= kFarthest)) return;
  const NativeTextureLevel& base = levels[0];
  // The footprint's axes in texels of the finest level, blur added along s
  // and t (as a fraction of the image, OpenImageIO's convention).
  float ax = o.swidth * dsdx * base.width, ay = o.twidth * dtdx * base.height;
  float bx = o.swidth * dsdy * base.width, by = o.twidth * dtdy * base.height;
  ax += std::copysign(o.sblur * base.width, ax);
  by += std::copysign(o.tblur * base.height, by);
  float lenA = std::sqrt(ax * ax + ay * ay), lenB = std::sqrt(bx * bx + by * by);
  if (!std::isfinite(lenA) || !std::isfinite(lenB)) ax = ay = bx = by = lenA = lenB = 0;  // a point lookup
  if (lenA < lenB) {
    std::swap(ax, bx);
    std::swap(ay, by);
    std::swap(lenA, lenB);
  }
  // lenA the major axis (ax, ay), lenB the minor; at most 32:1.
  constexpr int kMaxProbes = 32;
  const float minor = std::max(lenB, lenA / kMaxProbes);
  const int probes = std::clamp(int(std::ceil(lenA / std::max(minor, 1.f) - 1e-3f)), 1, kMaxProbes);
  float level = o.mip && minor > 1 ? std::log2(minor) : 0.f;
  level = std::min(level, float(levels.size() - 1));
  int lo = int(std::floor(level));
  float frac = level - lo;
  if (!o.lerp) {  // the coarser of the two levels, as OpenImageIO's one-level mode
    lo = std::min(int(std::ceil(level)), int(levels.size()) - 1);
    frac = 0;
  }
  const int hi = std::min(lo + 1, int(levels.size()) - 1);
  Kernel kernel = Kernel::Bilinear;
  if (o.interp == TextureInterp::Closest) kernel = Kernel::Closest;
  else if (o.interp == TextureInterp::Bicubic || (o.interp == TextureInterp::Smart && level <= 0))
    kernel = Kernel::BSpline;
  const Prober p{*this, o.swrap == TextureWrap::Default ? swrap : o.swrap,
                 o.twrap == TextureWrap::Default ? twrap : o.twrap, o.firstChannel, have, result};
  const float ds = ax / base.width, dt = ay / base.height, w = 1.f / probes;
  for (int i = 0; i < probes; ++i) {
    const float f = (i + 0.5f) / probes - 0.5f;
    const float ps = s + f * ds, pt = t + f * dt;
    p.Probe(levels[lo], kernel, ps, pt, w * (1 - frac));
    if (frac > 0 && hi != lo) p.Probe(levels[hi], kernel, ps, pt, w * frac);
  }
  if (grey)
    for (int k = 1; k < nchannels; ++k) result[k] = result[0];
}

Expected<const NativeTexture*> OpenNativeTexture(const std::string& path) {
  Registry& r = TheRegistry();
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    auto it = r.byPath.find(path);
    if (it != r.byPath.end()) return static_cast<const NativeTexture*>(it->second.get());
  }
  if (Status s = CheckRegularFile(path); !s) return s;
  const auto start = std::chrono::steady_clock::now();
  int64_t blocks = 0;
  auto loaded = Load(path, blocks);
  if (!loaded) return loaded.status();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto [it, inserted] = r.byPath.emplace(path, std::move(*loaded));  // a racing thread may have won: keep its
  if (inserted && it->second) {
    int64_t bytes = 0;
    for (const NativeTextureLevel& l : it->second->levels) bytes += int64_t(l.texels.size() * sizeof(float));
    r.stats.filesOpened += 1;
    r.stats.tilesRead += blocks;
    r.stats.bytesRead += bytes;
    r.stats.memoryBytes += bytes;
    r.stats.ioSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return static_cast<const NativeTexture*>(it->second.get());
}

TextureCacheStats NativeTextureStatistics() {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  return r.stats;
}

void ForgetNativeTexture(const std::string& path) {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.byPath.find(path);
  if (it == r.byPath.end()) return;
  if (it->second) r.forgotten.push_back(std::move(it->second));
  r.byPath.erase(it);
}

void ForgetAllNativeTextures() {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (auto& [path, tex] : r.byPath)
    if (tex) r.forgotten.push_back(std::move(tex));
  r.byPath.clear();
}

}  // namespace shl::detail
