#include "renderer/ri/source.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace shl::ri {

Expected<std::unique_ptr<ByteSource>> OpenRibSource(const std::string& path) {
  FILE* f = stdin;
  bool owned = false;
  if (path != "-") {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) return MakeError(path + ": is a directory, not a RIB file");
    f = std::fopen(path.c_str(), "rb");
    if (!f) return MakeError(path + ": " + (errno == ENOENT ? std::string("no such file") : std::strerror(errno)));
    owned = true;
  }
  // A pipe cannot seek back, and ungetc promises one byte: gzip is told by
  // its first byte, 0x1f, which no ASCII or binary RIB starts with.
  int first = std::getc(f);
  if (first != EOF) std::ungetc(first, f);
  auto file = FileSource(f, owned);
  if (first == 0x1f) return GzipSource(std::move(file));
  return file;
}

std::unique_ptr<ByteSource> BufferSource(std::string_view bytes) {
  auto memory = MemorySource(bytes.data(), bytes.size());
  if (IsGzip(bytes)) return GzipSource(std::move(memory));
  return memory;
}

Expected<std::string> ReadAll(ByteSource& source, const std::string& name, size_t maxBytes) {
  std::string all;
  for (;;) {
    // Grows by doubling, but never past one byte beyond the cap (enough to
    // tell that the input exceeds it).
    const size_t at = all.size();
    const size_t room = maxBytes - std::min(at, maxBytes);
    const size_t want = std::min(std::max<size_t>(at, 1 << 20), room == SIZE_MAX ? room : room + 1);
    all.resize(at + want);
    size_t got = source.Read(all.data() + at, want);
    all.resize(at + got);
    if (all.size() > maxBytes) return MakeError(name + ": input exceeds " + std::to_string(maxBytes) + " bytes");
    if (got < want) break;
  }
  if (!source.error().empty()) return MakeError(name + ": " + source.error());
  return all;
}

}  // namespace shl::ri
