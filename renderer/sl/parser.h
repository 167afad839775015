// Recursive-descent parser for the RenderMan Shading Language (RISpec 3.2
// plus the PRMan-era additions: gather, plugin, arrays sized by uniform
// expressions, array initialisers, component access).
#pragma once

#include <string>
#include <vector>

#include "renderer/sl/ast.h"
#include "renderer/sl/lexer.h"

namespace shl::sl {

// Parses a preprocessed token stream (ending with Tok::End). Errors are
// added to diags; after an error the parser resynchronises at the next ';'
// or '}' so several errors can be reported (diags keeps the first few and
// counts the rest). Nesting is bounded so hostile input cannot exhaust the
// stack.
SourceFile Parse(const std::vector<Token>& tokens, Diagnostics& diags);

}  // namespace shl::sl
