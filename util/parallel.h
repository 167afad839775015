// Parallel loops over TBB. Libraries use ParallelFor; tools bound the number
// of worker threads once with ThreadLimit (--threads N).
#pragma once

#include <cstdint>
#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace shl {

// Calls body(begin, end) on disjoint chunks covering [begin, end), in
// parallel. grain is the smallest chunk worth a task.
template <typename Body>
void ParallelFor(int64_t begin, int64_t end, int64_t grain, Body&& body) {
  if (end <= begin) return;
  if (grain < 1) grain = 1;
  tbb::parallel_for(tbb::blocked_range<int64_t>(begin, end, grain),
                    [&](const tbb::blocked_range<int64_t>& r) { body(r.begin(), r.end()); });
}

// Runs f() so that the parallel loops inside it, while they wait, run only
// their own tasks. Code that holds a lock or is inside a call_once while it
// runs parallel loops needs it: a waiting thread that took an unrelated
// outer task could reach the same lock or once-flag again and deadlock.
template <typename F>
void Isolated(F&& f) {
  tbb::this_task_arena::isolate([&] { f(); });
}

// Number of worker threads parallel loops use right now.
int MaxThreads();

// Limits parallelism for its lifetime; threads <= 0 means all cores.
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shl
