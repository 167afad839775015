// A progress bar for long loops: "label [#####     ] 52% 1.2M/2.3M 310k/s ETA 0:04".
// Drawn on stderr at most ~8 times a second, and only when stderr is a
// terminal (or when forced), so logs and CI output stay clean. Update() is
// thread safe and cheap (one atomic add; a redraw only when due).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace shl {

class ProgressBar {
 public:
  enum class Mode { Auto, Always, Never };
  ProgressBar(std::string label, uint64_t total, Mode mode = Mode::Auto);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void Update(uint64_t done = 1);
  // Draws the final state and ends the line (called by the destructor too).
  void Done();
  uint64_t Count() const { return done_.load(std::memory_order_relaxed); }
  double ElapsedSeconds() const;
  bool Enabled() const { return enabled_; }

  // Process-wide switch for tools' --quiet.
  static void SetGloballyDisabled(bool disabled);

 private:
  void Draw(bool final);
  std::string label_;
  uint64_t total_;
  bool enabled_;
  bool finished_ = false;
  std::atomic<uint64_t> done_{0};
  std::atomic<int64_t> nextDrawNs_{0};
  std::chrono::steady_clock::time_point start_;
  std::mutex drawMutex_;
};

// "1.23M", "456k", "789".
std::string HumanCount(double n);
// "1:02:03" or "2:03".
std::string HumanDuration(double seconds);

}  // namespace shl
