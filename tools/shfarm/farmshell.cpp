#include "tools/shfarm/farmshell.h"

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "tools/common/toolmain.h"

namespace shl::farm {

namespace fs = std::filesystem;

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string Absolute(const std::string& p) { return fs::absolute(fs::path(p)).lexically_normal().string(); }

void WriteText(const std::string& p, const std::string& text, bool executable) {
  const fs::path tmp = p + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw ToolError(p + ": cannot write");
  }
  if (executable)
    fs::permissions(tmp, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                             fs::perms::others_read | fs::perms::others_exec);
  fs::rename(tmp, p);
}

std::string Capture(const std::string& command, int* code) {
  std::string out;
  FILE* f = popen(command.c_str(), "r");
  if (!f) throw ToolError("cannot run: " + command);
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  const int status = pclose(f);
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return out;
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

std::string OwnDir() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : self.parent_path().string();
}

std::string ToolPath(const std::string& dir, const std::string& name) {
  std::error_code ec;
  const fs::path installed = fs::path(dir) / name, built = fs::path(dir).parent_path() / name / name;
  if (!fs::exists(installed, ec) && fs::exists(built, ec)) return built.string();
  return installed.string();
}

}  // namespace shl::farm
