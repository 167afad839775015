// Running shrender from tests as a user would: a command in a scene
// directory, its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {

inline const std::string kShrender = SHL_BINARY_DIR "/tools/shrender/shrender";

struct RunResult {
  int code;
  std::string out, err;
};

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs shell command `args` in dir.
inline RunResult Exec(const std::string& dir, const std::string& args) {
  const std::string outFile = dir + "stdout.txt", errFile = dir + "stderr.txt";
  const int status = std::system(("cd '" + dir + "' && " + args + " >" + outFile + " 2>" + errFile).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(outFile), Slurp(errFile)};
}

inline std::string SceneDir(const std::string& name) {
  const std::string d = TestDir() + name + "/";
  std::filesystem::create_directories(d);
  return d;
}

// Scene directory `name` holding a copy of the files of tests/data/`data`
// (a test writes its images beside them, never into the source tree).
inline std::string SceneFromData(const std::string& name, const std::string& data) {
  const std::string dir = SceneDir(name);
  for (const auto& f : std::filesystem::directory_iterator(SHL_SOURCE_DIR "/tests/data/" + data))
    std::filesystem::copy_file(f.path(), dir + f.path().filename().string(),
                               std::filesystem::copy_options::overwrite_existing);
  return dir;
}

}  // namespace shl::reyes
