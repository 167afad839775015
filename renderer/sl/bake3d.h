// bake3d() and texture3d(): point-cloud baking and 3D texture lookups of the
// shading language, wired to ptc/ (.ptc files) and brickmap/ (.bkm files).
//
// bake3d appends points to a per-file buffer in the process-wide
// BakeRegistry; nothing is written until the renderer (or a test) calls
// BakeRegistry::Global().Flush() at the end of the frame, which writes each
// file once, atomically. texture3d reads .ptc and .bkm files (recognised by
// content) through a cache keyed by path, modification time and size.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "ptc/ptcfile.h"
#include "renderer/sl/builtins.h"
#include "util/error.h"

namespace shl::sl {

// Points waiting to be written, one cloud per file. Thread safe: grids may
// be shaded in parallel.
class BakeRegistry {
 public:
  static BakeRegistry& Global();

  // Appends `count` points. The first append to a file fixes its variables
  // (and world2eye); later appends must have the same variables. data holds
  // header.datasize floats per point; normals may be null (zero normals).
  Status Append(const std::string& file, const PtcHeader& header, const Vec3* positions, const Vec3* normals,
                const float* radii, const float* data, size_t count);

  // Writes every pending file (atomic, PtcWriteOptions) and forgets them.
  // A file that fails is reported in the returned error; the others are
  // still written.
  Status Flush(const PtcWriteOptions& options = {});
  // Drops everything pending without writing.
  void Discard();

  std::vector<std::string> PendingFiles() const;
  size_t PendingPoints(const std::string& file) const;

 private:
  // The points of one Append, as they came (data interleaved per point, as
  // the file stores it): appending pieces copies each point once, where
  // one growing array per channel copied and faulted in every point again
  // at each doubling (a tenth of a million-face bake's time).
  struct Piece {
    std::vector<Vec3> positions, normals;
    std::vector<float> radii, data;
  };
  struct PendingFile {
    PtcHeader header;
    std::vector<Piece> pieces;
    size_t points = 0;
  };
  // Writes a pending file's pieces, sorted by PieceBefore, atomically
  // (PtcWriter).
  static Status Write(const std::string& path, PendingFile& file, const PtcWriteOptions& options);
  static bool PieceBefore(const Piece& a, const Piece& b);
  mutable std::mutex mutex_;
  std::map<std::string, PendingFile> files_;
};

// Built-in entry points (registered in builtins.cpp).
void Bake3dBuiltin(CallContext& c, ArgRef* a, int count);
void Texture3dBuiltin(CallContext& c, ArgRef* a, int count);

// While one is alive (the renderer keeps one per frame), texture3d checks
// each file's modification time and size once, at its first lookup, rather
// than at every call: a file rewritten during the frame is read in the next.
class Texture3dFrame {
 public:
  Texture3dFrame();
  ~Texture3dFrame();
  Texture3dFrame(const Texture3dFrame&) = delete;
  Texture3dFrame& operator=(const Texture3dFrame&) = delete;
};

// Forgets the point clouds / brick maps texture3d has opened.
void ForgetTexture3dFiles();

}  // namespace shl::sl
