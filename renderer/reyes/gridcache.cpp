#include "renderer/reyes/gridcache.h"

#include <tbb/task_arena.h>

namespace shl::reyes {

std::shared_ptr<const Grid> GridCache::Get(const Key& key, int users,
                                           const std::function<std::shared_ptr<const Grid>()>& make) {
  if (users <= 1) return make();
  std::promise<std::shared_ptr<const Grid>> promise;
  std::shared_future<std::shared_ptr<const Grid>> future;
  bool maker = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = entries_.find(key);
    if (it == entries_.end()) {
      maker = true;
      future = promise.get_future().share();
      entries_[key] = Entry{future, users - 1, true};
    } else if (!it->second.made) {
      // Earlier callers culled it: this one makes it.
      maker = true;
      future = promise.get_future().share();
      it->second.grid = future;
      it->second.made = true;
      if (--it->second.remaining <= 0) entries_.erase(it);
    } else {
      future = it->second.grid;
      if (--it->second.remaining <= 0) entries_.erase(it);
    }
  }
  if (!maker) return future.get();  // waits while another bucket shades it
  // Isolated: should shading run parallel work of its own (a brick map
  // read), this thread must not pick up another bucket meanwhile, which
  // could wait for this very grid.
  std::shared_ptr<const Grid> grid;
  tbb::this_task_arena::isolate([&] { grid = make(); });
  promise.set_value(grid);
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
