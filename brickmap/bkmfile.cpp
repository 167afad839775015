// Writing and reading .bkm files (layout: docs/brickmap.md, brickmap/format.h).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>

#include <zlib.h>

#include "brickmap/format.h"
#include "brickmap/store.h"
#include "util/atomicfile.h"
#include "util/filecheck.h"
#include "util/parallel.h"

namespace shl {

namespace bkm {

// The fuzz target builds this file with SHL_BKM_FUZZING so that mutated
// inputs get past the checksums and exercise the structural checks.
#ifdef SHL_BKM_FUZZING
constexpr bool kCheckCrc = false;
#else
constexpr bool kCheckCrc = true;
#endif

uint32_t Crc32(const void* data, size_t bytes, uint32_t crc) {
  const auto* p = static_cast<const Bytef*>(data);
  while (bytes > 0) {
    const uInt chunk = uInt(std::min<size_t>(bytes, 1u << 30));
    crc = uint32_t(crc32(crc, p, chunk));
    p += chunk;
    bytes -= chunk;
  }
  return crc;
}

void EncodeBrick(const Brick& brick, int stride, bool normals, std::vector<uint8_t>& out) {
  out.clear();
  out.reserve(BrickBytes(brick.count, stride, normals));
  for (uint64_t w : brick.mask) Put(out, w);
  for (uint32_t v = 0; v < brick.count; ++v) {
    const float* values = brick.Values(int(v));
    for (int c = 0; c < stride; ++c) Put(out, values[c]);
    if (normals) {
      const auto n = brick.Normal(int(v));
      out.insert(out.end(), {uint8_t(n[0]), uint8_t(n[1]), uint8_t(n[2]), uint8_t(0)});
    }
  }
}

Expected<std::shared_ptr<const Brick>> DecodeBrick(const uint8_t* bytes, const TocEntry& e, int stride,
                                                   bool normals, const std::string& where) {
  if (kCheckCrc && Crc32(bytes, e.size) != e.crc) return MakeError(where + " is damaged (checksum mismatch)");
  auto brick = std::make_shared<Brick>();
  for (int i = 0; i < 8; ++i) brick->mask[i] = Get<uint64_t>(bytes + 8 * i);
  brick->FinishMask();
  if (brick->count != e.voxels)
    return MakeError(where + ": occupancy mask has " + std::to_string(brick->count) + " voxels, table says " +
                     std::to_string(e.voxels));
  brick->record = uint32_t(stride + (normals ? 1 : 0));
  brick->records.resize(size_t(e.voxels) * brick->record);
  const uint8_t* p = bytes + 64;
  for (uint32_t v = 0; v < e.voxels; ++v) {
    float* values = brick->Values(int(v));
    for (int c = 0; c < stride; ++c, p += 4) {
      values[c] = Get<float>(p);
      if (!std::isfinite(values[c])) return MakeError(where + ": holds a value that is not finite");
    }
    if (normals) {
      std::array<int8_t, 4> n;
      for (int c = 0; c < 4; ++c) n[c] = int8_t(p[c]);
      if (n[0] == -128 || n[1] == -128 || n[2] == -128 || n[3] != 0)
        return MakeError(where + ": holds a malformed normal");
      brick->SetNormal(int(v), n);
      p += 4;
    }
  }
  return std::shared_ptr<const Brick>(std::move(brick));
}

}  // namespace bkm

using namespace bkm;

Status WriteBrickMap(const std::string& path, const BrickMapData& map) {
  const BrickMapInfo& info = map.info;
  const size_t nodeCount = map.nodes.size();
  if (nodeCount == 0 || map.bricks.size() != nodeCount) return MakeError(path + ": brick map has no bricks");
  // Never write what Parse() would reject.
  if (info.channels.size() > kMaxChannels || info.stride > int(kMaxStride))
    return MakeError(path + ": too many channels for a brick map (" + std::to_string(info.channels.size()) +
                     " channels, " + std::to_string(info.stride) + " floats per voxel)");

  // Channel table.
  std::vector<uint8_t> meta;
  for (const Channel& c : info.channels) {
    if (c.name.empty() || c.name.size() > 0xffff) return MakeError(path + ": bad channel name '" + c.name + "'");
    Put(meta, uint8_t(c.type));
    Put(meta, uint8_t(0));
    Put(meta, uint16_t(c.name.size()));
    meta.insert(meta.end(), c.name.begin(), c.name.end());
  }
  while (meta.size() % 8) meta.push_back(0);
  const uint64_t tocOffset = kHeaderSize + meta.size();
  const uint64_t dataOffset = tocOffset + uint64_t(nodeCount) * kTocEntrySize;

  // Table of contents: brick sizes are known from their voxel counts; the
  // CRCs need each brick encoded once (in parallel).
  std::vector<uint32_t> crcs(nodeCount);
  ParallelFor(0, int64_t(nodeCount), 64, [&](int64_t b, int64_t e) {
    std::vector<uint8_t> buf;
    for (int64_t i = b; i < e; ++i) {
      EncodeBrick(*map.bricks[i], info.stride, info.hasNormals, buf);
      crcs[i] = Crc32(buf.data(), buf.size());
    }
  });
  uint64_t offset = dataOffset;
  for (size_t i = 0; i < nodeCount; ++i) {
    const Node& n = map.nodes[i];
    const Brick& b = *map.bricks[i];
    const uint64_t size = BrickBytes(b.count, info.stride, info.hasNormals);
    if (size > 0xffffffffULL) return MakeError(path + ": brick too large");
    Put(meta, offset);
    Put(meta, uint32_t(size));
    Put(meta, crcs[i]);
    Put(meta, n.firstChild);
    Put(meta, n.childMask);
    Put(meta, n.level);
    Put(meta, uint16_t(b.count));
    offset += size;
  }
  const uint64_t fileSize = offset;

  std::vector<uint8_t> header(kMagic, kMagic + 8);  // (insert into an empty vector trips a GCC 12 false warning)
  header.reserve(kHeaderSize);
  Put(header, kVersion);
  Put(header, kHeaderSize);
  Put(header, info.hasNormals ? kFlagNormals : 0u);
  Put(header, uint32_t(kBrickRes));
  Put(header, uint32_t(info.levels));
  Put(header, uint32_t(info.channels.size()));
  Put(header, uint32_t(info.stride));
  Put(header, info.maxError);
  Put(header, info.radiusScale);
  Put(header, uint32_t(0));
  Put(header, uint64_t(nodeCount));
  for (int a = 0; a < 3; ++a) Put(header, info.origin[a]);
  Put(header, info.size);
  Put(header, uint64_t(kHeaderSize));
  Put(header, tocOffset);
  Put(header, dataOffset);
  Put(header, fileSize);
  Put(header, Crc32(meta.data(), meta.size()));
  Put(header, Crc32(header.data(), header.size()));

  AtomicFile file;
  if (Status s = file.Open(path); !s) return s;
  if (Status s = file.Write(header.data(), header.size()); !s) return s;
  if (Status s = file.Write(meta.data(), meta.size()); !s) return s;
  std::vector<uint8_t> buf;
  for (size_t i = 0; i < nodeCount; ++i) {
    EncodeBrick(*map.bricks[i], info.stride, info.hasNormals, buf);
    if (Status s = file.Write(buf.data(), buf.size()); !s) return s;
  }
  return file.Commit();
}

namespace {

// Random access to the bytes of a .bkm image.
class ByteReader {
 public:
  virtual ~ByteReader() = default;
  virtual uint64_t Size() const = 0;
  // Reads exactly `bytes` at offset (false on an I/O error).
  virtual bool ReadAt(uint64_t offset, size_t bytes, uint8_t* dst) const = 0;
};

class MemoryReader final : public ByteReader {
 public:
  explicit MemoryReader(std::vector<uint8_t> bytes) : bytes_(std::move(bytes)) {}
  uint64_t Size() const override { return bytes_.size(); }
  bool ReadAt(uint64_t offset, size_t bytes, uint8_t* dst) const override {
    if (offset > bytes_.size() || bytes > bytes_.size() - offset) return false;
    std::memcpy(dst, bytes_.data() + offset, bytes);
    return true;
  }

 private:
  std::vector<uint8_t> bytes_;
};

class FileReader final : public ByteReader {
 public:
  FileReader(int fd, uint64_t size) : fd_(fd), size_(size) {}
  ~FileReader() override { ::close(fd_); }
  uint64_t Size() const override { return size_; }
  bool ReadAt(uint64_t offset, size_t bytes, uint8_t* dst) const override {
    while (bytes > 0) {  // pread is thread safe: no shared file position
      const ssize_t got = ::pread(fd_, dst, bytes, off_t(offset));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) return false;
      dst += got;
      offset += uint64_t(got);
      bytes -= size_t(got);
    }
    return true;
  }

 private:
  int fd_;
  uint64_t size_;
};

class FileBrickSource final : public BrickSource {
 public:
  FileBrickSource(std::unique_ptr<ByteReader> reader, std::vector<TocEntry> toc, int stride, bool normals,
                  std::string name)
      : reader_(std::move(reader)), toc_(std::move(toc)), stride_(stride), normals_(normals), name_(std::move(name)) {}
  Expected<std::shared_ptr<const Brick>> Load(uint32_t node) const override {
    const TocEntry& e = toc_[node];
    const std::string where = name_ + ": byte " + std::to_string(e.offset) + ": brick " + std::to_string(node);
    std::vector<uint8_t> buf(e.size);
    if (!reader_->ReadAt(e.offset, e.size, buf.data())) return MakeError(where + ": read failed");
    return DecodeBrick(buf.data(), e, stride_, normals_, where);
  }
  size_t DecodedBytes(uint32_t node) const override {
    const size_t v = toc_[node].voxels;
    return sizeof(Brick) + v * (stride_ + (normals_ ? 1 : 0)) * 4;
  }

 private:
  std::unique_ptr<ByteReader> reader_;
  std::vector<TocEntry> toc_;
  int stride_;
  bool normals_;
  std::string name_;
};

class MemoryBrickSource final : public BrickSource {
 public:
  explicit MemoryBrickSource(std::vector<std::shared_ptr<const Brick>> bricks) : bricks_(std::move(bricks)) {}
  Expected<std::shared_ptr<const Brick>> Load(uint32_t node) const override { return bricks_[node]; }
  size_t DecodedBytes(uint32_t node) const override { return bricks_[node]->MemoryBytes(); }

 private:
  std::vector<std::shared_ptr<const Brick>> bricks_;
};

struct Parsed {
  BrickMapInfo info;
  std::vector<Node> nodes;
  std::vector<TocEntry> toc;
};

Expected<Parsed> Parse(const ByteReader& r, const std::string& name) {
  auto at = [&](uint64_t byte, const std::string& what) {
    return MakeError(SourceLocation{name, 0, 0, int64_t(byte)}, what);
  };
  const uint64_t actual = r.Size();
  uint8_t h[kHeaderSize];
  if (actual < kHeaderSize)
    return MakeError(name + ": not a brick map: file has " + std::to_string(actual) + " bytes, less than a header");
  if (!r.ReadAt(0, kHeaderSize, h)) return MakeError(name + ": read failed");
  if (std::memcmp(h, kMagic, 8) != 0) return at(0, "not a brick map (bad magic)");
  const uint32_t version = Get<uint32_t>(h + 8);
  if (version != kVersion)
    return at(8, "unsupported brick map version " + std::to_string(version) + " (this reader knows " +
                     std::to_string(kVersion) + ")");
  if (kCheckCrc && Crc32(h, 124) != Get<uint32_t>(h + 124)) return at(124, "header is damaged (checksum mismatch)");
  Parsed out;
  BrickMapInfo& info = out.info;
  const uint32_t headerSize = Get<uint32_t>(h + 12), flags = Get<uint32_t>(h + 16), res = Get<uint32_t>(h + 20);
  const uint32_t levels = Get<uint32_t>(h + 24), channels = Get<uint32_t>(h + 28), stride = Get<uint32_t>(h + 32);
  const uint64_t nodeCount = Get<uint64_t>(h + 48);
  const uint64_t channelOffset = Get<uint64_t>(h + 88), tocOffset = Get<uint64_t>(h + 96);
  const uint64_t dataOffset = Get<uint64_t>(h + 104), fileSize = Get<uint64_t>(h + 112);
  if (headerSize != kHeaderSize) return at(12, "unexpected header size " + std::to_string(headerSize));
  if (flags & ~kFlagNormals) return at(16, "unknown flags " + std::to_string(flags));
  if (res != kBrickRes) return at(20, "unsupported brick resolution " + std::to_string(res));
  if (Get<uint32_t>(h + 44) != 0) return at(44, "reserved field is not zero");
  if (fileSize != actual)
    return MakeError(name + ": file is " + (actual < fileSize ? "truncated" : "longer than its header says") +
                     ": header says " + std::to_string(fileSize) + " bytes, file has " + std::to_string(actual));
  if (levels < 1 || levels > kMaxDepth + 1) return at(24, "bad level count " + std::to_string(levels));
  if (channels > kMaxChannels) return at(28, "too many channels (" + std::to_string(channels) + ")");
  if (stride > kMaxStride) return at(32, "too many floats per voxel (" + std::to_string(stride) + ")");
  if (channelOffset != kHeaderSize || tocOffset < channelOffset || dataOffset < tocOffset || dataOffset > fileSize)
    return at(88, "section offsets are inconsistent");
  if (nodeCount < 1 || nodeCount > (dataOffset - tocOffset) / kTocEntrySize ||
      nodeCount * kTocEntrySize != dataOffset - tocOffset || nodeCount > 0xffffffffULL)
    return at(48, "node count " + std::to_string(nodeCount) + " does not match the table of contents");
  info.hasNormals = flags & kFlagNormals;
  info.levels = int(levels);
  info.stride = int(stride);
  info.maxError = Get<float>(h + 36);
  info.radiusScale = Get<float>(h + 40);
  for (int a = 0; a < 3; ++a) info.origin[a] = Get<double>(h + 56 + 8 * a);
  info.size = Get<double>(h + 80);
  info.fileSize = actual;
  if (!IsFinite(info.origin) || !std::isfinite(info.size) || !(info.size > 0))
    return at(56, "bad bounds of the root cube");
  if (!(info.maxError >= 0.f) || !std::isfinite(info.maxError)) return at(36, "bad maxerror");
  if (!(info.radiusScale > 0.f) || !std::isfinite(info.radiusScale)) return at(40, "bad radiusscale");

  // Channel table and TOC are checked as one block.
  std::vector<uint8_t> meta(dataOffset - channelOffset);
  if (!r.ReadAt(channelOffset, meta.size(), meta.data())) return MakeError(name + ": read failed");
  if (kCheckCrc && Crc32(meta.data(), meta.size()) != Get<uint32_t>(h + 120))
    return at(channelOffset, "channel table or table of contents is damaged (checksum mismatch)");
  const size_t channelBytes = tocOffset - channelOffset;
  size_t p = 0;
  int sum = 0;
  for (uint32_t c = 0; c < channels; ++c) {
    if (p + 4 > channelBytes) return at(channelOffset + p, "channel table is truncated");
    const uint8_t type = meta[p];
    const uint16_t len = Get<uint16_t>(&meta[p + 2]);
    if (type > uint8_t(ChannelType::Matrix)) return at(channelOffset + p, "unknown channel type " + std::to_string(type));
    if (len == 0 || p + 4 + len > channelBytes) return at(channelOffset + p, "bad channel name length");
    info.channels.push_back({std::string(reinterpret_cast<const char*>(&meta[p + 4]), len), ChannelType(type)});
    sum += ChannelTypeSize(ChannelType(type));
    p += 4 + len;
  }
  // Entries, then zero padding to a multiple of 8: nothing else.
  if ((p + 7) / 8 * 8 != channelBytes)
    return at(channelOffset + p, "the channel table ends here but the table of contents starts at byte " +
                                     std::to_string(tocOffset));
  for (size_t i = p; i < channelBytes; ++i)
    if (meta[i] != 0) return at(channelOffset + i, "padding after the channel table is not zero");
  if (sum != int(stride))
    return at(32, "channels need " + std::to_string(sum) + " floats per voxel, header says " + std::to_string(stride));

  // TOC: must describe a tree in breadth-first order.
  out.toc.resize(nodeCount);
  out.nodes.resize(nodeCount);
  info.bricksPerLevel.assign(levels, 0);
  info.voxelsPerLevel.assign(levels, 0);
  uint64_t nextChild = 1;
  std::vector<uint8_t> expectedLevel(nodeCount, 0);
  for (uint64_t i = 0; i < nodeCount; ++i) {
    const uint8_t* e = &meta[channelBytes + i * kTocEntrySize];
    const uint64_t byte = tocOffset + i * kTocEntrySize;
    TocEntry& t = out.toc[i];
    t.offset = Get<uint64_t>(e);
    t.size = Get<uint32_t>(e + 8);
    t.crc = Get<uint32_t>(e + 12);
    t.firstChild = Get<uint32_t>(e + 16);
    t.childMask = e[20];
    t.level = e[21];
    t.voxels = Get<uint16_t>(e + 22);
    const std::string node = "node " + std::to_string(i) + ": ";
    if (t.level != expectedLevel[i] || t.level >= levels) return at(byte, node + "bad level " + std::to_string(t.level));
    if (t.voxels < 1 || t.voxels > kBrickVoxels) return at(byte, node + "bad voxel count " + std::to_string(t.voxels));
    if (t.size != BrickBytes(t.voxels, int(stride), info.hasNormals))
      return at(byte, node + "brick size " + std::to_string(t.size) + " does not match its voxel count");
    if (t.offset < dataOffset || t.offset > fileSize || t.size > fileSize - t.offset)
      return at(byte, node + "brick lies outside the data section");
    if (t.childMask) {
      if (t.firstChild != nextChild || t.level + 1u >= levels)
        return at(byte, node + "children are not in breadth-first order");
      const int k = std::popcount(t.childMask);
      if (nextChild + k > nodeCount) return at(byte, node + "children beyond the end of the table");
      for (int c = 0; c < k; ++c) expectedLevel[nextChild + c] = uint8_t(t.level + 1);
      nextChild += k;
    } else if (t.firstChild != 0) {
      return at(byte, node + "first child set without children");
    }
    out.nodes[i] = Node{t.firstChild, t.childMask, t.level};
    info.bricksPerLevel[t.level] += 1;
    info.voxelsPerLevel[t.level] += t.voxels;
    if (i + 1 < nodeCount && nextChild <= i + 1)
      return at(byte, "node " + std::to_string(i + 1) + " has no parent");
  }
  if (info.bricksPerLevel.back() == 0) return at(24, "level count " + std::to_string(levels) + " exceeds the tree");
  return out;
}

}  // namespace


namespace {

Expected<std::unique_ptr<BrickMap>> OpenReader(std::unique_ptr<ByteReader> reader, const std::string& name,
                                               const OpenOptions& options) {
  auto parsed = Parse(*reader, name);
  if (!parsed) return Error{parsed.message()};
  const size_t nodeCount = parsed->nodes.size();
  auto source = std::make_unique<FileBrickSource>(std::move(reader), std::move(parsed->toc), parsed->info.stride,
                                                  parsed->info.hasNormals, name);
  const double mb = std::isfinite(options.cacheMB) ? std::max(options.cacheMB, 0.0) : 1e12;
  auto store = std::make_unique<BrickStore>(std::move(source), nodeCount, size_t(std::min(mb, 1e12) * 1048576.0));
  auto map = MakeBrickMap(std::move(parsed->info), std::move(parsed->nodes), std::move(store));
  if (options.loadAll)
    if (Status s = map->Verify(); !s) return Error{s.message()};
  return map;
}

}  // namespace

Expected<std::unique_ptr<BrickMap>> BrickMap::Open(const std::string& path, const OpenOptions& options) {
  if (Status s = CheckRegularFile(path); !s) return Error{s.message()};
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return MakeError(path + ": cannot open: " + std::strerror(errno));
  struct stat st;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return MakeError(path + ": not a regular file");
  }
  return OpenReader(std::make_unique<FileReader>(fd, uint64_t(st.st_size)), path, options);
}

Expected<std::unique_ptr<BrickMap>> BrickMap::OpenMemory(std::vector<uint8_t> bytes, const std::string& name,
                                                         const OpenOptions& options) {
  return OpenReader(std::make_unique<MemoryReader>(std::move(bytes)), name, options);
}

std::unique_ptr<BrickMap> BrickMap::FromData(BrickMapData data) {
  const size_t n = data.nodes.size();
  auto store = std::make_unique<BrickStore>(std::make_unique<MemoryBrickSource>(data.bricks), n, SIZE_MAX);
  for (size_t i = 0; i < n; ++i) store->Preload(uint32_t(i), data.bricks[i]);
  return MakeBrickMap(std::move(data.info), std::move(data.nodes), std::move(store));
}

}  // namespace shl
