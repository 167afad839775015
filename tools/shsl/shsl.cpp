// shsl: compiles RenderMan Shading Language source to .slx for the grid VM.
#include <cstdio>
#include <filesystem>

#include "renderer/sl/compiler.h"
#include "tools/common/toolmain.h"
#include "util/filecheck.h"

int main(int argc, char** argv) {
  shl::Tool tool("shsl", "Compile RenderMan Shading Language shaders (.sl) to .slx");
  std::string input, output;
  std::vector<std::string> includes, defines, pluginPath;
  bool warningsAsErrors = false;
  tool.app().add_option("file", input, "shader source (.sl)")->required();
  tool.app().add_option("-o,--output", output,
                        "output file (default: <shader name>.slx in the current directory)");
  tool.app().add_option("-I,--include", includes, "directory searched by #include")->take_all();
  tool.app().add_option("-D,--define", defines, "preprocessor macro: name or name=value")->take_all();
  tool.app().add_option("-P,--plugin-path", pluginPath,
                        "directory searched for `plugin` shadeops (after the source's directory; then -I)")
      ->take_all();
  tool.app().add_flag("--Werror", warningsAsErrors, "treat warnings as errors");
  return tool.Run(argc, argv, [&] {
    shl::sl::CompileOptions opt;
    opt.includeDirs = includes;
    opt.pluginPath = pluginPath;
    for (const std::string& d : defines) {
      size_t eq = d.find('=');
      opt.defines.emplace_back(d.substr(0, eq), eq == std::string::npos ? "1" : d.substr(eq + 1));
    }
    shl::sl::CompileOutput out = shl::sl::CompileFile(input, opt);
    int errors = 0, warnings = 0;
    for (const shl::Diagnostic& d : out.diagnostics) {
      std::fprintf(stderr, "%s\n", out.files.Format(d).c_str());
      if (d.severity >= shl::Severity::Error) ++errors;
      else if (d.severity == shl::Severity::Warning) ++warnings;
    }
    if (errors || (warningsAsErrors && warnings)) {
      throw shl::ToolError(input + ": " + std::to_string(errors) + " error(s), " + std::to_string(warnings) +
                           " warning(s); nothing written");
    }
    if (!output.empty() && out.shaders.size() > 1)
      throw shl::ToolError(input + " defines " + std::to_string(out.shaders.size()) +
                           " shaders; -o needs exactly one");
    for (const shl::sl::Program& p : out.shaders) {
      std::string path = output.empty() ? p.name + ".slx" : output;
      shl::Require(shl::CheckNotSameFile(input, path));
      shl::Require(shl::sl::SaveSlx(p, path));
      if (!tool.quiet())
        std::printf("%s: %s shader '%s' -> %s (%zu instructions)\n", input.c_str(), p.shaderType.c_str(),
                    p.name.c_str(), path.c_str(), p.code.size());
    }
    return 0;
  });
}
