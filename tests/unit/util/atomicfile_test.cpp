// AtomicFile against what may stand at an output path (a symlink, a file
// with its own mode, a device, a directory), on fatal signals, and with
// temporaries left behind by processes that are gone.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "util/atomicfile.h"

namespace shl {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(testing::TempDir()) / ("shl_atomicfile_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string Slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  static void Put(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }
  // Every name in the folder that is not in `keep`: temporaries left behind.
  std::vector<std::string> Leftovers(const std::vector<std::string>& keep) const {
    std::vector<std::string> extra;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const std::string name = e.path().filename().string();
      if (std::find(keep.begin(), keep.end(), name) == keep.end()) extra.push_back(name);
    }
    return extra;
  }
  static Status WriteAll(const std::string& path, const std::string& text) {
    AtomicFile f;
    if (Status s = f.Open(path); !s) return s;
    if (Status s = f.Write(text.data(), text.size()); !s) return s;
    return f.Commit();
  }

  fs::path dir_;
};

TEST_F(AtomicFileTest, SymlinkIsFollowedAndKept) {
  Put(Path("target.txt"), "old");
  fs::create_symlink("target.txt", Path("link.txt"));  // relative, as ln -s makes them
  ASSERT_TRUE(WriteAll(Path("link.txt"), "new").ok());
  EXPECT_TRUE(fs::is_symlink(Path("link.txt")));
  EXPECT_EQ(fs::read_symlink(Path("link.txt")), "target.txt");
  EXPECT_EQ(Slurp(Path("target.txt")), "new");
  EXPECT_EQ(Leftovers({"target.txt", "link.txt"}), std::vector<std::string>{});

  // A chain of links, and a dangling one: the file is made where it points.
  fs::create_symlink("link.txt", Path("chain.txt"));
  ASSERT_TRUE(WriteAll(Path("chain.txt"), "via chain").ok());
  EXPECT_EQ(Slurp(Path("target.txt")), "via chain");
  fs::create_symlink("made.txt", Path("dangling.txt"));
  ASSERT_TRUE(WriteAll(Path("dangling.txt"), "made").ok());
  EXPECT_TRUE(fs::is_symlink(Path("dangling.txt")));
  EXPECT_EQ(Slurp(Path("made.txt")), "made");

  fs::create_symlink("loop2", Path("loop1"));
  fs::create_symlink("loop1", Path("loop2"));
  const Status loop = WriteAll(Path("loop1"), "x");
  ASSERT_FALSE(loop.ok());
  EXPECT_EQ(loop.message(), Path("loop1") + ": cannot follow: Too many levels of symbolic links");
}

TEST_F(AtomicFileTest, ReplacedFileKeepsItsMode) {
  Put(Path("private.txt"), "old");
  ASSERT_EQ(::chmod(Path("private.txt").c_str(), 0640), 0);
  ASSERT_TRUE(WriteAll(Path("private.txt"), "new").ok());
  struct stat st;
  ASSERT_EQ(::stat(Path("private.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  EXPECT_EQ(Slurp(Path("private.txt")), "new");
  if (geteuid() == 0) {  // only root can give a file away and keep it so
    ASSERT_EQ(::chown(Path("private.txt").c_str(), 65534, 65534), 0);
    ASSERT_TRUE(WriteAll(Path("private.txt"), "newer").ok());
    ASSERT_EQ(::stat(Path("private.txt").c_str(), &st), 0);
    EXPECT_EQ(st.st_uid, 65534u);
    EXPECT_EQ(st.st_gid, 65534u);
    EXPECT_EQ(st.st_mode & 07777, 0640u);
  }
}

TEST_F(AtomicFileTest, DirectoryIsRefused) {
  fs::create_directories(Path("sub"));
  const Status s = WriteAll(Path("sub"), "x");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), Path("sub") + ": is a directory");
  EXPECT_TRUE(fs::is_directory(Path("sub")));
}

TEST_F(AtomicFileTest, DevicesAreWrittenThrough) {
  // The system's own nodes: nothing is created beside them, nothing replaced.
  AtomicFile null;
  ASSERT_TRUE(null.Open("/dev/null").ok());
  EXPECT_FALSE(null.Seekable());
  EXPECT_EQ(null.TempPath(), "");
  ASSERT_TRUE(null.Write("abc", 3).ok());
  ASSERT_TRUE(null.Commit().ok());
  struct stat st;
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));

  const std::string big(1 << 16, 'x');  // more than stdio buffers
  const Status full = WriteAll("/dev/full", big);
  ASSERT_FALSE(full.ok());
  EXPECT_EQ(full.message(), "/dev/full: write failed: No space left on device");
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));

  // A staged write (as the image writers do) is copied into the device.
  AtomicFile staged;
  ASSERT_TRUE(staged.OpenStaged("/dev/null", ".exr").ok());
  const std::string staging = staged.StagingPath();
  EXPECT_NE(staging.rfind(".exr"), std::string::npos);
  Put(staging, "image bytes");
  ASSERT_TRUE(staged.Commit().ok());
  EXPECT_FALSE(fs::exists(staging));
}

TEST_F(AtomicFileTest, FifoIsWrittenThrough) {
  ASSERT_EQ(::mkfifo(Path("pipe").c_str(), 0600), 0);
  const pid_t reader = fork();
  ASSERT_GE(reader, 0);
  if (reader == 0) {  // the other side: copy what arrives into a file
    const int in = ::open(Path("pipe").c_str(), O_RDONLY);
    const int out = ::open(Path("copy").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    char buf[4096];
    for (ssize_t n; (n = ::read(in, buf, sizeof buf)) > 0;)
      if (::write(out, buf, size_t(n)) != n) _exit(1);
    _exit(0);
  }
  ASSERT_TRUE(WriteAll(Path("pipe"), "through the pipe").ok());
  int status = 0;
  ASSERT_EQ(waitpid(reader, &status, 0), reader);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(Slurp(Path("copy")), "through the pipe");
  struct stat st;
  ASSERT_EQ(::lstat(Path("pipe").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

// A child opens a temporary, writes, and dies of SIGTERM or SIGINT: the
// temporary goes with it, the previous file stays, and the exit status is the
// signal's.
TEST_F(AtomicFileTest, FatalSignalRemovesTemporaries) {
  for (const int sig : {SIGTERM, SIGINT}) {
    Put(Path("out.bin"), "previous");
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      AtomicFile f, staged;
      if (!f.Open(Path("out.bin")).ok() || !f.Write("partial", 7).ok() || std::fflush(f.Stream()) != 0) _exit(3);
      if (!staged.OpenStaged(Path("image.exr"), ".exr").ok()) _exit(4);
      Put(staged.StagingPath(), "half an image");
      if (!fs::exists(f.TempPath()) || !fs::exists(staged.StagingPath())) _exit(5);
      std::raise(sig);
      _exit(6);  // not reached: the signal is fatal
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_EQ(Slurp(Path("out.bin")), "previous");
    EXPECT_EQ(Leftovers({"out.bin"}), std::vector<std::string>{}) << "signal " << sig;
  }
}

TEST_F(AtomicFileTest, StaleTemporariesOfDeadProcessesAreRemoved) {
  // A pid that is surely gone: a child that has exited and been reaped.
  const pid_t dead = fork();
  ASSERT_GE(dead, 0);
  if (dead == 0) _exit(0);
  ASSERT_EQ(waitpid(dead, nullptr, 0), dead);
  char hostBuf[256] = {};
  ASSERT_EQ(gethostname(hostBuf, sizeof hostBuf - 1), 0);
  const std::string here = "@" + std::string(hostBuf) + "-";
  const std::string d = std::to_string(dead);
  const std::string staleStream = ".out.ptc.tmp" + d + here + "0";
  const std::string staleImage = ".out.ptc.tmp" + d + here + "3.exr";
  const std::string live = ".out.ptc.tmp" + std::to_string(getppid()) + here + "1";  // a process that exists
  const std::string other = ".other.ptc.tmp" + d + here + "0";                         // another target's
  const std::string notOurs = ".out.ptc.tmpx" + d + here + "0";                        // not our pattern
  // Another machine of a farm writing into the same shared folder: its pid
  // means nothing here, so its temporary is left alone.
  const std::string otherHost = ".out.ptc.tmp" + d + "@farm-" + std::string(hostBuf) + "-0";
  // ... and one whose name only starts with ours ("node" and "node-1").
  const std::string longerHost = ".out.ptc.tmp" + d + here + "1-0";
  for (const std::string& n : {staleStream, staleImage, live, other, notOurs, otherHost, longerHost})
    Put(Path(n), "junk");
  ASSERT_TRUE(WriteAll(Path("out.ptc"), "fresh").ok());
  EXPECT_EQ(Slurp(Path("out.ptc")), "fresh");
  EXPECT_FALSE(fs::exists(Path(staleStream)));
  EXPECT_FALSE(fs::exists(Path(staleImage)));
  EXPECT_TRUE(fs::exists(Path(live)));
  EXPECT_TRUE(fs::exists(Path(other)));
  EXPECT_TRUE(fs::exists(Path(notOurs)));
  EXPECT_TRUE(fs::exists(Path(otherHost)));
  EXPECT_TRUE(fs::exists(Path(longerHost)));
}

TEST_F(AtomicFileTest, TakenTemporaryNamesAreSkipped) {
  // Names this process would use next, already standing (left by an earlier
  // process with the same pid, say in another pid namespace).
  AtomicFile probe;
  ASSERT_TRUE(probe.Open(Path("probe")).ok());
  const std::string first = fs::path(probe.TempPath()).filename().string();
  probe.Abandon();
  const int counter = std::stoi(first.substr(first.rfind('-') + 1));
  const std::string stem = first.substr(0, first.rfind('-') + 1);
  const std::string takenStem = ".taken.bin" + stem.substr(std::string(".probe").size());
  std::vector<std::string> planted;
  for (int k = counter + 1; k <= counter + 20; ++k) planted.push_back(takenStem + std::to_string(k));
  for (const std::string& n : planted) Put(Path(n), "not yours");
  ASSERT_TRUE(WriteAll(Path("taken.bin"), "written").ok());
  EXPECT_EQ(Slurp(Path("taken.bin")), "written");
  for (const std::string& n : planted) EXPECT_EQ(Slurp(Path(n)), "not yours") << n;
}

TEST_F(AtomicFileTest, PrivateFileIsPrivateWhileBeingReplaced) {
  Put(Path("secret.txt"), "old");
  ASSERT_EQ(::chmod(Path("secret.txt").c_str(), 0600), 0);
  AtomicFile f;
  ASSERT_TRUE(f.Open(Path("secret.txt")).ok());
  struct stat st;
  ASSERT_EQ(::stat(f.TempPath().c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 077, 0u) << std::oct << (st.st_mode & 07777);
  ASSERT_TRUE(f.Commit().ok());
}

// /dev/stdout and /dev/fd/N are what the shell connected: a file opened for
// appending keeps what it had, a pipe gets the bytes.
TEST_F(AtomicFileTest, InheritedDescriptorsAreWrittenThrough) {
  Put(Path("log.txt"), "head\n");
  for (const char* name : {"/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"}) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      const int fd = ::open(Path("log.txt").c_str(), O_WRONLY | O_APPEND);
      if (fd < 0 || ::dup2(fd, STDOUT_FILENO) < 0) _exit(3);
      _exit(WriteAll(name, std::string(name) + "\n").ok() ? 0 : 4);
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << name << " status " << status;
  }
  EXPECT_EQ(Slurp(Path("log.txt")), "head\n/dev/stdout\n/dev/fd/1\n/proc/self/fd/1\n");
  EXPECT_EQ(Leftovers({"log.txt"}), std::vector<std::string>{});

  int pipeFds[2];
  ASSERT_EQ(::pipe(pipeFds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipeFds[0]);
    if (::dup2(pipeFds[1], STDOUT_FILENO) < 0) _exit(3);
    _exit(WriteAll("/dev/stdout", "through the pipe").ok() ? 0 : 4);
  }
  ::close(pipeFds[1]);
  std::string got;
  char buf[256];
  for (ssize_t n; (n = ::read(pipeFds[0], buf, sizeof buf)) > 0;) got.append(buf, size_t(n));
  ::close(pipeFds[0]);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  EXPECT_EQ(got, "through the pipe");
}

}  // namespace
}  // namespace shl
