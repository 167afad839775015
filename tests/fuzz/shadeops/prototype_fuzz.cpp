// Fuzzes the shadeop prototype parser (plugin tables are foreign input):
// every input either parses or yields an error, and a parsed prototype
// re-parses from its canonical spelling to the same thing.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "shadeops/host/prototype.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 4096) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (auto iface : {shl::shadeop::Interface::Classic, shl::shadeop::Interface::Iterator}) {
    auto p = shl::shadeop::ParsePrototype(text, iface);
    if (!p) {
      if (p.message().empty()) std::abort();
      continue;
    }
    const std::string canonical = p->ToString();
    auto again = shl::shadeop::ParsePrototype(canonical, shl::shadeop::Interface::Iterator);
    if (!again || again->ToString() != canonical) std::abort();
  }
  return 0;
}
