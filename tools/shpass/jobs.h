// The jobs of a pass file: one renderer or brickmake run each, per pass,
// light and frame, with the files it reads and writes. A job's recipe (its
// RIB, or brickmake's command line) is text that changes exactly when the
// job's parameters change, so a job is out of date, like a make rule, when an
// output is missing or older than the recipe or any file the job reads.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tools/shpass/passfile.h"

namespace shl::shpass {

// Maps an output's final name to the name the run writes (a temporary
// beside it); the identity for a recipe or an inspected RIB.
using OutputNames = std::function<std::string(const std::string& finalName)>;

struct Job {
  enum class Runner { Render, BrickMake };
  std::string pass;   // the pass it belongs to
  std::string light;  // "" unless it is one light's job
  int frame = 1;
  std::string step;   // "" or what part of the pass it is ("depth", "area")
  Runner runner = Runner::Render;
  std::vector<std::string> inputs;   // files it reads (archives, other jobs' outputs)
  std::vector<std::string> outputs;  // files it writes, final names
  std::string recipePath;            // where its recipe is kept (an input too)
  // The RIB (Runner::Render) or the command line's arguments after the
  // program, one per line (Runner::BrickMake), with outputs named by names.
  std::function<std::string(const OutputNames& names)> recipe;

  // "RenderSH frame 1", "ShadowMap key depth frame 1"
  std::string Label() const;
};

// Every job of the file (they refer to file, which must outlive them)'s passes for frames first..last, in an order that
// runs each job after those whose outputs it reads.
std::vector<Job> MakeJobs(const PassFile& file, int first, int last);

}  // namespace shl::shpass
