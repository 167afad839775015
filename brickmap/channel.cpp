#include <bit>

#include "brickmap/brickmap.h"

namespace shl {

namespace {
constexpr const char* kTypeNames[] = {"float", "color", "point", "vector", "normal", "matrix"};
constexpr int kTypeSizes[] = {1, 3, 3, 3, 3, 16};
}  // namespace

int ChannelTypeSize(ChannelType t) { return kTypeSizes[int(t)]; }
const char* ChannelTypeName(ChannelType t) { return kTypeNames[int(t)]; }

bool ParseChannelType(std::string_view name, ChannelType& t) {
  for (int i = 0; i < 6; ++i)
    if (name == kTypeNames[i]) {
      t = ChannelType(i);
      return true;
    }
  return false;
}

int PointSet::Stride() const {
  int s = 0;
  for (const Channel& c : channels) s += ChannelTypeSize(c.type);
  return s;
}

int BrickMapInfo::ChannelOffset(std::string_view name) const {
  int off = 0;
  for (const Channel& c : channels) {
    if (c.name == name) return off;
    off += ChannelTypeSize(c.type);
  }
  return -1;
}

void Brick::FinishMask() {
  uint32_t n = 0;
  for (int i = 0; i < 8; ++i) {
    prefix[i] = uint16_t(n);
    n += uint32_t(std::popcount(mask[i]));
  }
  count = n;
}

}  // namespace shl
