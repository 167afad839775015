#include "util/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace shl {

namespace {
std::atomic<bool> globallyDisabled{false};
constexpr int64_t kRedrawIntervalNs = 125'000'000;
}  // namespace

void ProgressBar::SetGloballyDisabled(bool disabled) { globallyDisabled = disabled; }

ProgressBar::ProgressBar(std::string label, uint64_t total, Mode mode)
    : label_(std::move(label)), total_(total), start_(std::chrono::steady_clock::now()) {
  switch (mode) {
    case Mode::Always: enabled_ = true; break;
    case Mode::Never: enabled_ = false; break;
    case Mode::Auto: enabled_ = !globallyDisabled && isatty(STDERR_FILENO); break;
  }
}

ProgressBar::~ProgressBar() { Done(); }

double ProgressBar::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressBar::Update(uint64_t done) {
  done_.fetch_add(done, std::memory_order_relaxed);
  if (!enabled_) return;
  int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                    std::chrono::steady_clock::now() - start_)
                    .count();
  int64_t due = nextDrawNs_.load(std::memory_order_relaxed);
  if (now < due) return;
  if (!nextDrawNs_.compare_exchange_strong(due, now + kRedrawIntervalNs)) return;
  Draw(false);
}

void ProgressBar::Done() {
  if (finished_) return;
  finished_ = true;
  if (enabled_) Draw(true);
}

void ProgressBar::Draw(bool final) {
  std::lock_guard<std::mutex> lock(drawMutex_);
  const uint64_t done = done_.load(std::memory_order_relaxed);
  const double elapsed = ElapsedSeconds();
  const double fraction = total_ ? std::min(1.0, double(done) / double(total_)) : 1.0;
  const int width = 30;
  const int filled = int(fraction * width + 0.5);
  std::string bar(filled, '#');
  bar.append(width - filled, ' ');
  const double rate = elapsed > 0 ? done / elapsed : 0;
  std::string tail;
  if (final) {
    tail = " in " + HumanDuration(elapsed);
  } else if (rate > 0 && total_ > done) {
    tail = " ETA " + HumanDuration((total_ - done) / rate);
  }
  std::fprintf(stderr, "\r%s [%s] %3d%% %s/%s %s/s%s\033[K%s", label_.c_str(), bar.c_str(),
               int(fraction * 100), HumanCount(double(done)).c_str(),
               HumanCount(double(total_)).c_str(), HumanCount(rate).c_str(), tail.c_str(),
               final ? "\n" : "");
  std::fflush(stderr);
}

std::string HumanCount(double n) {
  char buf[32];
  if (n >= 1e9) std::snprintf(buf, sizeof buf, "%.2fG", n / 1e9);
  else if (n >= 1e6) std::snprintf(buf, sizeof buf, "%.2fM", n / 1e6);
  else if (n >= 1e4) std::snprintf(buf, sizeof buf, "%.1fk", n / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f", n);
  return buf;
}

std::string HumanDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) seconds = 0;
  long s = long(seconds + 0.5);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

}  // namespace shl
