#include "tools/common/toolmain.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <mutex>

#include "util/parallel.h"
#include "util/progress.h"

#ifndef SHL_VERSION
#error "SHL_VERSION (the CMake project version) must be defined"
#endif

namespace shl {

namespace {

class ToolErrorHandler final : public ErrorHandler {
 public:
  ToolErrorHandler(std::string tool, std::atomic<int>& errors) : tool_(std::move(tool)), errors_(errors) {}
  void Report(const Diagnostic& d) override {
    if (d.severity >= Severity::Error) ++errors_;
    std::lock_guard<std::mutex> lock(mutex_);
    std::fprintf(stderr, "%s: %s\n", tool_.c_str(), d.ToString().c_str());
  }

 private:
  std::string tool_;
  std::atomic<int>& errors_;
  std::mutex mutex_;
};

// The whole text as a finite number, or NaN.
double ParseFinite(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) return NAN;
  return v;
}

// A validator accepting finite numbers for which `ok` holds; `wanted` says
// what was expected ("a number in 1..10").
CLI::Validator NumberValidator(std::function<bool(double)> ok, const std::string& wanted,
                               const std::string& name) {
  return CLI::Validator(
      [ok, wanted](std::string& text) {
        const double v = ParseFinite(text);
        return std::isfinite(v) && ok(v) ? std::string() : "expected " + wanted + ", got '" + text + "'";
      },
      name);
}

}  // namespace

void Require(const Status& s) {
  if (!s) throw ToolError(s.message());
}

void RequireOption(const Status& s) {
  if (!s) throw UsageError(s.message());
}

std::string FormatNumber(double v) {
  char buf[48];
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15)
    std::snprintf(buf, sizeof buf, "%.0f", v + 0.0);  // + 0.0: no "-0"
  else
    std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

CLI::Validator InRange(double lo, double hi) {
  const std::string range = FormatNumber(lo) + ".." + FormatNumber(hi);
  return NumberValidator([lo, hi](double v) { return v >= lo && v <= hi; }, "a number in " + range, range);
}

CLI::Validator Positive() {
  return NumberValidator([](double v) { return v > 0; }, "a positive number", "POSITIVE");
}

CLI::Validator NonNegative() {
  return NumberValidator([](double v) { return v >= 0; }, "a number >= 0", "NONNEGATIVE");
}

CLI::Validator Finite() {
  return NumberValidator([](double) { return true; }, "a finite number", "FINITE");
}

Tool::Tool(std::string name, std::string description) : name_(name), app_(description, name) {
  app_.add_option("--threads", threads_, "worker threads (0 = all cores)")
      ->capture_default_str()
      ->check(InRange(0, 4096));
  app_.add_flag("-q,--quiet", quiet_, "no progress bars or summaries (errors are still printed)");
  app_.set_version_flag("--version", name_ + " (shlight) " SHL_VERSION);
}

void Tool::Summary(const char* format, ...) {
  if (quiet_) return;
  std::FILE* out = resultOnStdout_ ? stderr : stdout;
  va_list args;
  va_start(args, format);
  std::vfprintf(out, format, args);
  va_end(args);
}

int Tool::UsageFailure(const std::string& why) const {
  std::fprintf(stderr, "%s: %s (see %s --help)\n", name_.c_str(), why.c_str(), name_.c_str());
  return 2;
}

int Tool::Run(int argc, char** argv, const std::function<int()>& body) {
  try {
    app_.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app_.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app_.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app_.exit(e);
  } catch (const CLI::ParseError& e) {
    return UsageFailure(e.what());
  }
  ToolErrorHandler handler(name_, errors_);
  ScopedErrorHandler scoped(&handler);
  ThreadLimit limit(threads_);
  ProgressBar::SetGloballyDisabled(quiet_);
  try {
    return body();
  } catch (const UsageError& e) {
    return UsageFailure(e.what());
  } catch (const CLI::ParseError& e) {
    return UsageFailure(e.what());
  } catch (const ToolError& e) {
    std::fprintf(stderr, "%s: %s\n", name_.c_str(), e.what());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory\n", name_.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", name_.c_str(), e.what());
  }
  return 1;
}

}  // namespace shl
