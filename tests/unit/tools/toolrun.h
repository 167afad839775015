// Running the real tool binaries from tests: a scratch folder per process,
// and one command run in it with stdout and stderr captured apart (neither
// a terminal, as in a log or a pipeline).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/scratch.h"

namespace shl::tooltest {

using test::ProcessScratchDir;

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Outcome {
  int code = -1;
  std::string out, err;
  int errLines() const { return int(std::count(err.begin(), err.end(), '\n')); }
};

// Runs `binary args` in dir, standard input from /dev/null.
inline Outcome RunIn(const std::string& dir, const std::string& binary, const std::string& args) {
  const std::string out = dir + "stdout.txt", err = dir + "stderr.txt";
  const std::string cmd = "cd " + dir + " && " + binary + " " + args + " >" + out + " 2>" + err + " </dev/null";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(out), Slurp(err)};
}

}  // namespace shl::tooltest
