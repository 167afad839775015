#include "ptc/ptcfile.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "ptc/ptcio.h"
#include "util/atomicfile.h"
#include "util/filecheck.h"

namespace shl {

using ptcdetail::ByteSource;

// ---------------------------------------------------------------- types

namespace {
struct TypeInfo {
  PtcType type;
  std::string_view name;
  int size;
};
constexpr TypeInfo kTypes[] = {
    {PtcType::Float, "float", 1},   {PtcType::Color, "color", 3},  {PtcType::Point, "point", 3},
    {PtcType::Vector, "vector", 3}, {PtcType::Normal, "normal", 3}, {PtcType::Matrix, "matrix", 16},
};

// Limits that keep a hostile header from driving allocations; far above any
// real cloud (a bake has a few dozen channels).
constexpr int kMaxVariables = 4096;
constexpr int kMaxSpecLine = 1024;
constexpr double kMaxPoints = 9007199254740992.0;  // 2^53: exact in a float64

int32_t GetI32(const uint8_t* p) {
  int32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
float GetF32(const uint8_t* p) {
  float v;
  std::memcpy(&v, p, 4);
  return v;
}

// Offsets of the fields that move between versions.
struct Layout {
  size_t world2eye, world2ndc, format, nvars, datasize, specs;
};
Layout LayoutOf(int version) {
  switch (version) {
    case 0: return {0x28, 0x68, 0xA8, 0xB4, 0xB8, 0xBC};
    case 1: return {0x38, 0x78, 0xB8, 0xC4, 0xC8, 0xCC};
    default: return {0xBC, 0xFC, 0x13C, 0x148, 0x14C, 0x150};
  }
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
}  // namespace

int PtcTypeSize(PtcType type) { return kTypes[int(type)].size; }
std::string_view PtcTypeName(PtcType type) { return kTypes[int(type)].name; }
std::optional<PtcType> ParsePtcType(std::string_view name) {
  for (const TypeInfo& t : kTypes)
    if (t.name == name) return t.type;
  return std::nullopt;
}

// ---------------------------------------------------------------- header

Status PtcHeader::AddVariable(PtcType type, std::string name) {
  if (name.empty()) return MakeError("empty variable name");
  for (char c : name)
    if (c <= ' ' || c >= 127)
      return MakeError("variable name '" + name + "' contains white space or a non-printable byte");
  if (FindVariable(name)) return MakeError("duplicate variable name '" + name + "'");
  if (variables.size() >= size_t(kMaxVariables)) return MakeError("too many variables");
  variables.push_back({type, std::move(name), datasize});
  datasize += PtcTypeSize(type);
  return {};
}

const PtcVariable* PtcHeader::FindVariable(std::string_view name) const {
  for (const PtcVariable& v : variables)
    if (v.name == name) return &v;
  return nullptr;
}

bool PtcHeader::SameVariables(const PtcHeader& o) const {
  if (variables.size() != o.variables.size()) return false;
  for (size_t i = 0; i < variables.size(); ++i)
    if (variables[i].type != o.variables[i].type || variables[i].name != o.variables[i].name)
      return false;
  return true;
}

size_t PtcHeaderBytes(const PtcHeader& header, int version) {
  size_t n = LayoutOf(version).specs;
  for (const PtcVariable& v : header.variables) n += PtcTypeName(v.type).size() + v.name.size() + 2;
  if (version >= 1) n += 8;
  return n;
}

// ---------------------------------------------------------------- normals

PackedNormal PackNormal(const float nIn[3]) {
  const double x = nIn[0], y = nIn[1], z = nIn[2];
  const double len = std::sqrt(x * x + y * y + z * z);
  if (!(len > 0) || !std::isfinite(len)) return {65535, 65535};
  const double nx = x / len, ny = y / len, nz = z / len;
  // The format's rounding: int(v + 0.5) on non-negative values.
  int phi = int((std::atan2(nx, ny) / (2 * kPi) + 0.5) * 65535 + 0.5);
  int iz = int((nz + 1) / 2 * 65535 + 0.5);
  phi = std::clamp(phi, 0, 65535);
  iz = std::clamp(iz, 0, 65535);
  // (65535, 65535) is the zero-normal sentinel; phi 0 and 65535 are the same angle.
  if (phi == 65535 && iz == 65535) phi = 0;
  return {uint16_t(phi), uint16_t(iz)};
}

void UnpackNormal(PackedNormal p, float n[3]) {
  if (p.phi == 65535 && p.z == 65535) {
    n[0] = n[1] = n[2] = 0;
    return;
  }
  const double nz = 2.0 * p.z / 65535.0 - 1.0;
  const double angle = 2 * kPi * (p.phi / 65535.0 - 0.5);
  const double s = std::sqrt(std::max(0.0, 1 - nz * nz));
  n[0] = float(s * std::sin(angle));
  n[1] = float(s * std::cos(angle));
  n[2] = float(nz);
}

// ---------------------------------------------------------------- reader

struct PtcReader::Impl {
  std::string path;
  PtcHeader header;
  std::unique_ptr<ByteSource> source;
  bool gzip = false;
  bool sizeKnown = false;   // plain file: size checked against the count at Open
  std::vector<uint8_t> buffer;
  size_t bufPos = 0, bufEnd = 0;
  bool sourceDone = false;
  uint64_t offset = 0;      // stream offset of buffer[bufPos]
  uint64_t headerBytes = 0;
  uint64_t pointsRead = 0;
  size_t recordBytes = 20;
  bool failed = false;
  std::string failure;

  Error Fail(uint64_t at, const std::string& what) {
    return MakeError(SourceLocation{path, 0, 0, int64_t(at)}, what);
  }

  // Ensures at least n bytes are buffered unless the stream ends; returns the
  // number available (<= n only at the end).
  size_t Want(size_t n) {
    if (bufEnd - bufPos >= n) return n;
    if (bufPos > 0) {
      std::memmove(buffer.data(), buffer.data() + bufPos, bufEnd - bufPos);
      bufEnd -= bufPos;
      bufPos = 0;
    }
    if (buffer.size() < n) buffer.resize(n);
    while (!sourceDone && bufEnd < buffer.size()) {
      size_t got = source->Read(buffer.data() + bufEnd, buffer.size() - bufEnd);
      bufEnd += got;
      if (got == 0 || !source->error().empty()) sourceDone = true;
      if (bufEnd >= n) break;
    }
    return std::min(n, bufEnd);
  }
  const uint8_t* Take(size_t n) {
    const uint8_t* p = buffer.data() + bufPos;
    bufPos += n;
    offset += n;
    return p;
  }
  // The stream error (gzip corruption, I/O) as a message at the current offset.
  std::optional<Error> SourceError() {
    if (source->error().empty()) return std::nullopt;
    return Fail(offset + (bufEnd - bufPos), source->error());
  }

  Status ReadHeader(std::optional<uint64_t> totalSize);
};

Status PtcReader::Impl::ReadHeader(std::optional<uint64_t> totalSize) {
  buffer.resize(4096);
  size_t got = Want(8);
  if (auto e = SourceError()) return *e;
  if (got < 4 || std::memcmp(buffer.data() + bufPos, "pptc", 4) != 0) {
    const std::string_view magic(reinterpret_cast<const char*>(buffer.data() + bufPos), std::min<size_t>(got, 4));
    return Fail(0, "not a point cloud: magic is '" + PrintableText(magic) + "', expected 'pptc'");
  }
  if (got < 8) return Fail(got, "file ends inside the header (" + std::to_string(got) + " bytes)");
  const int version = GetI32(buffer.data() + bufPos + 4);
  if (version < 0 || version > 2)
    return Fail(4, "unsupported version " + std::to_string(version) +
                       " (versions 0, 1 and 2 of unorganized point clouds are supported; "
                       "organized clouds are not)");
  const Layout lay = LayoutOf(version);
  got = Want(lay.specs);
  if (auto e = SourceError()) return *e;
  if (got < lay.specs)
    return Fail(offset + got, "file ends inside the header (version " + std::to_string(version) + " needs " +
                                  std::to_string(lay.specs) + " bytes before the variable specs)");
  const uint8_t* h = Take(lay.specs);
  header.version = version;
  double count;
  std::memcpy(&count, h + 8, 8);
  if (!(count >= 0) || count > kMaxPoints || count != std::floor(count))
    return Fail(8, "invalid point count " + Num(count) + " (must be a whole number between 0 and 2^53)");
  header.numPoints = uint64_t(count);
  for (int i = 0; i < 6; ++i) header.bbox[i] = GetF32(h + 0x10 + 4 * i);
  if (version >= 1)
    for (int i = 0; i < 4; ++i) header.unknownV1[i] = GetF32(h + 0x28 + 4 * i);
  if (version >= 2) header.maxRadius = GetF32(h + 0x38);
  for (int i = 0; i < 16; ++i) header.world2eye[i] = GetF32(h + lay.world2eye + 4 * i);
  for (int i = 0; i < 16; ++i) header.world2ndc[i] = GetF32(h + lay.world2ndc + 4 * i);
  for (int i = 0; i < 3; ++i) header.format[i] = GetF32(h + lay.format + 4 * i);
  const int nvars = GetI32(h + lay.nvars);
  const int datasize = GetI32(h + lay.datasize);
  if (nvars < 0 || nvars > kMaxVariables)
    return Fail(lay.nvars, "invalid number of variables " + std::to_string(nvars) + " (0 to " +
                               std::to_string(kMaxVariables) + " allowed)");
  if (datasize < 0) return Fail(lay.datasize, "negative datasize " + std::to_string(datasize));

  // Variable specs: nvars lines "type name\n".
  for (int i = 0; i < nvars; ++i) {
    const uint64_t lineStart = offset;
    std::string line;
    for (;;) {
      if (Want(1) < 1) {
        if (auto e = SourceError()) return *e;
        return Fail(offset, "file ends inside variable spec " + std::to_string(i + 1) + " of " +
                                std::to_string(nvars));
      }
      const uint8_t c = *Take(1);
      if (c == '\n') break;
      if (c < 32 || c >= 127)
        return Fail(offset - 1, "non-printable byte in variable spec " + std::to_string(i + 1) + " of " +
                                    std::to_string(nvars));
      if (line.size() >= size_t(kMaxSpecLine))
        return Fail(lineStart, "variable spec " + std::to_string(i + 1) + " is longer than " +
                                   std::to_string(kMaxSpecLine) + " bytes");
      line += char(c);
    }
    const size_t space = line.find(' ');
    if (space == std::string::npos)
      return Fail(lineStart, "variable spec '" + line + "' is not '<type> <name>'");
    const std::string typeName = line.substr(0, space);
    const auto type = ParsePtcType(typeName);
    if (!type) return Fail(lineStart, "unknown variable type '" + typeName + "'");
    if (Status s = header.AddVariable(*type, line.substr(space + 1)); !s)
      return Fail(lineStart + space + 1, s.message());
  }
  if (header.datasize != datasize)
    return Fail(lay.datasize, "datasize " + std::to_string(datasize) +
                                  " disagrees with the variable types, which add up to " +
                                  std::to_string(header.datasize) + " floats");
  if (version >= 1) {
    if (Want(8) < 8) {
      if (auto e = SourceError()) return *e;
      return Fail(offset, "file ends inside the header (8 bytes after the variable specs)");
    }
    const uint8_t* p = Take(8);
    header.unknownAfterSpecs = {GetF32(p), GetF32(p + 4)};
  }
  headerBytes = offset;
  recordBytes = PtcRecordBytes(header.datasize);
  // Read in chunks of several records (but no more than a small file holds).
  size_t chunk = size_t(1) << 18;
  if (totalSize) chunk = size_t(std::min<uint64_t>(chunk, *totalSize - headerBytes + 1));
  buffer.resize(std::max(chunk, 2 * recordBytes));

  if (totalSize) {
    sizeKnown = true;
    const uint64_t dataBytes = *totalSize - headerBytes;
    const uint64_t readable = dataBytes / recordBytes;
    if (readable < header.numPoints)
      return Fail(headerBytes + readable * recordBytes,
                  "truncated point data: the header claims " + std::to_string(header.numPoints) +
                      " points but only " + std::to_string(readable) + " are readable (" +
                      std::to_string(dataBytes) + " bytes of point data, " + std::to_string(recordBytes) +
                      " per point)");
    const uint64_t expected = header.numPoints * recordBytes;
    if (dataBytes > expected)
      return Fail(headerBytes + expected, std::to_string(dataBytes - expected) +
                                              " bytes of trailing data after the last of " +
                                              std::to_string(header.numPoints) + " points");
  }
  return {};
}

PtcReader::PtcReader() = default;
PtcReader::~PtcReader() = default;
PtcReader::PtcReader(PtcReader&&) noexcept = default;
PtcReader& PtcReader::operator=(PtcReader&&) noexcept = default;


Expected<PtcReader> PtcReader::Open(const std::string& path) {
  // Only regular files: the header is checked against the file's size, and
  // /dev/zero would read as an endless stream of empty records.
  if (Status s = CheckRegularFile(path); !s) return s;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return MakeError(path + ": cannot open: " + std::strerror(errno));
  uint8_t magic[2] = {0, 0};
  size_t n = std::fread(magic, 1, 2, f);
  std::optional<uint64_t> size;
  if (std::fseek(f, 0, SEEK_END) == 0) {
    long end = std::ftell(f);
    if (end >= 0) size = uint64_t(end);
  }
  if (std::fseek(f, 0, SEEK_SET) != 0) {
    std::fclose(f);
    return MakeError(path + ": cannot seek (point clouds must be regular files)");
  }
  PtcReader r;
  r.impl_ = std::make_unique<Impl>();
  Impl& im = *r.impl_;
  im.path = path;
  im.gzip = n == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
  im.source = ptcdetail::FileSource(f);
  if (im.gzip) im.source = ptcdetail::GzipSource(std::move(im.source));
  if (Status s = im.ReadHeader(im.gzip ? std::nullopt : size); !s) return Error{s.message()};
  return r;
}

Expected<PtcReader> PtcReader::OpenMemory(const void* data, size_t size, std::string name) {
  PtcReader r;
  r.impl_ = std::make_unique<Impl>();
  Impl& im = *r.impl_;
  im.path = std::move(name);
  const uint8_t* b = static_cast<const uint8_t*>(data);
  im.gzip = size >= 2 && b[0] == 0x1f && b[1] == 0x8b;
  im.source = ptcdetail::MemorySource(data, size);
  if (im.gzip) im.source = ptcdetail::GzipSource(std::move(im.source));
  if (Status s = im.ReadHeader(im.gzip ? std::nullopt : std::optional<uint64_t>(size)); !s)
    return Error{s.message()};
  return r;
}

const PtcHeader& PtcReader::header() const { return impl_->header; }
const std::string& PtcReader::path() const { return impl_->path; }
bool PtcReader::compressed() const { return impl_->gzip; }
uint64_t PtcReader::pointsRead() const { return impl_->pointsRead; }
uint64_t PtcReader::byteOffset() const { return impl_->offset; }
bool PtcReader::countVerified() const { return impl_->sizeKnown; }

// Validates and consumes the next record; rec points into the buffer until
// the next call.
Expected<bool> PtcReader::NextRecord(const uint8_t*& rec) {
  if (!impl_) return MakeError("read from a point cloud reader that is not open");
  Impl& im = *impl_;
  if (im.failed) return Error{im.failure};
  auto fail = [&](Error e) -> Expected<bool> {
    im.failed = true;
    im.failure = e.message;
    return e;
  };
  if (im.pointsRead == im.header.numPoints) {
    // The end: anything left over is trailing garbage (plain files were
    // checked at Open; gzip streams are checked here).
    if (!im.sizeKnown) {
      uint64_t extra = 0;
      bool more = false;
      while (size_t got = im.Want(std::min<size_t>(im.buffer.size(), 1 << 20))) {
        extra += got;
        im.bufPos = im.bufEnd = 0;
        if (extra >= (1u << 24)) {  // enough to say so; do not inflate a bomb
          more = true;
          break;
        }
      }
      if (auto e = im.SourceError(); e && extra == 0) return fail(*e);
      if (extra)
        return fail(im.Fail(im.offset, (more ? "more than " : "") + std::to_string(extra) +
                                           " bytes of trailing data after the last of " +
                                           std::to_string(im.header.numPoints) + " points"));
    }
    return false;
  }
  const size_t size = im.recordBytes;
  if (im.Want(size) < size) {
    if (auto e = im.SourceError()) return fail(*e);
    return fail(im.Fail(im.offset, "truncated point data: the header claims " +
                                       std::to_string(im.header.numPoints) + " points but only " +
                                       std::to_string(im.pointsRead) + " are readable"));
  }
  const uint64_t at = im.offset;
  const uint8_t* p = im.Take(size);
  float pos[3], r;
  std::memcpy(pos, p, 12);
  std::memcpy(&r, p + 16, 4);
  if (!std::isfinite(pos[0]) || !std::isfinite(pos[1]) || !std::isfinite(pos[2]))
    return fail(im.Fail(at, "point " + std::to_string(im.pointsRead) + " has a non-finite position (" +
                                Num(pos[0]) + " " + Num(pos[1]) + " " + Num(pos[2]) + ")"));
  if (!std::isfinite(r))
    return fail(im.Fail(at + 16, "point " + std::to_string(im.pointsRead) + " has a non-finite radius"));
  ++im.pointsRead;
  rec = p;
  return true;
}

Expected<bool> PtcReader::ReadPoint(float* position, float* normal, float* radius, float* data) {
  const uint8_t* p = nullptr;
  Expected<bool> more = NextRecord(p);
  if (!more || !*more) return more;
  if (position) std::memcpy(position, p, 12);
  if (normal) {
    PackedNormal pn;
    std::memcpy(&pn.phi, p + 12, 2);
    std::memcpy(&pn.z, p + 14, 2);
    UnpackNormal(pn, normal);
  }
  if (radius) std::memcpy(radius, p + 16, 4);
  if (data && impl_->header.datasize) std::memcpy(data, p + 20, 4 * size_t(impl_->header.datasize));
  return true;
}

Expected<bool> PtcReader::ReadRecord(void* record) {
  const uint8_t* p = nullptr;
  Expected<bool> more = NextRecord(p);
  if (more && *more) std::memcpy(record, p, impl_->recordBytes);
  return more;
}

// ---------------------------------------------------------------- writer


struct PtcWriter::Impl {
  std::string path;
  PtcHeader header;
  PtcWriteOptions options;
  AtomicFile out;
  // gzip, or an output that cannot seek back to its header (a FIFO,
  // /dev/null): the records wait in an unlinked temporary.
  FILE* spool = nullptr;
  ~Impl() {
    if (spool) std::fclose(spool);
  }
  std::vector<uint8_t> buffer;
  size_t headerBytes = 0;
  uint64_t count = 0;
  Vec3 lo{0}, hi{0};
  float maxRadius = 0;
  bool finished = false;

  Status Append(const float* position, PackedNormal pn, float radius, const void* data);
  Status Flush() {
    if (!spool) {
      Status s = out.Write(buffer.data(), buffer.size());
      buffer.clear();
      return s;
    }
    const size_t n = buffer.size();
    const bool ok = n == 0 || std::fwrite(buffer.data(), 1, n, spool) == n;
    buffer.clear();
    if (!ok) return MakeError(path + ": cannot write the temporary spool file: " + std::strerror(errno));
    return {};
  }
};

PtcWriter::PtcWriter() = default;
PtcWriter::~PtcWriter() = default;
PtcWriter::PtcWriter(PtcWriter&&) noexcept = default;
PtcWriter& PtcWriter::operator=(PtcWriter&&) noexcept = default;

Expected<PtcWriter> PtcWriter::Create(const std::string& path, const PtcHeader& header,
                                      const PtcWriteOptions& options) {
  if (options.version < 0 || options.version > 2)
    return MakeError(path + ": cannot write version " + std::to_string(options.version) + " (0, 1 or 2)");
  // Re-derive offsets and datasize from the variables so they cannot disagree.
  PtcHeader h = header;
  h.variables.clear();
  h.datasize = 0;
  for (const PtcVariable& v : header.variables)
    if (Status s = h.AddVariable(v.type, v.name); !s) return MakeError(path + ": " + s.message());
  h.version = options.version;
  h.numPoints = 0;
  h.bbox = {0, 0, 0, 0, 0, 0};
  h.maxRadius = 0;

  PtcWriter w;
  w.impl_ = std::make_unique<Impl>();
  Impl& im = *w.impl_;
  im.path = path;
  im.header = h;
  im.options = options;
  if (Status s = im.out.Open(path); !s) return Error{s.message()};
  if (options.gzip || !im.out.Seekable()) {
    // Beside the output (same file system, same space budget), unlinked at
    // once so that nothing is left behind whatever happens; for an output
    // written through (nothing beside /dev/null) in the temporary folder.
    if (im.out.TempPath().empty()) {
      im.spool = std::tmpfile();
    } else {
      const std::string spoolPath = im.out.TempPath() + ".spool";
      im.spool = std::fopen(spoolPath.c_str(), "w+b");
      std::remove(spoolPath.c_str());
    }
    if (!im.spool) return MakeError(path + ": cannot create a spool file: " + std::strerror(errno));
  } else {
    // A placeholder header of the final size; Finish rewrites it.
    std::vector<uint8_t> bytes = ptcdetail::SerializeHeader(h, h.version);
    if (Status s = im.out.Write(bytes.data(), bytes.size()); !s) return Error{s.message()};
  }
  im.headerBytes = PtcHeaderBytes(h, h.version);
  im.buffer.reserve(1 << 20);
  return w;
}

const PtcHeader& PtcWriter::header() const { return impl_->header; }
uint64_t PtcWriter::pointsWritten() const { return impl_->count; }

Status PtcWriter::Impl::Append(const float* position, PackedNormal pn, float radius, const void* data) {
  if (finished) return MakeError(path + ": write after Finish");
  const Vec3 p(position[0], position[1], position[2]);
  if (!IsFinite(p)) return MakeError(path + ": point " + std::to_string(count) + " has a non-finite position");
  if (!std::isfinite(radius)) return MakeError(path + ": point " + std::to_string(count) + " has a non-finite radius");
  const int ds = header.datasize;
  const size_t rec = PtcRecordBytes(ds);
  const size_t at = buffer.size();
  buffer.resize(at + rec);
  uint8_t* b = buffer.data() + at;
  std::memcpy(b, position, 12);
  std::memcpy(b + 12, &pn.phi, 2);
  std::memcpy(b + 14, &pn.z, 2);
  std::memcpy(b + 16, &radius, 4);
  if (ds) std::memcpy(b + 20, data, 4 * size_t(ds));
  if (count == 0) {
    lo = hi = p;
  } else {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  maxRadius = std::max(maxRadius, radius);
  ++count;
  if (buffer.size() >= (1 << 20)) return Flush();
  return {};
}

Status PtcWriter::WritePoint(const float* position, const float* normal, float radius, const float* data) {
  if (!impl_) return MakeError("write to a point cloud writer that is not open");
  Impl& im = *impl_;
  if (!position) return MakeError(im.path + ": point " + std::to_string(im.count) + ": no position");
  if (im.header.datasize > 0 && !data)
    return MakeError(im.path + ": point " + std::to_string(im.count) + ": no data");
  const float zero[3] = {0, 0, 0};
  return im.Append(position, PackNormal(normal ? normal : zero), radius, data);
}

Status PtcWriter::WriteRecord(const void* record) {
  if (!impl_) return MakeError("write to a point cloud writer that is not open");
  Impl& im = *impl_;
  float p[3], r;
  const auto* b = static_cast<const uint8_t*>(record);
  std::memcpy(p, b, 12);
  std::memcpy(&r, b + 16, 4);
  PackedNormal pn;
  std::memcpy(&pn.phi, b + 12, 2);
  std::memcpy(&pn.z, b + 14, 2);
  return im.Append(p, pn, r, b + 20);
}

Status PtcWriter::Finish() {
  if (!impl_) return MakeError("Finish of a point cloud writer that is not open");
  Impl& im = *impl_;
  if (im.finished) return MakeError(im.path + ": Finish called twice");
  im.finished = true;
  if (Status s = im.Flush(); !s) return s;
  PtcHeader& h = im.header;
  h.numPoints = im.count;
  h.bbox = {im.lo.x, im.lo.y, im.lo.z, im.hi.x, im.hi.y, im.hi.z};
  h.maxRadius = im.maxRadius;
  const std::vector<uint8_t> head = ptcdetail::SerializeHeader(h, h.version);
  if (!im.spool) {
    if (std::fseek(im.out.Stream(), 0, SEEK_SET) != 0)
      return MakeError(im.path + ": cannot seek to rewrite the header");
    if (Status s = im.out.Write(head.data(), head.size()); !s) return s;
    return im.out.Commit();
  }
  // The header, then the spooled records: deflated, or as they are.
  ptcdetail::GzipSink sink;
  const bool gzip = im.options.gzip;
  if (gzip)
    if (Status s = sink.Begin(&im.out, im.options.gzipLevel); !s) return s;
  auto put = [&](const void* data, size_t n, bool last) {
    return gzip ? sink.Write(data, n, last) : im.out.Write(data, n);
  };
  if (Status s = put(head.data(), head.size(), false); !s) return s;
  FILE* spool = im.spool;
  if (std::fflush(spool) != 0 || std::fseek(spool, 0, SEEK_SET) != 0)
    return MakeError(im.path + ": cannot rewind the spool file");
  std::vector<uint8_t> chunk(1 << 20);
  for (;;) {
    size_t got = std::fread(chunk.data(), 1, chunk.size(), spool);
    if (got == 0) {
      if (std::ferror(spool)) return MakeError(im.path + ": cannot read the spool file");
      break;
    }
    if (Status s = put(chunk.data(), got, false); !s) return s;
  }
  if (gzip)
    if (Status s = sink.Write(nullptr, 0, true); !s) return s;
  std::fclose(im.spool);
  im.spool = nullptr;
  return im.out.Commit();
}

// ---------------------------------------------------------------- cloud

int PtcCloud::ChannelIndex(std::string_view name) const {
  for (size_t i = 0; i < header.variables.size(); ++i)
    if (header.variables[i].name == name) return int(i);
  return -1;
}

Expected<PtcCloud> LoadPtc(const std::string& path) {
  Expected<PtcReader> r = PtcReader::Open(path);
  if (!r) return Error{r.message()};
  return LoadPtc(*r);
}

Expected<PtcCloud> LoadPtc(PtcReader& reader) {
  PtcCloud c;
  c.header = reader.header();
  const size_t nv = c.header.variables.size();
  c.channels.resize(nv);
  // Reserve for the claim only when Open checked it against the file size; a
  // gzip stream's claim is unchecked, so the arrays grow as points arrive.
  // (reserve + push_back touches each page once; resize would zero it first.)
  const size_t reserve = size_t(std::min<uint64_t>(c.header.numPoints, reader.countVerified() ? UINT64_MAX : 4096));
  c.positions.reserve(reserve);
  c.normals.reserve(reserve);
  c.radii.reserve(reserve);
  for (size_t v = 0; v < nv; ++v) c.channels[v].reserve(reserve * size_t(c.header.variables[v].size()));
  std::vector<uint8_t> rec(PtcRecordBytes(c.header.datasize));
  std::vector<float> dataBuf(size_t(c.header.datasize));
  for (;;) {
    Expected<bool> more = reader.ReadRecord(rec.data());
    if (!more) return Error{more.message()};
    if (!*more) break;
    Vec3 p, n;
    float r;
    std::memcpy(&p.x, rec.data(), 12);
    PackedNormal pn;
    std::memcpy(&pn.phi, rec.data() + 12, 2);
    std::memcpy(&pn.z, rec.data() + 14, 2);
    UnpackNormal(pn, &n.x);
    std::memcpy(&r, rec.data() + 16, 4);
    c.positions.push_back(p);
    c.normals.push_back(n);
    c.radii.push_back(r);
    const float* data = dataBuf.data();
    if (!dataBuf.empty()) std::memcpy(dataBuf.data(), rec.data() + 20, 4 * dataBuf.size());
    for (size_t v = 0; v < nv; ++v) {
      const PtcVariable& var = c.header.variables[v];
      if (var.type == PtcType::Float) c.channels[v].push_back(data[var.offset]);
      else c.channels[v].insert(c.channels[v].end(), data + var.offset, data + var.offset + var.size());
    }
  }
  return c;
}

Status SavePtc(const std::string& path, const PtcCloud& cloud, const PtcWriteOptions& options) {
  Expected<PtcWriter> w = PtcWriter::Create(path, cloud.header, options);
  if (!w) return w.status();
  const PtcHeader& h = w->header();
  const size_t n = cloud.size();
  bool consistent = cloud.normals.size() == n && cloud.radii.size() == n && cloud.channels.size() == h.variables.size();
  for (size_t v = 0; consistent && v < h.variables.size(); ++v)
    consistent = cloud.channels[v].size() == n * size_t(h.variables[v].size());
  if (!consistent) return MakeError(path + ": inconsistent cloud: arrays and variables disagree in size");
  std::vector<float> data(size_t(h.datasize));
  for (size_t i = 0; i < cloud.size(); ++i) {
    for (size_t v = 0; v < h.variables.size(); ++v) {
      const int sz = h.variables[v].size();
      std::memcpy(data.data() + h.variables[v].offset, cloud.channels[v].data() + i * sz, 4 * size_t(sz));
    }
    if (Status s = w->WritePoint(&cloud.positions[i].x, &cloud.normals[i].x, cloud.radii[i], data.data()); !s)
      return s;
  }
  return w->Finish();
}

}  // namespace shl
