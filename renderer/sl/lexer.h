// Tokens and the preprocessor of the shading-language front end.
//
// The preprocessor works on tokens, not text: every source file is lexed once,
// directives (#include, #define, #undef, #ifdef, #ifndef, #if, #elif, #else,
// #endif; #pragma and #line are ignored) are interpreted, and macros are
// expanded as tokens arrive. Tokens keep the file:line:col of their spelling,
// or of the macro use for expanded tokens, so diagnostics point at the source
// the user wrote.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "renderer/sl/diagnostics.h"
#include "util/error.h"

namespace shl::sl {

enum class Tok { End, Ident, Number, String, Punct };

struct Token {
  Tok kind = Tok::End;
  std::string text;   // identifier, punctuator, or the string's value
  double number = 0;  // for Tok::Number
  SourceLocation loc;
  bool lineStart = false;  // first token on its line (directives)
};

// Source files read so far, so diagnostics can show the offending line.
class SourceFiles {
 public:
  // Registers text under a name; returns the stored text.
  const std::string& Add(const std::string& name, std::string text);
  // The 1-based line of a registered file ("" if unknown).
  std::string Line(const std::string& name, int line) const;
  // "file:line:col: error: message" plus the source line and a caret under the column.
  std::string Format(const Diagnostic& d) const;

 private:
  std::map<std::string, std::string> files_;
};

struct PreprocessOptions {
  std::vector<std::string> includeDirs;
  std::vector<std::pair<std::string, std::string>> defines;  // name, value
  // Limits that keep hostile input bounded.
  int maxIncludeDepth = 32;
  size_t maxTokens = 4'000'000;
};

// Lexes one buffer into tokens (no preprocessing). Errors go to diags.
std::vector<Token> Lex(const std::string& file, const std::string& text,
                       Diagnostics& diags);

// Preprocesses the file `name` whose text is `text`; #include'd files are
// read from disk relative to the including file, then from includeDirs.
// Returns the token stream ending with Tok::End. Errors go to diags.
std::vector<Token> Preprocess(const std::string& name, const std::string& text,
                              const PreprocessOptions& options, SourceFiles& files,
                              Diagnostics& diags);

}  // namespace shl::sl
