// Procedural primitives (RISpec 3.2 section 5.7), expanded at the request
// inside an attribute block: DelayedReadArchive reads the archive into the
// front end that delivers the request (so Declare'd names and the archive
// search path apply), RunProgram runs the program and reads the RIB it
// writes, DynamicLoad is one warning (no DSO procedurals).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <string>

#include "renderer/reyes/renderer.h"
#include "renderer/ri/frontend.h"

namespace shl::reyes {
namespace {

constexpr int kMaxExpansionDepth = 32;
// What one RunProgram answer may be: bounded like any input.
constexpr size_t kMaxProgramOutput = size_t(1) << 31;

// Writes all of text to fd (false on a closed pipe).
bool WriteAll(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += size_t(n);
  }
  return true;
}

// Runs `program` through /bin/sh in `dir` with the RunProgram protocol:
// it reads "detail data\n" on its standard input and answers with RIB on
// its standard output, ended by a \377 byte (or by closing it). One request
// per run: its input is closed after the line. Returns the RIB, or an
// error naming what went wrong.
Expected<std::string> RunProgramOnce(const std::string& program, const std::string& dir, const std::string& request) {
  int toChild[2], fromChild[2];
  if (::pipe(toChild) != 0) return MakeError("cannot create a pipe");
  if (::pipe(fromChild) != 0) {
    ::close(toChild[0]), ::close(toChild[1]);
    return MakeError("cannot create a pipe");
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    for (int fd : {toChild[0], toChild[1], fromChild[0], fromChild[1]}) ::close(fd);
    return MakeError("cannot start a process");
  }
  if (pid == 0) {
    ::dup2(toChild[0], 0);
    ::dup2(fromChild[1], 1);
    for (int fd : {toChild[0], toChild[1], fromChild[0], fromChild[1]}) ::close(fd);
    if (!dir.empty() && ::chdir(dir.c_str()) != 0) ::_exit(127);
    ::execl("/bin/sh", "sh", "-c", program.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(toChild[0]);
  ::close(fromChild[1]);
  // A program that exits without reading must not kill the renderer.
  struct sigaction ignore = {}, previous = {};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGPIPE, &ignore, &previous);
  WriteAll(toChild[1], request);
  ::close(toChild[1]);
  ::sigaction(SIGPIPE, &previous, nullptr);
  std::string out;
  bool ended = false, tooLong = false;
  char buf[65536];
  while (!ended) {
    ssize_t n = ::read(fromChild[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    for (ssize_t k = 0; k < n; ++k)
      if (buf[k] == '\377') {
        n = k;
        ended = true;
        break;
      }
    out.append(buf, size_t(n));
    if (out.size() > kMaxProgramOutput) {
      tooLong = true;
      break;
    }
  }
  ::close(fromChild[0]);
  if (tooLong) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (tooLong) return MakeError("wrote more than " + std::to_string(kMaxProgramOutput) + " bytes");
  if (!ended && !(WIFEXITED(status) && WEXITSTATUS(status) == 0))
    return MakeError(WIFEXITED(status) && WEXITSTATUS(status) == 127 ? std::string("could not be run")
                     : WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                         : std::string("was killed by a signal"));
  return out;
}

std::string NumberText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

void Renderer::Procedural(std::string_view subdivFunc, ri::Strings args, const ri::Bound& bound) {
  const std::string func(subdivFunc);
  const std::string what = "Procedural \"" + func + "\"";
  if (config_.sandboxed) return Warn(what + ": not expanded in a sandboxed renderer, skipped");
  if (func == "DynamicLoad")
    return Warn(what + ": DSO procedurals are not supported, \"" + (args.empty() ? "" : std::string(args[0])) +
                "\" skipped");
  if (func != "DelayedReadArchive" && func != "RunProgram") return Warn(what + ": unknown procedural, skipped");
  if (args.empty() || (func == "RunProgram" && args.size() < 2))
    return Warn(what + ": needs " + (func == "RunProgram" ? "a program and its data" : "an archive name"));
  ri::Frontend* fe = Source();
  if (!fe) return Warn(what + ": no RIB front end to read into, skipped");
  if (expansionDepth_ >= kMaxExpansionDepth)
    return Warn(what + ": procedurals nested deeper than " + std::to_string(kMaxExpansionDepth) + ", skipped");
  const SourceLocation call = Where();
  std::string rib;
  std::string path;
  if (func == "DelayedReadArchive") {
    path = fe->ResolveArchive(args[0], call.file);
    if (path.empty()) return Warn(what + ": archive \"" + std::string(args[0]) + "\" not found, skipped");
  } else {
    const std::string request = NumberText(RasterArea(bound)) + " " + std::string(args[1]) + "\n";
    auto out = RunProgramOnce(std::string(args[0]), config_.ribDir, request);
    if (!out) return Warn(what + ": \"" + std::string(args[0]) + "\" " + out.message() + ", skipped");
    rib = std::move(*out);
  }
  // The procedural's requests see the attributes of the call and leave them unchanged.
  ++expansionDepth_;
  AttributeBegin();
  if (func == "DelayedReadArchive") fe->ParseFile(path, call);
  else fe->ParseBuffer(rib, call.ToString() + ": RunProgram \"" + std::string(args[0]) + "\"");
  AttributeEnd();
  --expansionDepth_;
}

}  // namespace shl::reyes
