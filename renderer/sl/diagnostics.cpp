#include "renderer/sl/diagnostics.h"

namespace shl::sl {

void Diagnostics::Add(Severity severity, SourceLocation where, std::string message) {
  const bool error = severity >= Severity::Error;
  int& count = error ? errors_ : warnings_;
  ++count;
  if (count > kLimit) {
    ++(error ? droppedErrors_ : droppedWarnings_);
    return;
  }
  kept_.push_back({severity, std::move(where), std::move(message)});
}

void Diagnostics::Append(const Diagnostics& other) {
  for (const Diagnostic& d : other.kept_) Add(d.severity, d.where, d.message);
  errors_ += other.droppedErrors_;
  warnings_ += other.droppedWarnings_;
  droppedErrors_ += other.droppedErrors_;
  droppedWarnings_ += other.droppedWarnings_;
}

std::string Diagnostics::DroppedSummary() const {
  auto count = [](int n, const char* what) {
    return std::to_string(n) + " more " + what + (n == 1 ? "" : "s");
  };
  std::string s;
  if (droppedErrors_) s = count(droppedErrors_, "error");
  if (droppedWarnings_) s += (s.empty() ? "" : " and ") + count(droppedWarnings_, "warning");
  return s.empty() ? s : "... and " + s;
}

}  // namespace shl::sl
