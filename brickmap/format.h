// The .bkm file layout (docs/brickmap.md describes it byte by byte) and the
// encoding of one brick, shared by the writer, the reader and the tests.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "brickmap/brickmap.h"

namespace shl::bkm {

inline constexpr char kMagic[8] = {'S', 'H', 'L', 'B', 'R', 'I', 'C', 'K'};
inline constexpr uint32_t kVersion = 1;
inline constexpr uint32_t kHeaderSize = 128;
inline constexpr uint32_t kTocEntrySize = 24;
inline constexpr uint32_t kFlagNormals = 1;
// Sanity limits a reader enforces before allocating anything.
inline constexpr uint32_t kMaxChannels = 4096;
inline constexpr uint32_t kMaxStride = 16384;

// One table-of-contents entry per node, in breadth-first order.
struct TocEntry {
  uint64_t offset = 0;  // of the brick's bytes from the file start
  uint32_t size = 0;    // bytes
  uint32_t crc = 0;     // CRC-32 (zlib) of those bytes
  uint32_t firstChild = 0;
  uint8_t childMask = 0;
  uint8_t level = 0;
  uint16_t voxels = 0;  // occupied voxels in the brick
};

// Bytes of an encoded brick with `voxels` occupied voxels.
// Layout: 8 x uint64 mask, then one record per occupied voxel: stride x f32
// and, with normals, 3 x int8 + one zero byte.
inline uint64_t BrickBytes(uint64_t voxels, int stride, bool normals) {
  return 64 + voxels * (uint64_t(stride) + (normals ? 1 : 0)) * 4;
}

void EncodeBrick(const Brick& brick, int stride, bool normals, std::vector<uint8_t>& out);
// Decodes and checks one brick; `where` prefixes error messages.
Expected<std::shared_ptr<const Brick>> DecodeBrick(const uint8_t* bytes, const TocEntry& entry, int stride,
                                                   bool normals, const std::string& where);
uint32_t Crc32(const void* data, size_t bytes, uint32_t crc = 0);

// Little-endian scalar access (the format is little-endian on every host).
template <typename T>
inline void Put(std::vector<uint8_t>& out, T v) {
  uint8_t b[sizeof(T)];
  __builtin_memcpy(b, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  out.insert(out.end(), b, b + sizeof(T));
}
template <typename T>
inline T Get(const uint8_t* p) {
  uint8_t b[sizeof(T)];
  __builtin_memcpy(b, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  T v;
  __builtin_memcpy(&v, b, sizeof(T));
  return v;
}

}  // namespace shl::bkm
