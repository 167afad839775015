// Writers never leave a half-written file under the final name. AtomicFile
// writes a new or replaced regular file through a temporary
// ".<name>.tmp<pid>@<host>-<n>" in the target's folder and renames it onto the
// target in Commit(). Destroyed without Commit (an error, an exception, an
// early return), it removes the temporary and the previous file is intact.
//
// It treats what stands at the output path as a careful Unix tool does:
// - a symlink is followed: its target is replaced and the link stays a link;
// - a file being replaced keeps its mode, and its owner and group where the
//   process may set them (root);
// - an output that exists and is not a regular file (/dev/null, /dev/full,
//   a FIFO, a terminal) is written through: opened for writing, with no
//   temporary and no rename. Such a stream cannot seek (Seekable() is false);
// - a directory is refused ("<path>: is a directory").
// Temporaries are removed when the process dies of SIGINT, SIGTERM, SIGHUP or
// SIGPIPE (it then dies of the signal as before), and a later write of the
// same target removes the temporaries of processes that no longer exist
// (killed with SIGKILL, crashed).
#pragma once

#include <sys/types.h>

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

  // Opens a stream for Write / Stream: the temporary beside the target, or
  // the output itself when it is written through.
  Status Open(const std::string& finalPath);
  // For writers that want a file name rather than a stream (OpenImageIO):
  // StagingPath(), ending in `suffix` (".exr", so the writer picks the
  // format), is where they write; Commit moves it onto the target, or copies
  // it into an output that is written through.
  Status OpenStaged(const std::string& finalPath, const std::string& suffix);

  Status Write(const void* data, size_t bytes);
  // Flushes and closes, then renames onto the final path (keeping the
  // replaced file's mode); for an output written through, reports the
  // device's write errors ("/dev/full: write failed: No space left on device").
  Status Commit();
  // Removes the temporary (no-op if already committed or never opened).
  void Abandon();

  bool IsOpen() const { return open_; }
  FILE* Stream() { return file_; }
  // False for an output written through (a FIFO or device cannot seek back).
  bool Seekable() const { return open_ && !direct_; }
  const std::string& FinalPath() const { return finalPath_; }
  // The temporary beside the target; empty when the output is written through.
  const std::string& TempPath() const { return tempPath_; }
  const std::string& StagingPath() const { return stagingPath_; }

 private:
  Status Prepare(const std::string& finalPath);
  Status OpenOutputDirectly();
  Status CopyStagedIntoOutput();
  void KeepOwnerAndMode(const std::string& path) const;

  FILE* file_ = nullptr;     // the temporary, or the output written through
  std::string finalPath_;    // as the caller named it (for messages)
  std::string targetPath_;   // symlinks followed: the file that is replaced
  std::string tempPath_;     // stream beside the target
  std::string stagingPath_;  // OpenStaged
  int tempSlot_ = -1;        // slots in the list removed on fatal signals
  int stagingSlot_ = -1;
  bool open_ = false;
  bool direct_ = false;      // written through: not a regular file
  int inheritedFd_ = -1;     // /dev/stdout, /dev/fd/N ...: written through that descriptor
  bool replacing_ = false;   // a regular file stands at the target
  mode_t mode_ = 0;          // ... with this mode and owner
  uid_t uid_ = 0;
  gid_t gid_ = 0;
};

// The list of temporaries that a fatal signal removes belongs to the process.
// A module loaded at run time with its own copy of this code (the image
// module of util/imagemodule.h) keeps its temporaries in its host's list:
// the host hands ProcessTemporaryList() over, the module calls
// UseTemporaryList() with it before writing anything.
struct TemporaryList {
  int (*add)(const char* path);  // a slot, or -1 when the list is full
  void (*release)(int slot);
};
TemporaryList ProcessTemporaryList();
void UseTemporaryList(const TemporaryList& list);

}  // namespace shl
