// The input checks every tool shares (util/filecheck.h).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "util/filecheck.h"

namespace shl {
namespace {

namespace fs = std::filesystem;

TEST(FileCheck, RegularFilesSameFilesAndPrintableText) {
  const fs::path dir = fs::path(testing::TempDir()) / ("shl_filecheck_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto Path = [&](const std::string& name) { return (dir / name).string(); };
  auto Put = [](const std::string& path, const std::string& text) { std::ofstream(path) << text; };
  Put(Path("a.txt"), "a");
  EXPECT_TRUE(CheckRegularFile(Path("a.txt")).ok());
  EXPECT_EQ(CheckRegularFile(dir.string()).message(), dir.string() + ": is a directory");
  EXPECT_EQ(CheckRegularFile("/dev/zero").message(), "/dev/zero: not a regular file (a character device)");
  ASSERT_EQ(::mkfifo(Path("pipe").c_str(), 0600), 0);
  EXPECT_EQ(CheckRegularFile(Path("pipe")).message(), Path("pipe") + ": not a regular file (a FIFO)");
  EXPECT_EQ(CheckRegularFile(Path("none")).message(), Path("none") + ": cannot open: No such file or directory");

  // Same file by device and inode, whatever the name.
  fs::create_symlink("a.txt", Path("link.txt"));
  fs::create_hard_link(Path("a.txt"), Path("hard.txt"));
  Put(Path("b.txt"), "b");
  const std::string dotted = (dir / "." / "a.txt").string();
  for (const std::string& same : {Path("a.txt"), Path("link.txt"), Path("hard.txt"), dotted})
    EXPECT_EQ(CheckNotSameFile(Path("a.txt"), same).message(), same + ": input and output are the same file");
  EXPECT_TRUE(CheckNotSameFile(Path("a.txt"), Path("b.txt")).ok());
  EXPECT_TRUE(CheckNotSameFile(Path("a.txt"), Path("new.txt")).ok());

  EXPECT_EQ(PrintableText(std::string("ok \x1b[2J\x00\xff", 9)), "ok \\x1b[2J\\x00\\xff");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shl
