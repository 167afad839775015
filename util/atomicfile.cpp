#include "util/atomicfile.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace shl {

namespace {
std::atomic<int> tempCounter{0};

Error IoError(const std::string& path, const char* what) {
  return Error{path + ": " + what + ": " + std::strerror(errno)};
}
}  // namespace

AtomicFile::~AtomicFile() { Abandon(); }

Status AtomicFile::Open(const std::string& finalPath) {
  Abandon();
  finalPath_ = finalPath;
  std::filesystem::path p(finalPath);
  std::filesystem::path dir = p.parent_path();
  std::string name = "." + p.filename().string() + ".tmp" + std::to_string(getpid()) + "-" +
                     std::to_string(tempCounter++);
  tempPath_ = (dir.empty() ? std::filesystem::path(name) : dir / name).string();
  file_ = std::fopen(tempPath_.c_str(), "wb");
  if (!file_) {
    Error e = IoError(finalPath, "cannot create file");
    tempPath_.clear();
    return e;
  }
  return {};
}

Status AtomicFile::Write(const void* data, size_t bytes) {
  if (!file_) return Error{finalPath_ + ": write to a file that is not open"};
  if (bytes && std::fwrite(data, 1, bytes, file_) != bytes) return IoError(finalPath_, "write failed");
  return {};
}

Status AtomicFile::Commit() {
  if (!file_) return Error{finalPath_ + ": commit of a file that is not open"};
  bool ok = std::fflush(file_) == 0;
  ok = (std::fclose(file_) == 0) && ok;
  file_ = nullptr;
  if (!ok) {
    Error e = IoError(finalPath_, "write failed");
    std::remove(tempPath_.c_str());
    tempPath_.clear();
    return e;
  }
  if (std::rename(tempPath_.c_str(), finalPath_.c_str()) != 0) {
    Error e = IoError(finalPath_, "cannot rename temporary file onto");
    std::remove(tempPath_.c_str());
    tempPath_.clear();
    return e;
  }
  tempPath_.clear();
  return {};
}

void AtomicFile::Abandon() {
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
  }
  if (!tempPath_.empty()) {
    std::remove(tempPath_.c_str());
    tempPath_.clear();
  }
}

}  // namespace shl
