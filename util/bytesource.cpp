#include "util/bytesource.h"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <vector>

namespace shl {

namespace {

class FileByteSource final : public ByteSource {
 public:
  FileByteSource(FILE* f, bool owned) : file_(f), owned_(owned) {}
  ~FileByteSource() override {
    if (file_ && owned_) std::fclose(file_);
  }
  size_t Read(void* dst, size_t n) override {
    size_t got = std::fread(dst, 1, n, file_);
    if (got < n && std::ferror(file_)) error_ = std::string("read error: ") + std::strerror(errno);
    return got;
  }

 private:
  FILE* file_;
  bool owned_;
};

class MemoryByteSource final : public ByteSource {
 public:
  MemoryByteSource(const void* data, size_t size)
      : data_(static_cast<const uint8_t*>(data)), size_(size) {}
  size_t Read(void* dst, size_t n) override {
    size_t got = std::min(n, size_ - pos_);
    if (got) std::memcpy(dst, data_ + pos_, got);
    pos_ += got;
    return got;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

class GzipByteSource final : public ByteSource {
 public:
  explicit GzipByteSource(std::unique_ptr<ByteSource> raw) : raw_(std::move(raw)), in_(1 << 16) {
    std::memset(&z_, 0, sizeof z_);
    // 16 + MAX_WBITS: gzip wrapper only (the caller saw the 1f 8b magic).
    if (inflateInit2(&z_, 16 + MAX_WBITS) != Z_OK) error_ = "cannot initialise zlib";
    else initialised_ = true;
  }
  ~GzipByteSource() override {
    if (initialised_) inflateEnd(&z_);
  }

  size_t Read(void* out, size_t n) override {
    auto* dst = static_cast<uint8_t*>(out);
    if (!initialised_ || !error_.empty()) return 0;
    size_t produced = 0;
    while (produced < n && !finished_) {
      if (z_.avail_in == 0) {
        size_t got = raw_->Read(in_.data(), in_.size());
        if (!raw_->error().empty()) {
          error_ = raw_->error();
          break;
        }
        if (got == 0) {
          if (!streamEnded_) error_ = "truncated gzip stream";
          finished_ = true;
          break;
        }
        z_.next_in = in_.data();
        z_.avail_in = unsigned(got);
      }
      if (streamEnded_) {
        // Another member may follow (concatenated members form one stream);
        // anything else after the gzip trailer is garbage.
        if (z_.next_in[0] != 0x1f) {
          error_ = "trailing bytes after the end of the gzip stream";
          break;
        }
        if (inflateReset(&z_) != Z_OK) {
          error_ = "cannot reset zlib";
          break;
        }
        streamEnded_ = false;
      }
      size_t chunk = std::min<size_t>(n - produced, 1u << 30);
      z_.next_out = dst + produced;
      z_.avail_out = unsigned(chunk);
      int rc = inflate(&z_, Z_NO_FLUSH);
      produced += chunk - z_.avail_out;
      if (rc == Z_STREAM_END) {
        streamEnded_ = true;
      } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
        error_ = std::string("corrupt gzip data (") + (z_.msg ? z_.msg : "zlib error") + ")";
        break;
      }
    }
    return produced;
  }

 private:
  std::unique_ptr<ByteSource> raw_;
  std::vector<uint8_t> in_;
  z_stream z_;
  bool initialised_ = false;
  bool streamEnded_ = false;
  bool finished_ = false;
};

}  // namespace

std::unique_ptr<ByteSource> FileSource(FILE* file, bool owned) {
  return std::make_unique<FileByteSource>(file, owned);
}
std::unique_ptr<ByteSource> MemorySource(const void* data, size_t size) {
  return std::make_unique<MemoryByteSource>(data, size);
}
std::unique_ptr<ByteSource> GzipSource(std::unique_ptr<ByteSource> raw) {
  return std::make_unique<GzipByteSource>(std::move(raw));
}

}  // namespace shl
