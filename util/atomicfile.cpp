#include "util/atomicfile.h"

#include <dirent.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <vector>

namespace shl {

namespace {

namespace fs = std::filesystem;

std::atomic<int> tempCounter{0};

Error IoError(const std::string& path, const char* what, int err) {
  return Error{path + ": " + what + ": " + std::strerror(err)};
}

// ------------------------------------------- temporaries removed on signals
//
// A fixed table, because the signal handler may neither allocate nor lock:
// a slot is claimed (0 -> 1), filled, then published (-> 2); the handler
// unlinks the published ones. 32 temporaries at once is far more than any
// tool keeps; past that, a later run removes the leftovers as stale.

constexpr int kMaxTemporaries = 32;
constexpr int kFree = 0, kFilling = 1, kLive = 2;

struct TemporarySlot {
  std::atomic<int> state{kFree};
  char path[PATH_MAX];
};
TemporarySlot gTemporaries[kMaxTemporaries];

constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE};

void RemoveTemporariesAndDie(int sig) {
  for (TemporarySlot& t : gTemporaries)
    if (t.state.load(std::memory_order_acquire) == kLive) ::unlink(t.path);
  struct sigaction dfl{};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  // The signal is blocked while its handler runs: it is delivered, now with
  // the default action, as soon as the handler returns.
  ::raise(sig);
}

void InstallCleanupHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa{};
    sa.sa_handler = RemoveTemporariesAndDie;
    sigemptyset(&sa.sa_mask);
    for (int sig : kCleanupSignals) sigaddset(&sa.sa_mask, sig);
    for (int sig : kCleanupSignals) {
      // Leave alone what the program or its parent chose: SIGHUP ignored
      // under nohup, a handler of the program's own.
      struct sigaction old{};
      if (::sigaction(sig, nullptr, &old) == 0 && !(old.sa_flags & SA_SIGINFO) && old.sa_handler == SIG_DFL)
        ::sigaction(sig, &sa, nullptr);
    }
  });
}

int AddToLocalList(const char* path) {
  InstallCleanupHandlers();
  const size_t length = std::strlen(path);
  if (length >= PATH_MAX) return -1;
  for (int i = 0; i < kMaxTemporaries; ++i) {
    int expected = kFree;
    if (gTemporaries[i].state.compare_exchange_strong(expected, kFilling, std::memory_order_acquire)) {
      std::memcpy(gTemporaries[i].path, path, length + 1);
      gTemporaries[i].state.store(kLive, std::memory_order_release);
      return i;
    }
  }
  return -1;
}

void ReleaseFromLocalList(int slot) { gTemporaries[slot].state.store(kFree, std::memory_order_release); }

// This copy's list, or the host's (UseTemporaryList, called before any
// temporary exists, so a plain variable).
TemporaryList gList{AddToLocalList, ReleaseFromLocalList};

int RegisterTemporary(const std::string& path) { return gList.add(path.c_str()); }

// After the temporary was renamed or removed (not before: a signal in
// between would leave it behind).
void ReleaseTemporary(int& slot) {
  if (slot >= 0) gList.release(slot);
  slot = -1;
}

}  // namespace

TemporaryList ProcessTemporaryList() { return gList; }
void UseTemporaryList(const TemporaryList& list) { gList = list; }

namespace {

// ------------------------------------------------------------ the target

// The file a write to `path` lands on: symlinks followed (a relative link
// against the link's folder), at most 40 of them, as the kernel does.
Expected<std::string> FollowSymlinks(const std::string& path) {
  std::string p = path;
  for (int hops = 0; hops <= 40; ++hops) {
    struct stat st;
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p;
    std::vector<char> buf(PATH_MAX);
    const ssize_t n = ::readlink(p.c_str(), buf.data(), buf.size());
    if (n <= 0 || size_t(n) >= buf.size()) return IoError(path, "cannot read symbolic link", errno);
    std::string link(buf.data(), size_t(n));
    const fs::path dir = fs::path(p).parent_path();
    p = link[0] == '/' || dir.empty() ? link : (dir / link).string();
  }
  return IoError(path, "cannot follow", ELOOP);
}

// The descriptor a path such as /dev/stdout or /dev/fd/3 names in this
// process, or -1. Such an output is whatever the shell connected (a pipe, a
// terminal, a file opened for appending): it is written through a duplicate
// of that descriptor, with its offset and flags, never renamed over.
int InheritedDescriptor(const std::string& path) {
  if (path == "/dev/stdout") return STDOUT_FILENO;
  if (path == "/dev/stderr") return STDERR_FILENO;
  for (const char* prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    const size_t n = std::strlen(prefix);
    if (path.compare(0, n, prefix) != 0 || path.size() == n || path.size() > n + 9) continue;
    int fd = 0;
    for (size_t i = n; i < path.size(); ++i) {
      if (!std::isdigit(static_cast<unsigned char>(path[i]))) return -1;
      fd = fd * 10 + (path[i] - '0');
    }
    return fd;
  }
  return -1;
}

fs::path FolderOf(const std::string& path) {
  const fs::path dir = fs::path(path).parent_path();
  return dir.empty() ? fs::path(".") : dir;
}

// The host name is part of a temporary's name because a folder may be shared
// between machines (NFS, a render farm): a process id says whether a writer is
// alive only on the host that wrote it, so only those temporaries are judged.
const std::string& HostName() {
  static const std::string host = [] {
    char buf[HOST_NAME_MAX + 1] = {};
    if (::gethostname(buf, sizeof buf - 1) != 0 || !buf[0]) return std::string("localhost");
    std::string h(buf);
    for (char& c : h)  // keep the name a plain file-name component
      if (c == '/' || c == '@') c = '_';
    return h;
  }();
  return host;
}

std::string TemporaryName(const std::string& target) {
  return "." + fs::path(target).filename().string() + ".tmp" + std::to_string(getpid()) + "@" + HostName() +
         "-" + std::to_string(tempCounter++);
}

// Removes ".<name>.tmp<pid>@<host>-<n>..." beside the target written on this
// host whose process no longer exists (a process of another user answers
// EPERM and is left alone; another host's temporaries are never touched).
void RemoveStaleTemporaries(const std::string& target) {
  const std::string prefix = "." + fs::path(target).filename().string() + ".tmp";
  const std::string hostPart = "@" + HostName() + "-";
  DIR* dir = ::opendir(FolderOf(target).c_str());
  if (!dir) return;
  while (const dirent* e = ::readdir(dir)) {
    const char* name = e->d_name;
    if (std::strncmp(name, prefix.c_str(), prefix.size()) != 0) continue;
    const char* digits = name + prefix.size();
    if (!std::isdigit(static_cast<unsigned char>(*digits))) continue;
    char* end = nullptr;
    const long pid = std::strtol(digits, &end, 10);
    if (std::strncmp(end, hostPart.c_str(), hostPart.size()) != 0) continue;
    end += hostPart.size();
    // The counter, then the end of the name or a suffix: host "node" must not
    // take "node-1"'s temporaries for its own.
    if (!std::isdigit(static_cast<unsigned char>(*end)) || pid <= 0 || pid == getpid()) continue;
    while (std::isdigit(static_cast<unsigned char>(*end))) ++end;
    if (*end != '\0' && *end != '.') continue;
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;
    struct stat st;
    if (::fstatat(::dirfd(dir), name, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISREG(st.st_mode))
      ::unlinkat(::dirfd(dir), name, 0);
  }
  ::closedir(dir);
}

}  // namespace

AtomicFile::~AtomicFile() { Abandon(); }

Status AtomicFile::Prepare(const std::string& finalPath) {
  Abandon();
  finalPath_ = finalPath;
  inheritedFd_ = InheritedDescriptor(finalPath);
  if (inheritedFd_ >= 0) {
    if (::fcntl(inheritedFd_, F_GETFD) < 0) return IoError(finalPath, "cannot write", EBADF);
    targetPath_ = finalPath;
    direct_ = true;
    replacing_ = false;
    return {};
  }
  Expected<std::string> target = FollowSymlinks(finalPath);
  if (!target) return target.status();
  targetPath_ = *target;
  replacing_ = direct_ = false;
  struct stat st;
  if (::stat(targetPath_.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return Error{finalPath + ": is a directory"};
    direct_ = !S_ISREG(st.st_mode);
    replacing_ = !direct_;
    mode_ = st.st_mode;
    uid_ = st.st_uid;
    gid_ = st.st_gid;
  }
  if (!direct_) RemoveStaleTemporaries(targetPath_);
  return {};
}

Status AtomicFile::OpenOutputDirectly() {
  const int fd = inheritedFd_ >= 0 ? ::fcntl(inheritedFd_, F_DUPFD_CLOEXEC, 0)
                                   : ::open(targetPath_.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return IoError(finalPath_, "cannot open for writing", errno);
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    const int err = errno;
    ::close(fd);
    return IoError(finalPath_, "cannot open for writing", err);
  }
  return {};
}

Status AtomicFile::Open(const std::string& finalPath) {
  if (Status s = Prepare(finalPath); !s) return s;
  if (direct_) {
    if (Status s = OpenOutputDirectly(); !s) return s;
    open_ = true;
    return {};
  }
  // O_EXCL: never write through something planted under the temporary's
  // name; a name taken (a leftover of an earlier process with our pid, in
  // another pid namespace) is skipped for the next. A replaced file's
  // contents are never more readable while written than the file was.
  const mode_t createMode = replacing_ ? (mode_ & 0777) | S_IWUSR : 0666;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tempPath_ = (FolderOf(targetPath_) / TemporaryName(targetPath_)).string();
    tempSlot_ = RegisterTemporary(tempPath_);  // before it exists: a signal may come at once
    fd = ::open(tempPath_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, createMode);
    if (fd < 0) ReleaseTemporary(tempSlot_);
    if (fd < 0 && errno != EEXIST) break;
  }
  file_ = fd < 0 ? nullptr : ::fdopen(fd, "wb");
  if (!file_) {
    const int err = errno;
    if (fd >= 0) ::close(fd);
    if (fd < 0) tempPath_.clear();  // not ours to remove (EEXIST)
    Abandon();
    return IoError(finalPath, "cannot create file", err);
  }
  open_ = true;
  return {};
}

Status AtomicFile::OpenStaged(const std::string& finalPath, const std::string& suffix) {
  if (Status s = Prepare(finalPath); !s) return s;
  if (direct_) {
    // The writer's file goes to the temporary folder and is copied into the
    // output at Commit: nothing is created beside /dev/null.
    if (Status s = OpenOutputDirectly(); !s) return s;
    std::error_code ec;
    const fs::path tmp = fs::temp_directory_path(ec);
    stagingPath_ = ((ec ? fs::path("/tmp") : tmp) / (TemporaryName(targetPath_) + suffix)).string();
  } else {
    stagingPath_ = (FolderOf(targetPath_) / (TemporaryName(targetPath_) + suffix)).string();
  }
  stagingSlot_ = RegisterTemporary(stagingPath_);
  open_ = true;
  return {};
}

Status AtomicFile::Write(const void* data, size_t bytes) {
  if (!file_ || !stagingPath_.empty()) return Error{finalPath_ + ": write to a file that is not open"};
  if (bytes && std::fwrite(data, 1, bytes, file_) != bytes) return IoError(finalPath_, "write failed", errno);
  return {};
}

Status AtomicFile::CopyStagedIntoOutput() {
  FILE* in = std::fopen(stagingPath_.c_str(), "rb");
  if (!in) return IoError(finalPath_, "cannot read the staged file", errno);
  std::vector<char> chunk(1 << 20);
  Status s;
  for (size_t got; s.ok() && (got = std::fread(chunk.data(), 1, chunk.size(), in)) > 0;)
    if (std::fwrite(chunk.data(), 1, got, file_) != got) s = IoError(finalPath_, "write failed", errno);
  if (s.ok() && std::ferror(in)) s = IoError(finalPath_, "cannot read the staged file", errno);
  std::fclose(in);
  return s;
}

// A replaced file keeps its owner and group where the process may set them
// (root; a user may still set a group of theirs), then its mode. Set-id bits
// are kept only with the owner and group they were set for.
void AtomicFile::KeepOwnerAndMode(const std::string& path) const {
  if (!replacing_) return;
  struct stat now;
  if (::stat(path.c_str(), &now) != 0) return;
  bool sameOwner = now.st_uid == uid_ && now.st_gid == gid_;
  if (!sameOwner) {
    if (::chown(path.c_str(), uid_, gid_) == 0)
      sameOwner = true;
    else
      (void)!::chown(path.c_str(), uid_t(-1), gid_);
  }
  ::chmod(path.c_str(), mode_ & (sameOwner ? 07777 : 0777));
}

Status AtomicFile::Commit() {
  if (!open_) return Error{finalPath_ + ": commit of a file that is not open"};
  Status s;
  if (!stagingPath_.empty() && direct_) s = CopyStagedIntoOutput();
  if (file_) {
    int err = 0;
    if (std::fflush(file_) != 0) err = errno;
    if (std::fclose(file_) != 0 && !err) err = errno;
    file_ = nullptr;
    if (err && s.ok()) s = IoError(finalPath_, "write failed", err);
  }
  if (s.ok() && !direct_) {
    const bool staged = !stagingPath_.empty();
    std::string& temp = staged ? stagingPath_ : tempPath_;
    KeepOwnerAndMode(temp);
    if (std::rename(temp.c_str(), targetPath_.c_str()) != 0) {
      s = IoError(finalPath_, "cannot rename temporary file onto", errno);
    } else {
      temp.clear();
      ReleaseTemporary(staged ? stagingSlot_ : tempSlot_);
    }
  }
  Abandon();  // removes what is left: a failed temporary, a staged copy
  return s;
}

void AtomicFile::Abandon() {
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
  }
  for (auto [path, slot] : {std::pair{&tempPath_, &tempSlot_}, std::pair{&stagingPath_, &stagingSlot_}}) {
    if (!path->empty()) ::unlink(path->c_str());
    path->clear();
    ReleaseTemporary(*slot);
  }
  open_ = false;
}

}  // namespace shl
