// Deciding which jobs of a pass file are out of date (make's rule: an output
// missing or older than the recipe or an input, or an input that is remade
// in this run) and running them in order. Every output is written under a
// temporary name beside it and renamed when its job succeeded, so an
// interrupted or failed run leaves the finished jobs' files usable, no
// half-written file, and a rerun continues where it stopped.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "tools/shpass/jobs.h"

namespace shl::shpass {

struct RunOptions {
  std::vector<std::string> passes;  // only these and what they read (empty: all)
  std::set<std::string> reuse;      // never remake these passes' files
  std::set<std::string> force;      // remake these even when up to date
  std::string shrender, brickmake;  // the programs
  int threads = 0;                  // passed on (0: theirs)
  bool quiet = false;
};

struct Decision {
  bool run = false;
  std::string why;  // "up to date", "out/x.ptc is missing", ...
};

// What would happen to each job (same order as jobs); a --reuse of a pass
// whose files are missing, or an unknown pass name, is an error.
Expected<std::vector<Decision>> Plan(const PassFile& file, const std::vector<Job>& jobs, const RunOptions& options);

// Runs the jobs Plan chose; stops at the first that fails (one message
// naming the job, the pass file and the program's last error line).
// ran counts the jobs run.
Status Run(const PassFile& file, const std::vector<Job>& jobs, const RunOptions& options, int* ran);

}  // namespace shl::shpass
