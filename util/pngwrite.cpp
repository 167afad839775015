#include "util/pngwrite.h"

#include <zlib.h>

#include <algorithm>


namespace shl {
namespace {

void PutBig32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 3; i >= 0; --i) out.push_back(uint8_t(v >> (8 * i)));
}

// One chunk: length, type, data, and the CRC of type and data.
void PutChunk(std::vector<uint8_t>& out, const char type[4], const uint8_t* data, size_t size) {
  PutBig32(out, uint32_t(size));
  const size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data, data + size);
  PutBig32(out, uint32_t(crc32(0, &out[start], uInt(size + 4))));
}

}  // namespace

Expected<std::vector<uint8_t>> EncodePng(const Image& img, const PngWriteOptions& o) {
  if (img.width <= 0 || img.height <= 0 || img.channels < 1 || img.channels > 4 ||
      img.pixels.size() != size_t(img.width) * img.height * img.channels)
    return Error{"a PNG image has 1 to 4 channels and at least one pixel"};
  if (o.type != SampleType::UInt8 && o.type != SampleType::UInt16)
    return Error{"PNG files hold 8 or 16-bit samples"};
  // PNG's dimensions are 31-bit; the whole stream is built in memory.
  if (double(img.width) * img.height * img.channels > 1.0e9)
    return Error{"an image of " + std::to_string(img.width) + " x " + std::to_string(img.height) +
                 " is too large for the PNG writer"};
  const bool sixteen = o.type == SampleType::UInt16;
  const uint32_t max = sixteen ? 65535 : 255;
  const size_t c = size_t(img.channels), bytesPer = sixteen ? 2 : 1;
  const size_t pixelBytes = c * bytesPer, rowBytes = size_t(img.width) * pixelBytes;
  const bool unassociate = o.alphaChannel >= 0 && o.alphaChannel < img.channels;

  // Filtered scanlines: each row starts with its filter type, 1 ("Sub": each
  // byte minus the same byte of the pixel to its left).
  std::vector<uint8_t> raw((rowBytes + 1) * size_t(img.height));
  std::vector<uint32_t> q(size_t(img.width) * c);
  std::vector<uint8_t> row(rowBytes);
  for (int y = 0; y < img.height; ++y) {
    const float* in = img.At(0, y);
    for (size_t i = 0; i < q.size(); ++i) q[i] = QuantizeUnsigned(in[i], float(max));
    if (unassociate)
      for (size_t p = 0; p < size_t(img.width); ++p) {
        uint32_t* px = &q[p * c];
        const uint32_t a = px[o.alphaChannel];
        if (a == 0) continue;
        for (size_t k = 0; k < c; ++k)
          if (int(k) != o.alphaChannel) px[k] = std::min(max, px[k] * max / a);
      }
    for (size_t i = 0; i < q.size(); ++i) {
      if (sixteen)
        row[2 * i] = uint8_t(q[i] >> 8), row[2 * i + 1] = uint8_t(q[i]);  // big-endian
      else
        row[i] = uint8_t(q[i]);
    }
    uint8_t* out = &raw[size_t(y) * (rowBytes + 1)];
    out[0] = 1;
    for (size_t i = 0; i < rowBytes; ++i) out[1 + i] = uint8_t(row[i] - (i >= pixelBytes ? row[i - pixelBytes] : 0));
  }
  uLongf packedSize = compressBound(uLong(raw.size()));
  std::vector<uint8_t> packed(packedSize);
  // Level 3: close to the default level's size in a third of its time.
  if (compress2(packed.data(), &packedSize, raw.data(), uLong(raw.size()), 3) != Z_OK)
    return Error{"deflate failed"};
  packed.resize(packedSize);

  static const uint8_t kColourType[] = {0, 0, 4, 2, 6};  // grey, grey+alpha, RGB, RGBA
  std::vector<uint8_t> header;
  PutBig32(header, uint32_t(img.width));
  PutBig32(header, uint32_t(img.height));
  header.insert(header.end(), {uint8_t(sixteen ? 16 : 8), kColourType[c], 0, 0, 0});  // deflate, adaptive, no interlace

  std::vector<uint8_t> file = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  file.reserve(packed.size() + 64);
  PutChunk(file, "IHDR", header.data(), header.size());
  PutChunk(file, "IDAT", packed.data(), packed.size());
  PutChunk(file, "IEND", nullptr, 0);
  return file;
}

Status WritePng(const std::string& path, const Image& image, const PngWriteOptions& options) {
  auto bytes = EncodePng(image, options);
  if (!bytes) return Error{path + ": " + bytes.message()};
  return WriteFileBytes(path, *bytes);
}

}  // namespace shl
