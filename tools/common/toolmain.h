// What every shlight command-line tool shares: one argument parser (CLI11),
// --help, --threads N, --quiet, and one way to fail: a one-line reason on
// stderr prefixed with the tool's name and a non-zero exit code.
//
//   int main(int argc, char** argv) {
//     shl::Tool tool("ptcinfo", "Print the header and channels of point clouds");
//     std::vector<std::string> files;
//     tool.app().add_option("files", files, "point clouds")->required();
//     return tool.Run(argc, argv, [&] {
//       ...                       // throw shl::ToolError("reason") or return a code
//       return 0;
//     });
//   }
#pragma once

#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "util/error.h"

namespace shl {

// Thrown by tool code for a user-facing failure; Tool::Run prints it.
class ToolError : public std::runtime_error {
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

  // Parses the command line, applies --threads/--quiet, installs an error
  // handler that prefixes diagnostics with the tool name, runs body and turns
  // every exception into "name: reason" and exit code 1 (2 for usage errors).
  int Run(int argc, char** argv, const std::function<int()>& body);

 private:
  std::string name_;
  CLI::App app_;
  int threads_ = 0;
  bool quiet_ = false;
  std::atomic<int> errors_{0};
};

}  // namespace shl
