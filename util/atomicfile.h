// Writers never leave a half-written file under the final name: AtomicFile
// writes to a temporary in the same folder and renames it over the target in
// Commit(). If the writer is destroyed without Commit (an error, an
// exception, an early return), the temporary is removed and any previous file
// under the final name is left intact.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>

#include "util/error.h"

namespace shl {

class AtomicFile {
 public:
  AtomicFile() = default;
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Creates "<dir>/.<name>.tmp<pid>-<n>" beside finalPath.
  Status Open(const std::string& finalPath);
  Status Write(const void* data, size_t bytes);
  // Flushes, closes and renames onto the final path.
  Status Commit();
  // Removes the temporary (no-op if already committed or never opened).
  void Abandon();

  bool IsOpen() const { return file_ != nullptr; }
  FILE* Stream() { return file_; }
  const std::string& FinalPath() const { return finalPath_; }
  const std::string& TempPath() const { return tempPath_; }

 private:
  FILE* file_ = nullptr;
  std::string finalPath_;
  std::string tempPath_;
};

}  // namespace shl
