// The diagnostics of one shading-language compile, with an error limit.
//
// Every phase (preprocessor, parser, type checking and code generation)
// reports through one Diagnostics. It keeps the first kLimit errors and the
// first kLimit warnings in source order and only counts the rest, so a
// hostile input (random bytes, thousands of bad statements) gives a short
// report in bounded memory while the count of what was left out stays exact.
#pragma once

#include <string>
#include <vector>

#include "util/error.h"

namespace shl::sl {

class Diagnostics {
 public:
  static constexpr int kLimit = 20;

  void Add(Severity severity, SourceLocation where, std::string message);
  void Error(SourceLocation where, std::string message) {
    Add(Severity::Error, std::move(where), std::move(message));
  }
  void Warning(SourceLocation where, std::string message) {
    Add(Severity::Warning, std::move(where), std::move(message));
  }
  // Adds everything `other` holds: its kept diagnostics one by one (so this
  // list's limit applies) and the ones it only counted.
  void Append(const Diagnostics& other);
  void Clear() { *this = Diagnostics(); }

  // The kept diagnostics, in the order they were reported.
  std::vector<Diagnostic>::const_iterator begin() const { return kept_.begin(); }
  std::vector<Diagnostic>::const_iterator end() const { return kept_.end(); }
  size_t size() const { return kept_.size(); }
  bool empty() const { return kept_.empty(); }
  const Diagnostic& operator[](size_t i) const { return kept_[i]; }

  // Counts of everything reported, kept or not.
  int errors() const { return errors_; }
  int warnings() const { return warnings_; }
  bool ok() const { return errors_ == 0; }
  // Counted but not kept.
  int droppedErrors() const { return droppedErrors_; }
  int droppedWarnings() const { return droppedWarnings_; }
  // "... and 4159 more errors" (and/or warnings); empty when nothing was left out.
  std::string DroppedSummary() const;

 private:
  std::vector<Diagnostic> kept_;
  int errors_ = 0, warnings_ = 0;
  int droppedErrors_ = 0, droppedWarnings_ = 0;
};

}  // namespace shl::sl
