// A scratch folder per test process under TMPDIR: several builds may run the
// same tests at once, so the name carries the process id; it is removed with
// its contents when the process exits, so repeated runs do not fill TMPDIR.
// Set SHL_KEEP_TEST_FILES=1 to keep it for a look after a failure.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>

#include <gtest/gtest.h>

namespace shl::test {

// The folder "<TMPDIR>/<prefix>-<pid>/", created empty on first use.
inline const std::string& ProcessScratchDir(const std::string& prefix) {
  struct Owned {
    std::string path;
    pid_t owner = getpid();
    ~Owned() {
      // A forked child (death tests) shares the folder: only its creator removes it.
      if (getpid() != owner || std::getenv("SHL_KEEP_TEST_FILES")) return;
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static std::mutex mutex;
  static std::map<std::string, Owned> dirs;
  std::lock_guard lock(mutex);
  auto [it, fresh] = dirs.try_emplace(prefix);
  if (fresh) {
    it->second.path = testing::TempDir() + prefix + "-" + std::to_string(getpid()) + "/";
    std::error_code ec;
    std::filesystem::remove_all(it->second.path, ec);
    std::filesystem::create_directories(it->second.path);
  }
  return it->second.path;
}

}  // namespace shl::test
