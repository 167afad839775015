#include "util/nativetiff.h"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace shl::detail {
namespace {

enum : uint16_t {
  kImageWidth = 256, kImageLength = 257, kBitsPerSample = 258, kCompression = 259, kDescription = 270,
  kStripOffsets = 273, kSamplesPerPixel = 277, kRowsPerStrip = 278, kStripByteCounts = 279,
  kPlanarConfig = 284, kPredictor = 317, kTileWidth = 322, kTileLength = 323, kTileOffsets = 324,
  kTileByteCounts = 325, kSampleFormat = 339,
  kPixarTextureFormat = 33302, kPixarWrapModes = 33303, kWorldToScreen = 33305, kWorldToCamera = 33306,
};

// Bounds-checked reads of either byte order.
struct Bytes {
  const std::string& b;
  bool big = false;
  bool ok = true;

  uint32_t U(size_t at, int n) {
    if (at > b.size() || b.size() - at < size_t(n)) {
      ok = false;
      return 0;
    }
    uint32_t v = 0;
    for (int k = 0; k < n; ++k) {
      const uint32_t byte = static_cast<unsigned char>(b[at + (big ? k : n - 1 - k)]);
      v = v << 8 | byte;
    }
    return v;
  }
};

// One directory's fields: numbers (SHORT/LONG arrays) and strings.
struct Directory {
  std::vector<std::pair<uint16_t, std::vector<uint32_t>>> numbers;
  std::vector<std::pair<uint16_t, std::string>> strings;

  const std::vector<uint32_t>* Numbers(uint16_t tag) const {
    for (const auto& [t, v] : numbers)
      if (t == tag) return &v;
    return nullptr;
  }
  uint32_t Number(uint16_t tag, uint32_t def) const {
    const auto* v = Numbers(tag);
    return v && !v->empty() ? (*v)[0] : def;
  }
  const std::string* String(uint16_t tag) const {
    for (const auto& [t, v] : strings)
      if (t == tag) return &v;
    return nullptr;
  }
  bool Has(uint16_t tag) const { return Numbers(tag) || String(tag); }
};

// Reads the directory at offset; next gets the following one's offset.
bool ReadDirectory(Bytes& r, uint32_t offset, Directory& d, uint32_t& next) {
  const uint32_t count = r.U(offset, 2);
  if (!r.ok || count > 4096) return false;
  // Values read over the whole directory: entries may all point at the
  // same bytes, so a per-entry limit alone would let a small file claim
  // gigabytes. Real textures hold a few values a tag and one offset and
  // count per tile.
  size_t budget = size_t(1) << 21;
  for (uint32_t k = 0; k < count; ++k) {
    const size_t e = size_t(offset) + 2 + 12 * size_t(k);
    const uint16_t tag = uint16_t(r.U(e, 2)), type = uint16_t(r.U(e + 2, 2));
    const uint32_t n = r.U(e + 4, 4);
    const int size = type == 3 ? 2 : type == 4 ? 4 : type == 2 || type == 1 || type == 7 ? 1 : 0;
    if (!r.ok) return false;
    if (size == 0 || n > (1u << 20)) {
      d.numbers.push_back({tag, {}});  // present, of a type not read here
      continue;
    }
    if (n > budget) return false;
    budget -= n;
    const size_t bytes = size_t(n) * size;
    const size_t at = bytes <= 4 ? e + 8 : r.U(e + 8, 4);
    if (!r.ok || at > r.b.size() || r.b.size() - at < bytes) return false;
    if (type == 2) {
      std::string s = r.b.substr(at, bytes);
      while (!s.empty() && s.back() == '\0') s.pop_back();
      d.strings.push_back({tag, s});
      continue;
    }
    std::vector<uint32_t> v(n);
    for (uint32_t i = 0; i < n; ++i) v[i] = r.U(at + size_t(i) * size, size);
    if (!r.ok) return false;
    d.numbers.push_back({tag, std::move(v)});
  }
  next = r.U(size_t(offset) + 2 + 12 * size_t(count), 4);
  return r.ok;
}

// A file's wrap mode by name; black for a name RenderMan does not know.
TextureWrap WrapNamed(const std::string& s) {
  TextureWrap w = TextureWrap::Black;
  (void)ParseTextureWrap(s, &w);
  return w;
}

// Undoes the predictor on one row of w pixels of c samples of n bytes
// (host order already for integers; the float predictor's byte planes).
bool UndoPredictor(int predictor, uint8_t* row, int w, int c, int n, bool big) {
  const size_t samples = size_t(w) * c;
  if (predictor == 1) return true;
  if (predictor == 2 && n == 1) {
    for (size_t i = c; i < samples; ++i) row[i] = uint8_t(row[i] + row[i - c]);
    return true;
  }
  if (predictor == 2 && n == 2) {
    auto at = [&](size_t i) -> uint16_t {
      return big ? uint16_t(row[2 * i] << 8 | row[2 * i + 1]) : uint16_t(row[2 * i + 1] << 8 | row[2 * i]);
    };
    for (size_t i = c; i < samples; ++i) {
      const uint16_t v = uint16_t(at(i) + at(i - c));
      if (big) row[2 * i] = uint8_t(v >> 8), row[2 * i + 1] = uint8_t(v);
      else row[2 * i] = uint8_t(v), row[2 * i + 1] = uint8_t(v >> 8);
    }
    return true;
  }
  if (predictor == 3 && n == 4) {
    // Bytes differenced along the row, then each sample's bytes spread over
    // four planes, most significant first (libtiff's floating-point predictor).
    const size_t bytes = samples * 4;
    for (size_t i = c; i < bytes; ++i) row[i] = uint8_t(row[i] + row[i - c]);
    std::vector<uint8_t> planes(row, row + bytes);
    for (size_t i = 0; i < samples; ++i)
      for (int k = 0; k < 4; ++k) row[4 * i + (big ? k : 3 - k)] = planes[size_t(k) * samples + i];
    return true;
  }
  return false;
}

float SampleAt(const uint8_t* p, int n, bool isFloat, bool big) {
  uint32_t v = 0;
  for (int k = 0; k < n; ++k) v = v << 8 | p[big ? k : n - 1 - k];
  if (isFloat) {
    float f;
    std::memcpy(&f, &v, 4);
    return f;
  }
  return float(v) / float(n == 1 ? 255 : 65535);
}

// Decodes one directory into a level of its pixels.
bool ReadLevel(Bytes& r, const Directory& d, int channels, NativeTextureLevel& l, int64_t& blocks) {
  const uint32_t w = d.Number(kImageWidth, 0), h = d.Number(kImageLength, 0);
  const uint32_t compression = d.Number(kCompression, 1), predictor = d.Number(kPredictor, 1);
  const uint32_t bits = d.Number(kBitsPerSample, 1), format = d.Number(kSampleFormat, 1);
  if (w == 0 || h == 0 || uint64_t(w) * h > uint64_t(kMaxNativeTexels)) return false;
  if (compression != 1 && compression != 8 && compression != 32946) return false;
  if (d.Number(kPlanarConfig, 1) != 1 || int(d.Number(kSamplesPerPixel, 1)) != channels) return false;
  const bool isFloat = format == 3;
  if (!((format == 1 && (bits == 8 || bits == 16)) || (isFloat && bits == 32))) return false;
  const int n = int(bits / 8);
  const bool tiled = d.Has(kTileOffsets);
  const uint32_t bw = tiled ? d.Number(kTileWidth, 0) : w;
  const uint32_t bh = tiled ? d.Number(kTileLength, 0) : std::min(h, d.Number(kRowsPerStrip, h));
  const auto* offsets = d.Numbers(tiled ? kTileOffsets : kStripOffsets);
  const auto* counts = d.Numbers(tiled ? kTileByteCounts : kStripByteCounts);
  if (bw == 0 || bh == 0 || bw > 65536 || bh > 65536 || !offsets || !counts) return false;
  // A tile or strip is decoded whole: refuse absurd ones before allocating.
  if (uint64_t(bw) * bh * channels * n > (uint64_t(1) << 26)) return false;
  // Nor tiles far larger than their level (a small file whose many levels
  // all inflate the same huge tile): real files tile a 1x1 level 64x64.
  if (uint64_t(bw) * bh > std::max<uint64_t>(uint64_t(4) * w * h, 256 * 256)) return false;
  const uint32_t across = (w + bw - 1) / bw, down = (h + bh - 1) / bh;
  if (offsets->size() < size_t(across) * down || counts->size() < offsets->size()) return false;
  l.width = int(w), l.height = int(h);
  l.texels.assign(size_t(w) * h * channels, 0.f);
  const size_t rowBytes = size_t(bw) * channels * n;
  std::vector<uint8_t> block(rowBytes * bh);
  for (uint32_t by = 0; by < down; ++by)
    for (uint32_t bx = 0; bx < across; ++bx) {
      const size_t k = size_t(by) * across + bx;
      const size_t at = (*offsets)[k], size = (*counts)[k];
      if (at > r.b.size() || r.b.size() - at < size) return false;
      const auto* src = reinterpret_cast<const Bytef*>(r.b.data() + at);
      // A last strip holds only the rows left.
      const uint32_t rows = tiled ? bh : std::min(bh, h - by * bh);
      const size_t want = rowBytes * rows;
      ++blocks;
      if (compression == 1) {
        if (size < want) return false;
        std::memcpy(block.data(), src, want);
      } else {
        uLongf got = uLongf(want);
        if (uncompress(block.data(), &got, src, uLong(size)) != Z_OK || got != want) return false;
      }
      for (uint32_t y = 0; y < rows; ++y) {
        uint8_t* row = block.data() + y * rowBytes;
        if (!UndoPredictor(int(predictor), row, int(bw), channels, n, r.big)) return false;
        const uint32_t iy = by * bh + y;
        if (iy >= h) break;
        for (uint32_t x = 0; x < bw && bx * bw + x < w; ++x)
          for (int c = 0; c < channels; ++c)
            l.texels[(size_t(iy) * w + bx * bw + x) * channels + c] =
                SampleAt(row + (size_t(x) * channels + c) * n, n, isFloat, r.big);
      }
    }
  return true;
}

}  // namespace

bool IsTiff(const std::string& head) {
  return head.size() >= 4 && ((head.compare(0, 4, std::string("II*\0", 4)) == 0) ||
                              (head.compare(0, 4, std::string("MM\0*", 4)) == 0));
}

bool ReadNativeTiff(const std::string& bytes, NativeTiff& out) {
  if (!IsTiff(bytes) || bytes.size() < 8) return false;
  Bytes r{bytes, bytes[0] == 'M'};
  uint32_t offset = r.U(4, 4);
  out = NativeTiff{};
  for (int level = 0; offset != 0 && r.ok; ++level) {
    if (level > 64) return false;
    Directory d;
    uint32_t next = 0;
    if (!ReadDirectory(r, offset, d, next)) return false;
    if (level == 0) {
      // Environment, shadow and cube-face maps stay OpenImageIO's.
      const std::string* format = d.String(kPixarTextureFormat);
      if (format && *format != "Plain Texture") return false;
      if (d.Has(kWorldToCamera) || d.Has(kWorldToScreen)) return false;
      const std::string* description = d.String(kDescription);
      if (description && description->find("shl:cubefov") != std::string::npos) return false;
      out.channels = int(d.Number(kSamplesPerPixel, 1));
      if (out.channels < 1 || out.channels > 4) return false;  // wider files: OpenImageIO's tile cache
      if (const std::string* wraps = d.String(kPixarWrapModes)) {
        const size_t comma = wraps->find(',');
        out.swrap = WrapNamed(wraps->substr(0, comma));
        out.twrap = comma == std::string::npos ? out.swrap : WrapNamed(wraps->substr(comma + 1));
      }
    }
    NativeTextureLevel l;
    if (!ReadLevel(r, d, out.channels, l, out.blocks)) return false;
    // Further directories are MIP levels only when each is smaller than
    // the one before (a multi-image TIFF's pages are not).
    if (level > 0 && (l.width > out.levels.back().width || l.height > out.levels.back().height ||
                      (l.width == out.levels.back().width && l.height == out.levels.back().height)))
      return false;
    out.levels.push_back(std::move(l));
    offset = next;
  }
  return r.ok && !out.levels.empty();
}

}  // namespace shl::detail
