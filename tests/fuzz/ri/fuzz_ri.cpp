// Fuzz target for the RIB lexer, parser and frontend: any bytes (ASCII,
// binary, gzip) must parse or fail cleanly, read in small chunks exactly as
// read whole, and what parses must write and re-parse. File access is
// disabled and the limits are small so no input can make the parser
// allocate or loop without bound.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "renderer/ri/parser.h"
#include "renderer/ri/writer.h"
#include "tests/fuzz/quiet.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static shl::fuzz::QuietErrorHandler quiet;
  shl::ScopedErrorHandler scope(&quiet);
  shl::ri::FrontendOptions o;
  o.allowFiles = false;
  o.maxFileBytes = 64 << 20;
  o.maxExpandedValues = 1000000;
  o.maxArchiveDepth = 16;
  o.maxBlockDepth = 1000;
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  std::string out;
  shl::ri::RibWriter writer(&out);
  shl::Status s = shl::ri::ParseRibString(bytes, writer, o, "fuzz.rib");
  (void)writer.Close();
  {
    // Read in chunks of 1..8 bytes (chosen by the input), the same bytes
    // must give the same output and the same first error.
    std::string chunked;
    shl::ri::RibWriter w(&chunked);
    shl::ri::Frontend fe(w, o);
    shl::ri::Lexer lexer(shl::ri::BufferSource(bytes), "fuzz.rib", o.maxFileBytes, 1 + (size ? data[size - 1] % 8 : 0));
    shl::ri::ParseRib(lexer, fe);
    fe.Finish();
    (void)w.Close();
    if (chunked != out || fe.Result().ok() != s.ok() || (!s.ok() && fe.Result().message() != s.message()))
      __builtin_trap();
  }
  if (s.ok()) {
    // Canonical output must parse again without errors.
    std::string again;
    shl::ri::RibWriter w2(&again);
    o.expandArchives = false;
    if (!shl::ri::ParseRibString(out, w2, o, "again.rib").ok()) __builtin_trap();
  }
  return 0;
}
