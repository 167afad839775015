// Helpers shared by the ptc tests: a scratch directory and a little-endian
// byte builder for files constructed by hand from the documented layout.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/unit/scratch.h"

namespace shl::test {

inline std::string ScratchDir() {
  const std::string& d = ProcessScratchDir("shl_ptc_test");
  return d.substr(0, d.size() - 1);  // callers append "/name"
}
inline std::string Scratch(const std::string& name) { return ScratchDir() + "/" + name; }

struct Bytes {
  std::vector<uint8_t> b;
  Bytes& Raw(const void* p, size_t n) {
    auto* c = static_cast<const uint8_t*>(p);
    b.insert(b.end(), c, c + n);
    return *this;
  }
  Bytes& Str(const std::string& s) { return Raw(s.data(), s.size()); }
  Bytes& I32(int32_t v) { return Raw(&v, 4); }
  Bytes& U16(uint16_t v) { return Raw(&v, 2); }
  Bytes& F32(float v) { return Raw(&v, 4); }
  Bytes& F64(double v) { return Raw(&v, 8); }
  size_t size() const { return b.size(); }
};

inline void WriteFile(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}
inline std::vector<uint8_t> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace shl::test
