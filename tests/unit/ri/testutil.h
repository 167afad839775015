// Shared by the ri tests: a target that records requests, an error
// handler that collects diagnostics, temporary files and running catrib.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "renderer/ri/target.h"
#include "util/error.h"

namespace shl::ri::test {

class Recorder : public GenericTarget {
 public:
  void Request(const RiRequest& r) override {
    requests.push_back(r);
    where.push_back(Where());
  }
  std::vector<RequestId> Ids() const {
    std::vector<RequestId> ids;
    for (auto& r : requests) ids.push_back(r.id);
    return ids;
  }
  std::vector<RiRequest> requests;
  std::vector<SourceLocation> where;
};

class Diagnostics : public ErrorHandler {
 public:
  Diagnostics() : scope_(this) {}
  void Report(const Diagnostic& d) override { messages.push_back(d.ToString()); }
  std::vector<std::string> messages;

 private:
  ScopedErrorHandler scope_;
};

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// An empty directory of its own for a test (name + pid).
inline std::filesystem::path TempDir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("shl_ri_test_" + name + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline void WriteText(const std::filesystem::path& p, std::string_view text) {
  std::ofstream(p, std::ios::binary) << text;
}

// Runs a shell command line with $CATRIB standing for the catrib binary
// ("cat a.rib | $CATRIB -o b.rib"), returning its exit status and stderr.
inline int RunShell(std::string command, std::string* err) {
  std::string catrib = std::string(SHL_BINARY_DIR) + "/tools/catrib/catrib";
  for (size_t at; (at = command.find("$CATRIB")) != std::string::npos;) command.replace(at, 7, catrib);
  auto log = TempDir("shell") / "stderr.txt";
  int rc = std::system(("(" + command + ") 2> " + log.string()).c_str());
  *err = ReadFile(log.string());
  std::filesystem::remove_all(log.parent_path());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Runs catrib with args, returning its exit status and stderr.
inline int RunCatrib(const std::string& args, std::string* err) { return RunShell("$CATRIB " + args, err); }

}  // namespace shl::ri::test
