// Where the RIB lexer gets its bytes: a file, standard input or a buffer,
// read in chunks through util/bytesource.h and inflated on the fly if it is
// gzip (detected by content), so input of any size is lexed in a window of
// constant size rather than read (and inflated) whole.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "util/bytesource.h"
#include "util/error.h"

namespace shl::ri {

inline bool IsGzip(std::string_view b) {
  return b.size() >= 2 && (unsigned char)b[0] == 0x1f && (unsigned char)b[1] == 0x8b;
}

// Opens path for reading ("-" is standard input); gzip is inflated as read.
// Anything readable but a directory may be given: regular files, pipes,
// /dev/stdin. Fails with "path: reason".
Expected<std::unique_ptr<ByteSource>> OpenRibSource(const std::string& path);
// The bytes of a buffer that outlives the source (not copied), inflated if
// they are gzip.
std::unique_ptr<ByteSource> BufferSource(std::string_view bytes);

// Everything a source delivers, failing with "name: reason" past maxBytes.
Expected<std::string> ReadAll(ByteSource& source, const std::string& name, size_t maxBytes);

}  // namespace shl::ri
