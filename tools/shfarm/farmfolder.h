// A farm folder: the job arrays shfarm submits to Slurm, their tasks, and the
// merge job after them, kept in one folder every node sees (docs/farm.md).
//
//   DIR/stages        the arrays ("stages"), in order: NAME afterok|aftercorr [AFTER...]
//   DIR/S/array.sh    stage S's array script (S is "." for a lone array:
//                     the folder itself, else a subfolder of DIR)
//   DIR/S/tasks/I.cmd what task I runs; I.done once it succeeded (seconds,
//                     attempts, host), never before
//   DIR/S/jobs        the job ids of every submission of S
//   DIR/merge.sh      the merge job: refuses unless every task of every
//                     stage is done, then merges and touches DIR/merge.done
//
// A stage's array runs after the arrays of the stages it names (afterok, or
// task by task: aftercorr), the merge after all of them (afterok). A failing task is retried inside its array
// task; a task Slurm ends (scancel, a lost node) fails its array, Slurm
// cancels what depends on it, and Resume submits only the missing tasks.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace shl::farm {

struct SbatchOptions {
  std::string partition, account, time, mem;
  int cpusPerTask = 1;
  std::vector<std::string> extra;  // --sbatch, verbatim
};

// The sbatch pass-through options of every submitting subcommand.
void AddSbatchOptions(CLI::App& app, SbatchOptions& s);

// " --threads N" for a task's tool: the CPUs Slurm gives each task.
std::string ThreadsArg(const SbatchOptions& s);

// One job array.
struct Stage {
  std::string name = ".";           // "." or a subfolder name of the farm folder
  std::vector<std::string> after;   // stages whose arrays must succeed first
  // Task i waits only for task i of the stages it names (aftercorr: a
  // pipeline's frame f runs once frame f of the passes it reads is done),
  // rather than for their whole arrays (afterok).
  bool perTask = false;
  std::vector<std::string> tasks;   // each task's shell command
  std::vector<std::string> labels;  // each task's name in status ("" or missing: "task I")
  std::vector<bool> upToDate;       // tasks with nothing to do: marked done, never submitted
};

struct FarmJob {
  std::string dir, workDir;  // the farm folder; the folder tasks run in
  SbatchOptions sbatch;
  int retries = 2;
  std::vector<Stage> stages;  // dependency order
  std::string mergeCommand;   // after every task succeeded
  std::string plan;           // lines for DIR/plan (strip bounds, ...)
};

// Writes the folder and submits every stage and the merge (or, dry, prints
// the scripts and commands); refuses a folder that was submitted before.
void Prepare(const FarmJob& job, bool dryRun, int resubmits);

// Prints every task's state; 0 once merged, else 1.
int ShowStatus(const std::string& dir, bool print);

// Submits the missing tasks of every stage (each stage after the stages it
// names that still have missing tasks) and a new merge.
int Resume(const std::string& dir);

// Polls until merged, resubmitting after a failed round (the planned
// number of times); timeoutSeconds 0: no limit.
int Wait(const std::string& dir, double timeoutSeconds);

// Stage folder sizes and results, for the render's cost measurements.
int TaskCount(const std::string& stageDir);
std::map<std::string, std::string> DoneFields(const std::string& doneFile);

}  // namespace shl::farm
