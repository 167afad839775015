// Internal to ptc/: byte sources for the reader (plain file, memory, and a
// gzip inflater over either) and the header serialiser shared by the writer.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "ptc/ptcfile.h"
#include "util/atomicfile.h"

namespace shl::ptcdetail {

// A sequential source of bytes. Read returns the number of bytes delivered
// (short only at the end or on an error; error() then tells which).
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual size_t Read(uint8_t* dst, size_t n) = 0;
  // Empty when fine; otherwise a message without file name ("corrupt gzip data ...").
  const std::string& error() const { return error_; }

 protected:
  std::string error_;
};

std::unique_ptr<ByteSource> FileSource(FILE* file);  // takes ownership of file
std::unique_ptr<ByteSource> MemorySource(const void* data, size_t size);
// Decompresses gzip (one or more concatenated members) read from raw.
std::unique_ptr<ByteSource> GzipSource(std::unique_ptr<ByteSource> raw);

// Deflates a byte stream (gzip wrapper) into an AtomicFile.
class GzipSink {
 public:
  GzipSink();
  ~GzipSink();
  Status Begin(AtomicFile* out, int level);
  // finish = true flushes the rest and writes the gzip trailer.
  Status Write(const void* data, size_t n, bool finish);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Header bytes of the given version (count, bbox, maxRadius as in header).
std::vector<uint8_t> SerializeHeader(const PtcHeader& header, int version);

}  // namespace shl::ptcdetail
