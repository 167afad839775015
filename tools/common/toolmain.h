// What every shlight command-line tool shares: one argument parser (CLI11),
// --help, --version, --threads N, --quiet, and one way to fail: a one-line
// reason on stderr prefixed with the tool's name and a non-zero exit code
// (2 for a usage error, 1 for every other failure).
//
//   int main(int argc, char** argv) {
//     shl::Tool tool("ptcinfo", "Print the header and channels of point clouds");
//     std::vector<std::string> files;
//     tool.app().add_option("files", files, "point clouds")->required();
//     tool.app().add_option("--points", n, "...")->check(shl::NonNegative());
//     return tool.Run(argc, argv, [&] {
//       ...        // throw shl::UsageError("--x: why") for a bad option,
//       ...        // shl::ToolError("reason") for other failures, or return a code
//       return 0;
//     });
//   }
//
// Where output goes (the convention of PRMan's and OpenImageIO's tools):
// results and summaries on stdout, diagnostics and progress on stderr; -q
// silences summaries and progress bars, never errors. Tool::Summary prints a
// summary by that rule.
#pragma once

#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "util/error.h"

namespace shl {

// Thrown by tool code for a user-facing failure; Tool::Run prints it, exit 1.
class ToolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Thrown by tool code for an invalid option or option value that the argument
// parser could not catch; Tool::Run prints it with "(see TOOL --help)", exit 2.
// Not a ToolError, so loops that carry on past a damaged file do not swallow it.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws ToolError with the status' message if it failed.
void Require(const Status& s);
template <typename T>
T Require(Expected<T>&& e) {
  if (!e) throw ToolError(e.message());
  return std::move(e).value();
}

// The same for checks of option values: throws UsageError.
void RequireOption(const Status& s);
template <typename T>
T RequireOption(Expected<T>&& e) {
  if (!e) throw UsageError(e.message());
  return std::move(e).value();
}

// Validators for numeric options. Unlike CLI::Range they refuse NaN and
// infinities (CLI::Range lets NaN through, as every comparison with it is
// false) and print their bounds readably ("0..1e+308" rather than 300 digits).
CLI::Validator InRange(double lo, double hi);  // finite, lo <= v <= hi
CLI::Validator Positive();                     // finite, v > 0
CLI::Validator NonNegative();                  // finite, v >= 0
CLI::Validator Finite();                       // any finite number

// A number for a message: integral values as integers, others as %g.
std::string FormatNumber(double v);

class Tool {
 public:
  Tool(std::string name, std::string description);
  CLI::App& app() { return app_; }
  const std::string& name() const { return name_; }
  int threads() const { return threads_; }
  bool quiet() const { return quiet_; }
  // Diagnostics of severity Error or worse that libraries reported through
  // the error handler while body ran (e.g. a damaged brick read on demand):
  // a tool that carried on past them should still exit non-zero.
  int errorsReported() const { return errors_.load(); }

  // Prints a summary line (printf format, the tool's name in front is up to
  // the caller) on stdout, or nothing with -q. A tool whose result itself
  // goes to stdout (JSON to "-") calls SetResultOnStdout(true) first: the
  // summary then goes to stderr so stdout stays parseable.
  void Summary(const char* format, ...) __attribute__((format(printf, 2, 3)));
  void SetResultOnStdout(bool onStdout) { resultOnStdout_ = onStdout; }

  // Parses the command line, applies --threads/--quiet, installs an error
  // handler that prefixes diagnostics with the tool name, runs body and turns
  // every exception into "name: reason" and exit code 1 (2 for usage errors:
  // CLI11's and UsageError).
  int Run(int argc, char** argv, const std::function<int()>& body);

 private:
  int UsageFailure(const std::string& why) const;

  std::string name_;
  CLI::App app_;
  int threads_ = 0;
  bool quiet_ = false;
  bool resultOnStdout_ = false;
  std::atomic<int> errors_{0};
};

}  // namespace shl
