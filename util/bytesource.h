// Sequential sources of bytes for readers that stream their input instead
// of reading it whole: a FILE (file, pipe, standard input), memory, and a
// gzip inflater over either. Used by the .ptc reader and the RIB lexer.
#pragma once

#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>

namespace shl {

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  // Reads up to n bytes into dst. Fewer than n only at the end of the input
  // or on an error, which error() then describes.
  virtual size_t Read(void* dst, size_t n) = 0;
  // Empty when fine; otherwise a message without file name ("corrupt gzip data ...").
  const std::string& error() const { return error_; }

 protected:
  std::string error_;
};

// Reads file; closes it at the end if owned (not for stdin).
std::unique_ptr<ByteSource> FileSource(FILE* file, bool owned = true);
// Reads [data, data + size), which must outlive the source.
std::unique_ptr<ByteSource> MemorySource(const void* data, size_t size);
// Decompresses gzip (one or more concatenated members) read from raw.
std::unique_ptr<ByteSource> GzipSource(std::unique_ptr<ByteSource> raw);

}  // namespace shl
