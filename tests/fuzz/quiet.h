// The error handler every fuzz harness installs: diagnostics of rejected
// inputs are expected by the thousand and would drown libFuzzer's output.
#pragma once

#include "util/error.h"

namespace shl::fuzz {

class QuietErrorHandler final : public ErrorHandler {
 public:
  void Report(const Diagnostic&) override {}
};

}  // namespace shl::fuzz
