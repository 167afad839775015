// RIB parsing entry points. The parser reads ASCII, binary and gzipped RIB
// (detected by content), builds each request, and hands it to a Frontend
// that checks it and drives the target.
//
//   MyRenderer renderer;                       // : shl::ri::RiTarget
//   shl::Status s = shl::ri::ParseRibFile("scene.rib", renderer);
//   if (!s) ... s.message() is "scene.rib:12:3: Sphere: expected 4 numbers..."
#pragma once

#include <string>
#include <string_view>

#include "renderer/ri/frontend.h"
#include "renderer/ri/lexer.h"

namespace shl::ri {

// Reads a whole file ("-" = standard input), gunzipping it if it starts
// with the gzip magic. Fails on I/O errors, corrupt gzip data or more than
// maxBytes of (inflated) data. The parser itself streams instead (see
// source.h); this is for tools and benchmarks that want the bytes.
Expected<std::string> ReadRibBytes(const std::string& path, size_t maxBytes = size_t(1) << 34);

// Parses a whole file / buffer into target. Returns the first error (all
// errors are reported through the error handler according to
// options.policy); blocks left open at the end are errors.
Status ParseRibFile(const std::string& path, RiTarget& target, const FrontendOptions& options = {});
Status ParseRibString(std::string_view rib, RiTarget& target, const FrontendOptions& options = {},
                      const std::string& name = "<string>");

// Parses the tokens of lexer into frontend until the end or an abort.
void ParseRib(Lexer& lexer, Frontend& frontend);

}  // namespace shl::ri
