// Shaded grids shared between buckets: a grid that reaches several buckets
// is diced and shaded once, by the first bucket that needs it, and handed to
// the others; it is dropped when the last of them has taken it. Pieces are
// named by their root primitive and their path through the split tree,
// which is the same in every bucket.
#pragma once

#include <cstdint>
#include <functional>
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <utility>

#include "renderer/reyes/grid.h"

namespace shl::reyes {

class Primitive;

class GridCache {
 public:
  using Key = std::pair<const Primitive*, uint64_t>;
  // The grid called key: made by make() for the first of `users` callers
  // (null if it could not be shaded), shared with the others.
  std::shared_ptr<const Grid> Get(const Key& key, int users, const std::function<std::shared_ptr<const Grid>()>& make);
  // One of the `users` callers does not need the grid (occlusion culling):
  // counted as taken; the next caller that does makes it.
  void Release(const Key& key, int users);

 private:
  // --- perf22: a grid being made, and whether it is (waited on with
  // atomic wait, which makes no system call when nobody waits: a promise's
  // set_value made one per shared grid).
  struct Slot {
    std::atomic<int> ready{0};
    std::shared_ptr<const Grid> grid;
  };
  struct Entry {
    std::shared_ptr<Slot> grid;
    int remaining = 0;  // callers still to come
    bool made = true;   // false: only released so far, the next Get makes it
  };
  std::mutex mutex_;
  std::map<Key, Entry> entries_;
};

}  // namespace shl::reyes
