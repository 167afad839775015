#include "ptc/ptcio.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstring>

namespace shl::ptcdetail {

static_assert(std::endian::native == std::endian::little,
              "the .ptc reader/writer copies little-endian fields directly");

namespace {

void PutI32(std::vector<uint8_t>& out, int32_t v) {
  uint8_t b[4];
  std::memcpy(b, &v, 4);
  out.insert(out.end(), b, b + 4);
}
void PutF32(std::vector<uint8_t>& out, float v) {
  uint8_t b[4];
  std::memcpy(b, &v, 4);
  out.insert(out.end(), b, b + 4);
}

}  // namespace

struct GzipSink::Impl {
  AtomicFile* out = nullptr;
  z_stream z;
  bool open = false;
  std::vector<uint8_t> buf;
  ~Impl() {
    if (open) deflateEnd(&z);
  }
};

GzipSink::GzipSink() : impl_(std::make_unique<Impl>()) {}
GzipSink::~GzipSink() = default;

Status GzipSink::Begin(AtomicFile* out, int level) {
  Impl& im = *impl_;
  im.out = out;
  std::memset(&im.z, 0, sizeof im.z);
  if (deflateInit2(&im.z, std::clamp(level, 1, 9), Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    return MakeError(out->FinalPath() + ": cannot initialise zlib");
  im.open = true;
  im.buf.resize(1 << 18);
  return {};
}

Status GzipSink::Write(const void* data, size_t n, bool finish) {
  Impl& im = *impl_;
  im.z.next_in = static_cast<Bytef*>(const_cast<void*>(data));
  im.z.avail_in = unsigned(n);
  for (;;) {
    im.z.next_out = im.buf.data();
    im.z.avail_out = unsigned(im.buf.size());
    const int rc = deflate(&im.z, finish ? Z_FINISH : Z_NO_FLUSH);
    if (rc == Z_STREAM_ERROR) return MakeError(im.out->FinalPath() + ": zlib error");
    if (Status s = im.out->Write(im.buf.data(), im.buf.size() - im.z.avail_out); !s) return s;
    if (finish ? rc == Z_STREAM_END : (im.z.avail_in == 0 && im.z.avail_out != 0)) break;
  }
  return {};
}

std::vector<uint8_t> SerializeHeader(const PtcHeader& h, int version) {
  std::vector<uint8_t> out;
  out.reserve(PtcHeaderBytes(h, version));
  const char magic[4] = {'p', 'p', 't', 'c'};
  out.insert(out.end(), magic, magic + 4);
  PutI32(out, version);
  const double count = double(h.numPoints);
  uint8_t b[8];
  std::memcpy(b, &count, 8);
  out.insert(out.end(), b, b + 8);
  for (float v : h.bbox) PutF32(out, v);
  if (version >= 1)
    for (float v : h.unknownV1) PutF32(out, v);
  if (version >= 2) {
    PutF32(out, h.maxRadius);
    const uint8_t filler[4] = {0xEF, 0xBE, 0xAD, 0xDE};  // 0xDEADBEEF, little-endian
    for (int i = 0; i < 32; ++i) out.insert(out.end(), filler, filler + 4);
  }
  for (float v : h.world2eye) PutF32(out, v);
  for (float v : h.world2ndc) PutF32(out, v);
  for (float v : h.format) PutF32(out, v);
  PutI32(out, int32_t(h.variables.size()));
  PutI32(out, h.datasize);
  for (const PtcVariable& v : h.variables) {
    std::string line = std::string(PtcTypeName(v.type)) + " " + v.name + "\n";
    out.insert(out.end(), line.begin(), line.end());
  }
  if (version >= 1)
    for (float v : h.unknownAfterSpecs) PutF32(out, v);
  return out;
}

}  // namespace shl::ptcdetail
