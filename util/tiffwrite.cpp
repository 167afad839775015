#include "util/tiffwrite.h"

#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cstring>

#include "util/parallel.h"

namespace shl {
namespace {

// TIFF tag numbers and field types used here (TIFF 6.0; 33305/33306 are
// Pixar's matrix tags, as OpenImageIO and PRMan store shadow-map cameras).
enum : uint16_t {
  kImageWidth = 256, kImageLength = 257, kBitsPerSample = 258, kCompression = 259,
  kPhotometric = 262, kStripOffsets = 273, kOrientation = 274, kSamplesPerPixel = 277,
  kRowsPerStrip = 278, kStripByteCounts = 279, kPlanarConfig = 284, kPredictor = 317,
  kExtraSamples = 338, kSampleFormat = 339, kWorldToScreen = 33305, kWorldToCamera = 33306,
};
enum : uint16_t { kShort = 3, kLong = 4, kFloat = 11 };

// Strips of about this many bytes before compression: small enough to
// compress in parallel and to read back a few rows at a time.
constexpr size_t kStripBytes = 64 * 1024;

struct Field {
  uint16_t tag, type;
  std::vector<uint32_t> values;  // SHORT and LONG values, or FLOAT bit patterns
};

void Put16(std::vector<uint8_t>& out, uint16_t v) {
  out.push_back(uint8_t(v)), out.push_back(uint8_t(v >> 8));
}
void Put32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

size_t SampleBytes(SampleType t) { return t == SampleType::UInt8 ? 1 : t == SampleType::UInt16 ? 2 : 4; }

// Rows [y0, y1) as the file stores them: little-endian samples, integers
// differenced along the row when the predictor is on.
std::vector<uint8_t> StripBytes(const Image& img, const TiffWriteOptions& o, int y0, int y1) {
  const size_t rowSamples = size_t(img.width) * img.channels;
  const size_t bytesPer = SampleBytes(o.type);
  std::vector<uint8_t> out(rowSamples * size_t(y1 - y0) * bytesPer);
  for (int y = y0; y < y1; ++y) {
    const float* in = img.At(0, y);
    uint8_t* row = &out[size_t(y - y0) * rowSamples * bytesPer];
    if (o.type == SampleType::Float) {
      std::memcpy(row, in, rowSamples * 4);  // x86 and ARM Linux are little-endian
      continue;
    }
    const float max = o.type == SampleType::UInt8 ? 255.f : 65535.f;
    const size_t c = size_t(img.channels);
    // Horizontal predictor (TIFF 6.0 section 14): each sample minus the same
    // channel's sample to its left, modulo 2^bits.
    for (size_t i = rowSamples; i-- > 0;) {
      uint32_t v = QuantizeUnsigned(in[i], max);
      if (o.deflate && i >= c) v -= QuantizeUnsigned(in[i - c], max);
      if (bytesPer == 1)
        row[i] = uint8_t(v);
      else
        row[2 * i] = uint8_t(v), row[2 * i + 1] = uint8_t(v >> 8);
    }
  }
  return out;
}

}  // namespace

Expected<std::vector<uint8_t>> EncodeTiff(const Image& img, const TiffWriteOptions& o) {
  if (img.width <= 0 || img.height <= 0 || img.channels <= 0 ||
      img.pixels.size() != size_t(img.width) * img.height * img.channels)
    return Error{"refusing to write an empty or inconsistent image"};
  if (o.type == SampleType::Half) return Error{"TIFF files are written with 8, 16 or 32-bit samples, not half"};
  const size_t rowBytes = size_t(img.width) * img.channels * SampleBytes(o.type);
  // Classic TIFF addresses 4 GB; the strips and the directory must fit.
  if (double(rowBytes) * img.height > 4.0e9)
    return Error{"an image of " + std::to_string(img.width) + " x " + std::to_string(img.height) + " x " +
                 std::to_string(img.channels) + " samples is too large for a TIFF file (4 GB)"};
  const int rowsPerStrip = int(std::clamp<size_t>(kStripBytes / rowBytes, 1, size_t(img.height)));
  const int strips = (img.height + rowsPerStrip - 1) / rowsPerStrip;

  std::vector<std::vector<uint8_t>> data(static_cast<size_t>(strips));
  std::atomic<bool> deflateFailed = false;  // set by the strip threads
  ParallelFor(0, strips, 1, [&](int64_t b, int64_t e) {
    for (int64_t s = b; s < e; ++s) {
      const int y0 = int(s) * rowsPerStrip, y1 = std::min(img.height, y0 + rowsPerStrip);
      std::vector<uint8_t> raw = StripBytes(img, o, y0, y1);
      if (!o.deflate) {
        data[size_t(s)] = std::move(raw);
        continue;
      }
      uLongf size = compressBound(uLong(raw.size()));
      std::vector<uint8_t> packed(size);
      // Level 1: nearly the size of the default level at a fraction of its time.
      if (compress2(packed.data(), &size, raw.data(), uLong(raw.size()), 1) != Z_OK) deflateFailed = true;
      packed.resize(size);
      data[size_t(s)] = std::move(packed);
    }
  });
  if (deflateFailed) return Error{"deflate failed"};

  const uint32_t spp = uint32_t(img.channels);
  const uint32_t bits = uint32_t(SampleBytes(o.type) * 8);
  const bool rgb = spp >= 3;
  std::vector<Field> fields;
  fields.push_back({kImageWidth, kLong, {uint32_t(img.width)}});
  fields.push_back({kImageLength, kLong, {uint32_t(img.height)}});
  fields.push_back({kBitsPerSample, kShort, std::vector<uint32_t>(spp, bits)});
  fields.push_back({kCompression, kShort, {o.deflate ? 8u : 1u}});  // 8: Adobe deflate
  fields.push_back({kPhotometric, kShort, {rgb ? 2u : 1u}});       // RGB, or min-is-black
  fields.push_back({kStripOffsets, kLong, std::vector<uint32_t>(size_t(strips), 0)});
  fields.push_back({kOrientation, kShort, {1}});  // row 0 at the top, column 0 at the left
  fields.push_back({kSamplesPerPixel, kShort, {spp}});
  fields.push_back({kRowsPerStrip, kLong, {uint32_t(rowsPerStrip)}});
  std::vector<uint32_t> counts;
  for (const auto& d : data) counts.push_back(uint32_t(d.size()));
  fields.push_back({kStripByteCounts, kLong, counts});
  fields.push_back({kPlanarConfig, kShort, {1}});  // interleaved
  if (o.deflate && o.type != SampleType::Float) fields.push_back({kPredictor, kShort, {2}});
  const uint32_t base = rgb ? 3 : 1;
  if (spp > base) {
    std::vector<uint32_t> extra;
    for (uint32_t c = base; c < spp; ++c) extra.push_back(int(c) == o.alphaChannel ? 1u : 0u);  // 1: associated alpha
    fields.push_back({kExtraSamples, kShort, extra});
  }
  fields.push_back({kSampleFormat, kShort, std::vector<uint32_t>(spp, o.type == SampleType::Float ? 3u : 1u)});
  if (o.depthMatrices) {
    Field screen{kWorldToScreen, kFloat, {}}, camera{kWorldToCamera, kFloat, {}};
    for (int i = 0; i < 16; ++i) {
      uint32_t a, b;
      std::memcpy(&a, &o.worldToScreen[size_t(i)], 4);
      std::memcpy(&b, &o.worldToCamera[size_t(i)], 4);
      screen.values.push_back(a), camera.values.push_back(b);
    }
    fields.push_back(screen), fields.push_back(camera);
  }

  // Layout: header, the one directory, the values that do not fit in a
  // directory entry, then the strips.
  auto valueBytes = [](const Field& f) { return f.values.size() * (f.type == kShort ? 2 : 4); };
  const uint32_t ifdOffset = 8;
  const uint32_t ifdBytes = uint32_t(2 + 12 * fields.size() + 4);
  uint32_t outOfLine = 0;
  for (const Field& f : fields)
    if (valueBytes(f) > 4) outOfLine += uint32_t((valueBytes(f) + 1) & ~size_t(1));  // word-aligned
  uint32_t offset = ifdOffset + ifdBytes + outOfLine;
  for (size_t s = 0; s < data.size(); ++s) {
    fields[5].values[s] = offset;
    offset += uint32_t(data[s].size());
  }

  std::vector<uint8_t> out;
  out.reserve(offset);
  out.insert(out.end(), {'I', 'I', 42, 0});
  Put32(out, ifdOffset);
  Put16(out, uint16_t(fields.size()));
  uint32_t next = ifdOffset + ifdBytes;
  for (const Field& f : fields) {
    Put16(out, f.tag), Put16(out, f.type), Put32(out, uint32_t(f.values.size()));
    if (valueBytes(f) > 4) {
      Put32(out, next);
      next += uint32_t((valueBytes(f) + 1) & ~size_t(1));
    } else {
      const size_t start = out.size();
      for (uint32_t v : f.values) f.type == kShort ? Put16(out, uint16_t(v)) : Put32(out, v);
      out.resize(start + 4, 0);
    }
  }
  Put32(out, 0);  // no further directory
  for (const Field& f : fields) {
    if (valueBytes(f) <= 4) continue;
    for (uint32_t v : f.values) f.type == kShort ? Put16(out, uint16_t(v)) : Put32(out, v);
    if (out.size() % 2) out.push_back(0);
  }
  for (const auto& d : data) out.insert(out.end(), d.begin(), d.end());
  return out;
}

Status WriteTiff(const std::string& path, const Image& image, const TiffWriteOptions& options) {
  auto bytes = EncodeTiff(image, options);
  if (!bytes) return Error{path + ": " + bytes.message()};
  return WriteFileBytes(path, *bytes);
}

}  // namespace shl
