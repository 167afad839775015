#include "tools/shpass/run.h"

#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "util/atomicfile.h"

namespace shl::shpass {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Identity(const std::string& name) { return name; }

// The passes named and every pass they read, transitively.
Expected<std::set<std::string>> Selected(const PassFile& f, const std::vector<std::string>& names) {
  std::set<std::string> chosen;
  std::vector<std::string> todo = names;
  if (names.empty())
    for (const Pass& p : f.passes) todo.push_back(p.name);
  while (!todo.empty()) {
    const std::string name = todo.back();
    todo.pop_back();
    const Pass* p = f.Find(name);
    if (!p) return MakeError(f.path + ": no pass named '" + name + "'");
    if (chosen.insert(name).second) todo.insert(todo.end(), p->inputs.begin(), p->inputs.end());
  }
  return chosen;
}

std::string Relative(const std::string& path) {
  std::error_code ec;
  const fs::path rel = fs::relative(path, fs::current_path(ec), ec);
  return ec || rel.empty() || rel.string().rfind("../../", 0) == 0 ? path : rel.string();
}

// What a job's program cost (thesis tables 6.1 and 6.3 report these).
struct Cost {
  double seconds = 0, cpuSeconds = 0;
  long peakKb = 0;
};

// Runs argv, waits; the exit code, or 128 + signal, and what it cost.
int Spawn(const std::vector<std::string>& argv, Cost* cost) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    // The job dies with shpass: a SIGTERM to shpass alone (kill PID, not
    // the process group as Ctrl-C or timeout) removed the job's temporaries
    // and left the renderer running, its CPU spent on files nobody keeps.
    // An ignored or blocked SIGTERM (nohup, a parent's mask) would survive
    // the exec and keep the job alive.
    std::signal(SIGTERM, SIG_DFL);
    sigset_t term;
    sigemptyset(&term);
    sigaddset(&term, SIGTERM);
    sigprocmask(SIG_UNBLOCK, &term, nullptr);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(128 + SIGTERM);  // shpass died before prctl
    execvp(args[0], args.data());
    std::fprintf(stderr, "shpass: cannot run %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  int status = 0;
  struct rusage usage {};
  while (wait4(pid, &status, 0, &usage) < 0)
    if (errno != EINTR) return -1;
  cost->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  cost->cpuSeconds = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                     1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  cost->peakKb = usage.ru_maxrss;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

Status WriteFile(const std::string& path, const std::string& text) {
  AtomicFile out;
  if (Status s = out.Open(path); !s) return s;
  if (Status s = out.Write(text.data(), text.size()); !s) return s;
  return out.Commit();
}

// The staging suffix: the last extension, which tells writers the format.
std::string Suffix(const std::string& path) { return fs::path(path).extension().string(); }

Status RunJob(const PassFile& f, const Job& job, const RunOptions& o) {
  const std::string what = f.path + ": " + job.Label();
  std::error_code ec;
  fs::create_directories(f.outputDir, ec);
  if (ec || access(f.outputDir.c_str(), W_OK) != 0)
    return MakeError(f.path + ": output folder " + f.outputDir + " cannot be written" + (ec ? ": " + ec.message() : ""));
  const std::string recipe = job.recipe(Identity);
  if (Slurp(job.recipePath) != recipe)
    if (Status s = WriteFile(job.recipePath, recipe); !s) return MakeError(what + ": " + s.message());

  std::vector<std::unique_ptr<AtomicFile>> outputs;
  std::map<std::string, std::string> staged;
  for (const std::string& out : job.outputs) {
    outputs.push_back(std::make_unique<AtomicFile>());
    if (Status s = outputs.back()->OpenStaged(out, Suffix(out)); !s) return MakeError(what + ": " + s.message());
    staged[out] = outputs.back()->StagingPath();
  }
  const std::string text = job.recipe([&](const std::string& name) {
    auto it = staged.find(name);
    return it == staged.end() ? name : it->second;
  });

  std::vector<std::string> argv;
  AtomicFile rib;  // the RIB run, with the temporary output names; never kept
  std::string program;
  if (job.runner == Job::Runner::Render) {
    program = o.shrender;
    if (Status s = rib.Open(job.recipePath); !s) return MakeError(what + ": " + s.message());
    if (Status s = rib.Write(text.data(), text.size()); !s) return MakeError(what + ": " + s.message());
    std::fflush(rib.Stream());
    argv = {program, "-q"};
    if (o.threads > 0) argv.insert(argv.end(), {"--threads", std::to_string(o.threads)});
    argv.push_back(rib.TempPath());
  } else {
    program = o.brickmake;
    argv = {program, "-q", "--progress", "0"};
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) argv.push_back(line);
  }
  Cost cost;
  const int code = Spawn(argv, &cost);
  if (code != 0)
    return MakeError(what + ": " + fs::path(program).filename().string() +
                     (code == 127 || code < 0 ? " could not be run" : " failed (exit " + std::to_string(code) + ")") +
                     "; nothing of it was kept, later passes not started");
  for (size_t i = 0; i < outputs.size(); ++i) {
    if (!fs::is_regular_file(staged[job.outputs[i]], ec))
      return MakeError(what + ": " + fs::path(program).filename().string() + " wrote no " + Relative(job.outputs[i]));
    if (Status s = outputs[i]->Commit(); !s) return MakeError(what + ": " + s.message());
  }
  if (!o.quiet)
    std::printf("shpass: %s: done in %.2f s (%.2f s CPU), peak memory %.1f MB\n", job.Label().c_str(), cost.seconds,
                cost.cpuSeconds, double(cost.peakKb) / 1024);
  return {};
}

}  // namespace

Expected<std::vector<Decision>> Plan(const PassFile& f, const std::vector<Job>& jobs, const RunOptions& o) {
  Expected<std::set<std::string>> chosen = Selected(f, o.passes);
  if (!chosen) return chosen.status();
  for (const auto* names : {&o.reuse, &o.force})
    for (const std::string& n : *names)
      if (!f.Find(n)) return MakeError(f.path + ": no pass named '" + n + "'");
  std::set<std::string> remade;  // outputs of jobs that run
  std::vector<Decision> plan;
  for (const Job& job : jobs) {
    Decision d;
    std::error_code ec;
    const std::string* missing = nullptr;
    for (const std::string& out : job.outputs)
      if (!fs::exists(out, ec)) missing = &out;
    if (!chosen->count(job.pass)) {
      d.why = "not asked for";
    } else if (o.reuse.count(job.pass)) {
      if (missing) return MakeError(f.path + ": --reuse " + job.pass + ": " + Relative(*missing) + " does not exist");
      d.why = "reused (--reuse)";
    } else if (o.force.count(job.pass)) {
      d = {true, "forced (--force)"};
    } else if (missing) {
      d = {true, Relative(*missing) + " is missing"};
    } else if (Slurp(job.recipePath) != job.recipe(Identity)) {
      d = {true, fs::exists(job.recipePath, ec) ? "its parameters changed (" + Relative(job.recipePath) + ")"
                                                : Relative(job.recipePath) + " is missing"};
    } else {
      fs::file_time_type oldest = fs::file_time_type::max();
      for (const std::string& out : job.outputs) oldest = std::min(oldest, fs::last_write_time(out, ec));
      std::vector<std::string> inputs = job.inputs;
      inputs.push_back(job.recipePath);
      for (const std::string& in : inputs) {
        if (remade.count(in)) {
          d = {true, Relative(in) + " is remade"};
          break;
        }
        if (!fs::exists(in, ec)) {
          d = {true, Relative(in) + " is missing"};
          break;
        }
        if (fs::last_write_time(in, ec) > oldest) {
          d = {true, Relative(in) + " is newer than " + Relative(job.outputs[0])};
          break;
        }
      }
      if (!d.run) d.why = "up to date";
    }
    if (d.run) remade.insert(job.outputs.begin(), job.outputs.end());
    plan.push_back(d);
  }
  return plan;
}

Status Run(const PassFile& f, const std::vector<Job>& jobs, const RunOptions& o, int* ran) {
  Expected<std::vector<Decision>> plan = Plan(f, jobs, o);
  if (!plan) return plan.status();
  *ran = 0;
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (!(*plan)[i].run) continue;
    if (!o.quiet) std::printf("shpass: %s: %s\n", jobs[i].Label().c_str(), (*plan)[i].why.c_str());
    std::fflush(stdout);
    if (Status s = RunJob(f, jobs[i], o); !s) return s;
    ++*ran;
  }
  return {};
}

}  // namespace shl::shpass
