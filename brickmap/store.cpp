#include "brickmap/store.h"

namespace shl {

BrickStore::BrickStore(std::unique_ptr<BrickSource> source, size_t nodeCount, size_t limitBytes)
    : source_(std::move(source)) {
  size_t total = 0;
  for (size_t i = 0; i < nodeCount; ++i) total += source_->DecodedBytes(uint32_t(i));
  resident_ = total <= limitBytes;
  // Each shard keeps at least one brick, so a tiny limit still works (slowly).
  shardLimit_ = limitBytes / kShards;
  failed_.reset(new std::atomic<uint8_t>[nodeCount]);
  for (size_t i = 0; i < nodeCount; ++i) failed_[i].store(0, std::memory_order_relaxed);
  if (resident_) {
    slots_.reset(new std::atomic<const Brick*>[nodeCount]);
    for (size_t i = 0; i < nodeCount; ++i) slots_[i].store(nullptr, std::memory_order_relaxed);
    owned_.resize(nodeCount);
  }
}

BrickStore::~BrickStore() = default;

const Brick* BrickStore::Fail(uint32_t node, const std::string& message) const {
  // Report a damaged brick once; afterwards it simply reads as empty.
  if (failed_[node].exchange(1) == 0) Report(Severity::Error, {}, message);
  return nullptr;
}

void BrickStore::Preload(uint32_t node, std::shared_ptr<const Brick> brick) {
  if (resident_) {
    bytes_ += brick->MemoryBytes();
    slots_[node].store(brick.get(), std::memory_order_release);
    owned_[node] = std::move(brick);
  }
}

const Brick* BrickStore::GetSlow(uint32_t node, std::shared_ptr<const Brick>& pin) const {
  if (resident_) {
    if (failed_[node].load(std::memory_order_relaxed)) return nullptr;
    Shard& shard = shards_[node % kShards];
    std::lock_guard<std::mutex> lock(shard.mutex);
    if (const Brick* b = slots_[node].load(std::memory_order_acquire)) return b;
    auto loaded = source_->Load(node);
    if (!loaded) return Fail(node, loaded.message());
    bytes_ += (*loaded)->MemoryBytes();
    owned_[node] = *loaded;
    slots_[node].store(owned_[node].get(), std::memory_order_release);
    return owned_[node].get();
  }

  Shard& shard = shards_[node % kShards];
  {
    std::lock_guard<std::mutex> lock(shard.mutex);
    auto it = shard.index.find(node);
    if (it != shard.index.end()) {
      shard.lru.splice(shard.lru.begin(), shard.lru, it->second);
      pin = it->second->brick;
      return pin.get();
    }
  }
  if (failed_[node].load(std::memory_order_relaxed)) return nullptr;
  // Decode outside the lock so other threads keep working.
  auto loaded = source_->Load(node);
  if (!loaded) return Fail(node, loaded.message());
  std::lock_guard<std::mutex> lock(shard.mutex);
  auto it = shard.index.find(node);
  if (it != shard.index.end()) {  // another thread was faster
    shard.lru.splice(shard.lru.begin(), shard.lru, it->second);
    pin = it->second->brick;
    return pin.get();
  }
  const size_t bytes = (*loaded)->MemoryBytes();
  shard.lru.push_front(Entry{node, *loaded, bytes});
  shard.index[node] = shard.lru.begin();
  shard.bytes += bytes;
  bytes_ += bytes;
  while (shard.bytes > shardLimit_ && shard.lru.size() > 1) {
    Entry& victim = shard.lru.back();
    shard.bytes -= victim.bytes;
    bytes_ -= victim.bytes;
    shard.index.erase(victim.node);
    shard.lru.pop_back();  // readers holding a pin keep the brick alive
  }
  pin = *loaded;
  return pin.get();
}

}  // namespace shl
