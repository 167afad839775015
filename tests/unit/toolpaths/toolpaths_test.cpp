// Every tool that writes files, run as a user would against what may stand
// at its output path: a symlink (the target is written, the link kept), a
// FIFO (read from the other side), a file of mode 0640 (the mode is kept)
// and, as root, device nodes made with mknod (written through, still
// devices). Then the inputs the tools must refuse: their own output, /dev/zero
// and directories. Each written output must equal, byte for byte, what the
// tool writes to a new plain file.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/unit/scratch.h"
#include "util/imageio.h"

namespace shl {
namespace {

namespace fs = std::filesystem;

std::string Dir() { return shl::test::ProcessScratchDir("shl_toolpaths"); }

std::string Tool(const std::string& name) { return std::string(SHL_BINARY_DIR) + "/tools/" + name + "/" + name; }

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Put(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

struct RunResult {
  int code;
  std::string err;
};

// Runs a shell command line; stdout is discarded, stderr returned. Every
// command runs under `timeout`, so a tool that blocks fails instead of hanging.
RunResult Shell(const std::string& cmd) {
  const std::string errFile = Dir() + "stderr.txt";
  const int status = std::system(("timeout 60 sh -c '" + cmd + "' >/dev/null 2>" + errFile).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(errFile)};
}

// A writer: its name, the extension of its output and its command line, with
// {} where the output path goes.
struct Writer {
  std::string name, ext, command;
  std::string For(const std::string& out) const {
    std::string c = command;
    c.replace(c.find("{}"), 2, out);
    return c;
  }
};

// The inputs, made once with the tools themselves.
class ToolPaths : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string d = Dir();
    Put(d + "scene.obj",
        "v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\nv -2 0 0\nv 2 0 0\nv 2 2 0\nv -2 2 0\n"
        "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\n");
    Put(d + "scene.rib", "Display \"x.exr\" \"file\" \"rgba\"\nWorldBegin\nSphere 1 -1 1 360\nWorldEnd\n");
    fs::copy_file(std::string(SHL_SOURCE_DIR) + "/shaders/constant.sl", d + "constant.sl",
                  fs::copy_options::overwrite_existing);
    Image env(16, 8, 3);
    for (size_t i = 0; i < env.pixels.size(); ++i) env.pixels[i] = 0.5f + 0.1f * float(i % 7);
    ASSERT_TRUE(WriteImage(d + "env.exr", env).ok());
    Image ball(16, 16, 3);
    for (float& v : ball.pixels) v = 0.5f;
    ASSERT_TRUE(WriteImage(d + "ball.exr", ball).ok());
    for (const std::string& cmd :
         {Tool("meshtoptc") + " -q " + d + "scene.obj -o " + d + "cloud.ptc --points 300 --lookfrom 0,3,6 "
                                                                   "--lookat 0,0.5,0 --resolution 64x48",
          Tool("shbake") + " -q " + d + "cloud.ptc " + d + "baked.ptc --samples 16 --bands 2",
          Tool("shrelight") + " -q " + d + "baked.ptc " + d + "relit.ptc -l dir:0,1,0",
          Tool("brickmake") + " -progress 0 " + d + "relit.ptc " + d + "map.bkm"}) {
      const RunResult r = Shell(cmd);
      ASSERT_EQ(r.code, 0) << cmd << "\n" << r.err;
    }
  }

  static std::vector<Writer> Writers() {
    const std::string d = Dir();
    return {
        {"ptcmerge", ".ptc", Tool("ptcmerge") + " " + d + "cloud.ptc -o {}"},
        {"meshtoptc", ".ptc", Tool("meshtoptc") + " -q " + d + "scene.obj --points 200 -o {}"},
        {"shbake", ".ptc", Tool("shbake") + " -q --samples 16 --bands 2 " + d + "cloud.ptc {}"},
        {"shrelight", ".ptc", Tool("shrelight") + " -q " + d + "baked.ptc {} -l dir:0,1,0"},
        {"brickmake", ".bkm", Tool("brickmake") + " -progress 0 " + d + "relit.ptc {}"},
        {"shsl", ".slx", Tool("shsl") + " -q " + d + "constant.sl -o {}"},
        {"shenv", ".json", Tool("shenv") + " -q " + d + "env.exr -o {}"},
        // PNG, not EXR: OpenImageIO stamps EXR files with the time (capDate).
        {"shenv-image", ".png", Tool("shenv") + " -q " + d + "env.exr --irradiance {}"},
        {"shfit", ".json", Tool("shfit") + " --ball " + d + "ball.exr --center 8,8 --radius 6 --bands 2 -o {}"},
        {"catrib", ".rib", Tool("catrib") + " " + d + "scene.rib -o {}"},
        {"bkmview", ".png", Tool("bkmview") + " " + d + "map.bkm -c unoccluded --width 32 --height 24 -o {}"},
        {"ptcview", ".png", Tool("ptcview") + " " + d + "relit.ptc -c unoccluded --size 32x24 -o {}"},
    };
  }

  // What the writer makes as a new plain file: what every other output must hold.
  static const std::string& Reference(const Writer& w) {
    static std::map<std::string, std::string> made;
    auto it = made.find(w.name);
    if (it == made.end()) {
      const std::string out = Dir() + "ref-" + w.name + w.ext;
      const RunResult r = Shell(w.For(out));
      EXPECT_EQ(r.code, 0) << w.For(out) << "\n" << r.err;
      it = made.emplace(w.name, Slurp(out)).first;
      EXPECT_GT(it->second.size(), 10u) << w.name;
    }
    return it->second;
  }

  // No temporaries left in the folder by any run.
  static void ExpectNoTemporaries() {
    for (const auto& e : fs::directory_iterator(Dir()))
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
};

TEST_F(ToolPaths, SymlinkTargetIsWrittenAndTheLinkKept) {
  for (const Writer& w : Writers()) {
    SCOPED_TRACE(w.name);
    const std::string target = Dir() + "target-" + w.name + w.ext, link = Dir() + "link-" + w.name + w.ext;
    Put(target, "old contents");
    fs::create_symlink(fs::path(target).filename(), link);
    const RunResult r = Shell(w.For(link));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(link));
    EXPECT_EQ(fs::read_symlink(link), fs::path(target).filename());
    EXPECT_TRUE(Slurp(target) == Reference(w)) << "the target does not hold the tool's output";
  }
  ExpectNoTemporaries();
}

TEST_F(ToolPaths, FifoIsWrittenThroughToItsReader) {
  for (const Writer& w : Writers()) {
    SCOPED_TRACE(w.name);
    const std::string fifo = Dir() + "fifo-" + w.name + w.ext, copy = Dir() + "fifo-copy-" + w.name;
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    // The reader on the other side, in the background; the tool's status is the shell's.
    const RunResult r = Shell("cat " + fifo + " > " + copy + " & " + w.For(fifo) + "; s=$?; wait; exit $s");
    ASSERT_EQ(r.code, 0) << r.err;
    struct stat st;
    ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode));
    EXPECT_TRUE(Slurp(copy) == Reference(w)) << "the reader did not get the tool's output";
  }
  ExpectNoTemporaries();
}

TEST_F(ToolPaths, ReplacedFileKeepsItsMode) {
  for (const Writer& w : Writers()) {
    SCOPED_TRACE(w.name);
    const std::string out = Dir() + "mode-" + w.name + w.ext;
    Put(out, "old contents");
    ASSERT_EQ(::chmod(out.c_str(), 0640), 0);
    if (geteuid() == 0) {  // given to nobody: root must keep the owner too
      ASSERT_EQ(::chown(out.c_str(), 65534, 65534), 0);
    }
    const RunResult r = Shell(w.For(out));
    ASSERT_EQ(r.code, 0) << r.err;
    struct stat st;
    ASSERT_EQ(::stat(out.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0640u);
    if (geteuid() == 0) {
      EXPECT_EQ(st.st_uid, 65534u);
      EXPECT_EQ(st.st_gid, 65534u);
    }
    EXPECT_TRUE(Slurp(out) == Reference(w));
  }
  ExpectNoTemporaries();
}

// Copies of /dev/null and /dev/full in the test's folder: a tool that
// replaced its output would turn them into regular files (as root, the real
// ones too, which is why the test uses copies).
TEST_F(ToolPaths, DeviceNodesAreWrittenThrough) {
  if (geteuid() != 0) GTEST_SKIP() << "mknod needs root (CI runs as root)";
  struct stat null, full;
  ASSERT_EQ(::stat("/dev/null", &null), 0);
  ASSERT_EQ(::stat("/dev/full", &full), 0);
  for (const Writer& w : Writers()) {
    SCOPED_TRACE(w.name);
    const std::string nullNode = Dir() + "null-" + w.name + w.ext, fullNode = Dir() + "full-" + w.name + w.ext;
    if (::mknod(nullNode.c_str(), S_IFCHR | 0666, null.st_rdev) != 0)
      GTEST_SKIP() << "mknod refused here: " << std::strerror(errno);
    ASSERT_EQ(::mknod(fullNode.c_str(), S_IFCHR | 0666, full.st_rdev), 0);

    const RunResult ok = Shell(w.For(nullNode));
    EXPECT_EQ(ok.code, 0) << ok.err;
    const RunResult fail = Shell(w.For(fullNode));
    EXPECT_EQ(fail.code, 1) << fail.err;
    EXPECT_NE(fail.err.find(fullNode + ": write failed: No space left on device\n"), std::string::npos) << fail.err;

    for (const auto& [node, dev] : {std::pair{nullNode, null.st_rdev}, std::pair{fullNode, full.st_rdev}}) {
      struct stat st;
      ASSERT_EQ(::lstat(node.c_str(), &st), 0);
      EXPECT_TRUE(S_ISCHR(st.st_mode)) << node << " is no longer a device";
      EXPECT_EQ(st.st_rdev, dev) << node;
    }
  }
  ExpectNoTemporaries();
}

TEST_F(ToolPaths, OutputOverItsOwnInputIsRefused) {
  const std::string d = Dir();
  for (const auto& [from, to] : {std::pair{"constant.sl", "same.sl"}, std::pair{"scene.obj", "same.obj"},
                                 std::pair{"env.exr", "same.exr"}, std::pair{"cloud.ptc", "same.ptc"}})
    fs::copy_file(d + from, d + to, fs::copy_options::overwrite_existing);
  fs::create_symlink("same.ptc", d + "same-link.ptc");
  const std::string dotted = d + "./same.exr";
  const struct {
    std::string command, output;
  } cases[] = {
      {Tool("shsl") + " " + d + "same.sl -o " + d + "same.sl", d + "same.sl"},
      {Tool("meshtoptc") + " " + d + "same.obj --points 10 -o " + d + "same.obj", d + "same.obj"},
      {Tool("shenv") + " " + d + "same.exr --irradiance " + dotted, dotted},
      {Tool("shfit") + " --ball " + d + "same.exr --center 8,8 --radius 6 --render " + dotted, dotted},
      {Tool("shbake") + " " + d + "same.ptc " + d + "same-link.ptc", d + "same-link.ptc"},
      {Tool("shrelight") + " " + d + "same.ptc " + d + "same-link.ptc -l dir:0,1,0", d + "same-link.ptc"},
  };
  const std::map<std::string, std::string> before = {{"same.sl", Slurp(d + "same.sl")},
                                                     {"same.obj", Slurp(d + "same.obj")},
                                                     {"same.exr", Slurp(d + "same.exr")},
                                                     {"same.ptc", Slurp(d + "same.ptc")}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.command);
    const RunResult r = Shell(c.command);
    EXPECT_EQ(r.code, 1);
    const std::string tool = fs::path(c.command.substr(0, c.command.find(' '))).filename().string();
    EXPECT_EQ(r.err, tool + ": " + c.output + ": input and output are the same file\n");
  }
  for (const auto& [name, bytes] : before) EXPECT_TRUE(Slurp(d + name) == bytes) << name << " was changed";
}

// Inputs read whole: /dev/zero would grow without bound or never end.
TEST_F(ToolPaths, DevZeroAsAnInputIsRefused) {
  const std::string d = Dir();
  const std::string zero = "/dev/zero: not a regular file (a character device)";
  const struct {
    std::string command, message;
  } cases[] = {
      {Tool("meshtoptc") + " /dev/zero --points 10 -o " + d + "z.ptc", "meshtoptc: " + zero},
      {Tool("shsl") + " /dev/zero -o " + d + "z.slx", "/dev/zero: error: not a regular file (a character device)"},
      {Tool("shrelight") + " " + d + "baked.ptc " + d + "z.ptc -l sh:/dev/zero", "shrelight: " + zero},
      {Tool("shrelight") + " " + d + "baked.ptc " + d + "z.ptc -l env:/dev/zero", "shrelight: " + zero},
      {Tool("bkminfo") + " " + d + "map.bkm --lookup-file /dev/zero", "bkminfo: " + zero},
      {Tool("shenv") + " /dev/zero", "shenv: " + zero},
      {Tool("shfit") + " --ball /dev/zero --center 8,8 --radius 6", "shfit: " + zero},
      {Tool("shbake") + " " + d + "cloud.ptc " + d + "z.ptc --occluders /dev/zero", "shbake: " + zero},
      {Tool("ptcinfo") + " /dev/zero", "ptcinfo: " + zero},
      {Tool("bkminfo") + " /dev/zero", "bkminfo: " + zero},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.command);
    const RunResult r = Shell(c.command);
    EXPECT_EQ(r.code, 1);
    EXPECT_EQ(r.err.substr(0, r.err.find('\n')), c.message);
  }
  EXPECT_FALSE(fs::exists(d + "z.ptc"));
  EXPECT_FALSE(fs::exists(d + "z.slx"));
}

TEST_F(ToolPaths, DirectoryAsAnInputSaysSo) {
  const std::string d = Dir(), sub = Dir() + "folder";
  fs::create_directories(sub);
  const std::string is = sub + ": is a directory";
  const struct {
    std::string command, message;
  } cases[] = {
      {Tool("meshtoptc") + " " + sub + " --points 10 -o " + d + "z.ptc", "meshtoptc: " + is},
      {Tool("shbake") + " " + d + "cloud.ptc " + d + "z.ptc --occluders " + sub, "shbake: " + is},
      {Tool("catrib") + " " + sub, is},
      {Tool("shrelight") + " " + d + "baked.ptc " + d + "z.ptc -l sh:" + sub, "shrelight: " + is},
      {Tool("shsl") + " " + sub, sub + ": error: is a directory"},
      {Tool("shenv") + " " + sub, "shenv: " + is},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.command);
    const RunResult r = Shell(c.command);
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  }
}

TEST_F(ToolPaths, DirectoryAsAnOutputIsRefused) {
  for (const Writer& w : Writers()) {
    if (w.name != "ptcmerge" && w.name != "bkmview" && w.name != "catrib") continue;  // stream, staged, RIB
    SCOPED_TRACE(w.name);
    const std::string sub = Dir() + "outdir-" + w.name + w.ext;
    fs::create_directories(sub);
    const RunResult r = Shell(w.For(sub));
    EXPECT_EQ(r.code, 1);
    EXPECT_EQ(r.err, w.name + ": " + sub + ": is a directory\n");
    EXPECT_TRUE(fs::is_directory(sub));
    EXPECT_TRUE(fs::is_empty(sub));
  }
}

TEST_F(ToolPaths, LookupFileErrorsQuoteBinaryBytes) {
  const std::string file = Dir() + "binary.txt";
  Put(file, std::string("\x1b[2J\x01\xff,0,0,0,0,1,0.1\n", 20));
  const RunResult r = Shell(Tool("bkminfo") + " " + Dir() + "map.bkm --lookup-file " + file);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bkminfo: " + file + ":1: x '\\x1b[2J\\x01\\xff' is not a number\n");
}

}  // namespace
}  // namespace shl
