// The shading-language compiler: preprocess, parse, check types, infer
// uniform/varying, fold constants and generate grid code (Program / .slx).
//
// User functions are inlined at each call (RSL has no recursion), which gives
// `extern` access to globals and to the variables of enclosing functions for
// free. Type checking and code generation happen in one walk over the AST;
// uniform/varying inference reruns that walk until no local variable or
// parameter without an explicit `uniform`/`varying` needs to become varying.
#pragma once

#include <string>
#include <vector>

#include "renderer/sl/lexer.h"
#include "renderer/sl/program.h"

namespace shl::sl {

struct CompileOptions {
  std::vector<std::string> includeDirs;
  std::vector<std::pair<std::string, std::string>> defines;
  int maxIncludeDepth = 32;  // 0 disables #include (used by the fuzz target)
  // `plugin "name";` directives are opened at compile time (as PRMan's
  // shader compiler does) so plugin calls take their overload, result type
  // and output arguments from the plugin's prototypes. Plugins are looked
  // for in the source file's directory, then pluginPath, then includeDirs
  // (the shadeop host's rules). A plugin that cannot be found gives a
  // warning and its calls take the result type from the context.
  std::vector<std::string> pluginPath;
  bool readPlugins = true;  // false: never open plugins (the fuzz target)
};

struct CompileOutput {
  std::vector<Program> shaders;          // one per shader definition in the file
  Diagnostics diagnostics;  // errors and warnings, in source order (the first few; the rest counted)
  SourceFiles files;        // for formatting diagnostics with a caret
  bool ok() const { return diagnostics.ok(); }
  // The first error as a one-line message ("file:line:col: message").
  std::string FirstError() const;
};

CompileOutput CompileString(const std::string& fileName, const std::string& text,
                            const CompileOptions& options = {});
CompileOutput CompileFile(const std::string& path, const CompileOptions& options = {});

// Compiles text that defines one shader (the first one is returned).
Expected<Program> CompileShader(const std::string& fileName, const std::string& text,
                                const CompileOptions& options = {});

}  // namespace shl::sl
