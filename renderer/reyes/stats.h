// End-of-frame statistics: the time spent in each phase of the hider,
// summed over the worker threads, measured by scoped timers.
#pragma once

#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <cstdint>

namespace shl::reyes {

// Adds the time from construction to destruction to `total` (nanoseconds).
class PhaseTimer {
 public:
  explicit PhaseTimer(std::atomic<int64_t>& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~PhaseTimer() {
    total_.fetch_add(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start_)
                         .count(),
                     std::memory_order_relaxed);
  }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  std::atomic<int64_t>& total_;
  std::chrono::steady_clock::time_point start_;
};

// The process's peak resident memory so far, in bytes (getrusage).
inline int64_t PeakResidentBytes() {
  rusage usage{};
  return getrusage(RUSAGE_SELF, &usage) == 0 ? int64_t(usage.ru_maxrss) * 1024 : 0;
}

}  // namespace shl::reyes
