// Internal to ptc/: the gzip sink of the writer and the header serialiser
// shared by the writer.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "ptc/ptcfile.h"
#include "util/atomicfile.h"
#include "util/bytesource.h"

namespace shl::ptcdetail {

// The byte sources of the reader live in util/ (the RIB lexer uses them too).
using ::shl::ByteSource;
using ::shl::FileSource;
using ::shl::GzipSource;
using ::shl::MemorySource;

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
