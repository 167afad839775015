// shsl: compiles RenderMan Shading Language source to .slx for the grid VM.
//
// Several files compile in one call, as with PRMan's `shader` and Aqsis'
// `aqsl`: each file is compiled on its own, a file that fails does not stop
// the others, and the exit code is 1 if any failed.
#include <cstdio>
#include <filesystem>

#include "renderer/sl/compiler.h"
#include "tools/common/toolmain.h"
#include "util/filecheck.h"

namespace {

struct ShslOptions {
  shl::sl::CompileOptions compile;
  std::string output;  // -o: only with a single input
  bool warningsAsErrors = false;
  bool quiet = false;
};

// Prints the diagnostics the compiler kept, with the source line and a caret,
// then one line counting those it left out past its error limit.
void PrintDiagnostics(const shl::sl::CompileOutput& out) {
  for (const shl::Diagnostic& d : out.diagnostics) std::fprintf(stderr, "%s\n", out.files.Format(d).c_str());
  const std::string dropped = out.diagnostics.DroppedSummary();
  if (!dropped.empty()) std::fprintf(stderr, "%s\n", dropped.c_str());
}

// Compiles one source file and writes each shader it defines to
// <shader name>.slx (or to -o); throws ToolError if the file fails.
void CompileOne(const std::string& input, const ShslOptions& opt) {
  shl::sl::CompileOutput out = shl::sl::CompileFile(input, opt.compile);
  PrintDiagnostics(out);
  const int errors = out.diagnostics.errors(), warnings = out.diagnostics.warnings();
  if (errors || (opt.warningsAsErrors && warnings)) {
    throw shl::ToolError(input + ": " + std::to_string(errors) + " error(s), " + std::to_string(warnings) +
                         " warning(s); nothing written");
  }
  if (!opt.output.empty() && out.shaders.size() > 1)
    throw shl::ToolError(input + " defines " + std::to_string(out.shaders.size()) +
                         " shaders; -o needs exactly one");
  for (const shl::sl::Program& p : out.shaders) {
    std::string path = opt.output.empty() ? p.name + ".slx" : opt.output;
    shl::Require(shl::CheckNotSameFile(input, path));
    shl::Require(shl::sl::SaveSlx(p, path));
    if (!opt.quiet)
      std::printf("%s: %s shader '%s' -> %s (%zu instructions)\n", input.c_str(), p.shaderType.c_str(),
                  p.name.c_str(), path.c_str(), p.code.size());
  }
}

}  // namespace

int main(int argc, char** argv) {
  shl::Tool tool("shsl", "Compile RenderMan Shading Language shaders (.sl) to .slx");
  ShslOptions opt;
  std::vector<std::string> inputs, defines;
  tool.app().add_option("files", inputs, "shader sources (.sl); each is compiled on its own")->required();
  tool.app().add_option("-o,--output", opt.output,
                        "output file, for a single input (default: <shader name>.slx in the current directory)");
  tool.app().add_option("-I,--include", opt.compile.includeDirs, "directory searched by #include")->take_all();
  tool.app().add_option("-D,--define", defines, "preprocessor macro: name or name=value")->take_all();
  tool.app().add_option("-P,--plugin-path", opt.compile.pluginPath,
                        "directory searched for `plugin` shadeops (after the source's directory; then -I)")
      ->take_all();
  tool.app().add_flag("--Werror", opt.warningsAsErrors, "treat warnings as errors");
  return tool.Run(argc, argv, [&] {
    if (!opt.output.empty() && inputs.size() > 1)
      throw CLI::ValidationError("-o", "needs a single input file, not " + std::to_string(inputs.size()));
    opt.quiet = tool.quiet();
    for (const std::string& d : defines) {
      size_t eq = d.find('=');
      opt.compile.defines.emplace_back(d.substr(0, eq), eq == std::string::npos ? "1" : d.substr(eq + 1));
    }
    int failed = 0;
    for (const std::string& input : inputs) {
      try {
        CompileOne(input, opt);
      } catch (const shl::ToolError& e) {
        std::fprintf(stderr, "%s: %s\n", tool.name().c_str(), e.what());
        ++failed;
      }
    }
    if (failed && inputs.size() > 1)
      std::fprintf(stderr, "%s: %d of %zu files failed\n", tool.name().c_str(), failed, inputs.size());
    return failed ? 1 : 0;
  });
}
