// The shell side of shfarm: quoting for the scripts it writes, running a
// command for its output (sbatch, squeue, shpass), files written whole.
#pragma once

#include <string>

namespace shl::farm {

// s quoted for a POSIX shell.
std::string Quote(const std::string& s);

// p absolute and normalised (every path in a script is absolute: the nodes
// run it from another folder).
std::string Absolute(const std::string& p);

// Writes text to p through a temporary beside it, so p is whole or absent.
void WriteText(const std::string& p, const std::string& text, bool executable = false);

// Runs a shell command, returns its standard output; its exit code in *code
// (128 when it did not exit normally).
std::string Capture(const std::string& command, int* code);

// s without trailing newlines and blanks.
std::string Trim(std::string s);

// The folder of this executable (shbake, shrender, ptcmerge, shpass beside it).
std::string OwnDir();

// Tool `name` of the tool folder: dir/name (an installation), else the build
// tree's dir/../name/name when dir is tools/shfarm of a build and that exists.
std::string ToolPath(const std::string& dir, const std::string& name);

}  // namespace shl::farm
