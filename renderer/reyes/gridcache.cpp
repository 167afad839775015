#include "renderer/reyes/gridcache.h"

#include <tbb/task_arena.h>

namespace shl::reyes {

std::shared_ptr<const Grid> GridCache::Get(const Key& key, int users,
                                           const std::function<std::shared_ptr<const Grid>()>& make) {
  if (users <= 1) return make();
  std::shared_ptr<Slot> slot;
  bool maker = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = entries_.find(key);
    if (it == entries_.end()) {
      maker = true;
      slot = std::make_shared<Slot>();
      entries_[key] = Entry{slot, users - 1, true};
    } else if (!it->second.made) {
      // Earlier callers culled it: this one makes it.
      maker = true;
      slot = std::make_shared<Slot>();
      it->second.grid = slot;
      it->second.made = true;
      if (--it->second.remaining <= 0) entries_.erase(it);
    } else {
      slot = it->second.grid;
      if (--it->second.remaining <= 0) entries_.erase(it);
    }
  }
  if (!maker) {  // waits while another bucket shades it
    while (slot->ready.load(std::memory_order_acquire) == 0) slot->ready.wait(0, std::memory_order_acquire);
    return slot->grid;
  }
  // Isolated: should shading run parallel work of its own (a brick map
  // read), this thread must not pick up another bucket meanwhile, which
  // could wait for this very grid.
  std::shared_ptr<const Grid> grid;
  try {
    tbb::this_task_arena::isolate([&] { grid = make(); });
  } catch (...) {
    // Waiters go on without the grid (as for a culled one) while the
    // failure propagates from here, instead of waiting for ever.
    slot->ready.store(1, std::memory_order_release);
    slot->ready.notify_all();
    throw;
  }
  slot->grid = grid;
  slot->ready.store(1, std::memory_order_release);
  slot->ready.notify_all();
  return grid;
}

void GridCache::Release(const Key& key, int users) {
  if (users <= 1) return;
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = entries_.find(key);
  if (it == entries_.end()) {
    Entry e;
    e.remaining = users - 1;
    e.made = false;
    entries_[key] = std::move(e);
  } else if (--it->second.remaining <= 0) {
    entries_.erase(it);
  }
}

}  // namespace shl::reyes
