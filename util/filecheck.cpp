#include "util/filecheck.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace shl {

namespace {

const char* KindOf(mode_t mode) {
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

}  // namespace

std::string WhyNotRegularFile(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return std::string("cannot open: ") + std::strerror(errno);
  if (S_ISDIR(st.st_mode)) return "is a directory";
  if (!S_ISREG(st.st_mode)) return std::string("not a regular file (") + KindOf(st.st_mode) + ")";
  return {};
}

Status CheckRegularFile(const std::string& path) {
  const std::string why = WhyNotRegularFile(path);
  if (!why.empty()) return Error{path + ": " + why};
  return {};
}

Status CheckNotSameFile(const std::string& input, const std::string& output) {
  struct stat in, out;
  if (::stat(input.c_str(), &in) != 0 || ::stat(output.c_str(), &out) != 0) return {};
  if (in.st_dev == out.st_dev && in.st_ino == out.st_ino)
    return Error{output + ": input and output are the same file"};
  return {};
}

std::string PrintableText(std::string_view bytes) {
  std::string s;
  s.reserve(bytes.size());
  for (const char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 32 && u < 127) {
      s += c;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      s += buf;
    }
  }
  return s;
}

}  // namespace shl
