// Where a map's bricks live while it is looked up. A BrickSource decodes one
// brick on request (from a file, a memory image, or a built map); the
// BrickStore in front of it bounds the memory of decoded bricks and is shared
// by all threads.
#pragma once

#include <atomic>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "brickmap/brickmap.h"

namespace shl {

class BrickSource {
 public:
  virtual ~BrickSource() = default;
  virtual Expected<std::shared_ptr<const Brick>> Load(uint32_t node) const = 0;
  // Decoded size of a brick, known without reading it.
  virtual size_t DecodedBytes(uint32_t node) const = 0;
};

class BrickStore {
 public:
  BrickStore(std::unique_ptr<BrickSource> source, size_t nodeCount, size_t limitBytes);
  ~BrickStore();

  // The decoded brick of a node, or nullptr if it cannot be read (reported
  // once through the error handler). pin keeps it alive while it is used.
  const Brick* Get(uint32_t node, std::shared_ptr<const Brick>& pin) const {
    if (resident_)  // the hot path of lookups: inline, one acquire load
      if (const Brick* b = slots_[node].load(std::memory_order_acquire)) return b;
    return GetSlow(node, pin);
  }
  // Installs a brick that is already decoded (maps built in memory).
  void Preload(uint32_t node, std::shared_ptr<const Brick> brick);
  const BrickSource& Source() const { return *source_; }
  size_t Bytes() const { return bytes_.load(std::memory_order_relaxed); }
  bool Resident() const { return resident_; }

 private:
  static constexpr int kShards = 16;
  struct Entry {
    uint32_t node;
    std::shared_ptr<const Brick> brick;
    size_t bytes;
  };
  struct Shard {
    std::mutex mutex;
    std::list<Entry> lru;  // most recent first
    std::unordered_map<uint32_t, std::list<Entry>::iterator> index;
    size_t bytes = 0;
  };
  const Brick* GetSlow(uint32_t node, std::shared_ptr<const Brick>& pin) const;
  const Brick* Fail(uint32_t node, const std::string& message) const;

  std::unique_ptr<BrickSource> source_;
  bool resident_;
  size_t shardLimit_;
  // Resident mode: every brick, once read, stays until the map is closed,
  // so readers need no lock (one acquire load).
  std::unique_ptr<std::atomic<const Brick*>[]> slots_;
  mutable std::vector<std::shared_ptr<const Brick>> owned_;
  mutable std::unique_ptr<std::atomic<uint8_t>[]> failed_;
  mutable Shard shards_[kShards];
  mutable std::atomic<size_t> bytes_{0};
};

}  // namespace shl
