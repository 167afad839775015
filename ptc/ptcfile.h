// RenderMan unorganized point cloud files (.ptc): header, streaming reader and
// writer, normal packing, and a structure-of-arrays loader for lookups.
//
// The byte layout is described in docs/ptc.md (and ../shared/formats/ptc.md):
// little-endian, magic "pptc", versions 0/1/2 that differ only in header
// fields, optionally gzip-compressed as a whole (detected by content). Every
// failure is a one-line message "file: byte N: problem"; for gzip files N is
// the offset in the decompressed stream.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "util/error.h"
#include "util/math.h"

namespace shl {

// Variable types of the spec lines and their sizes in floats.
enum class PtcType { Float, Color, Point, Vector, Normal, Matrix };
int PtcTypeSize(PtcType type);                           // 1, 3, 3, 3, 3, 16
std::string_view PtcTypeName(PtcType type);              // "float", "color", ...
std::optional<PtcType> ParsePtcType(std::string_view name);

// One user-data variable ("coeff_00", "color Cs", ...). offset is its first
// float within a point's user data.
struct PtcVariable {
  PtcType type = PtcType::Float;
  std::string name;
  int offset = 0;
  int size() const { return PtcTypeSize(type); }
};

struct PtcHeader {
  int version = 0;          // 0, 1 or 2 (what the file says / what a writer writes)
  uint64_t numPoints = 0;   // stored as a float64 in the file
  std::array<float, 6> bbox{0, 0, 0, 0, 0, 0};  // xmin ymin zmin xmax ymax zmax
  // Row-major 4x4, RenderMan row-vector convention (p' = p * M, translation in
  // elements 12..14). Loaded into glm with glm::make_mat4 this is M_glm * p.
  std::array<float, 16> world2eye = Identity();
  std::array<float, 16> world2ndc = Identity();
  std::array<float, 3> format{0, 0, 1};  // x resolution, y resolution, pixel aspect
  std::vector<PtcVariable> variables;
  int datasize = 0;         // floats of user data per point (sum of variable sizes)

  // Fields of versions 1/2 whose meaning is unknown, kept so a read-modify-write
  // preserves them. maxRadius (v2) is recomputed by the writer.
  std::array<float, 4> unknownV1{0, 0, 0, 0};
  float maxRadius = 0;
  std::array<float, 2> unknownAfterSpecs{0, 0};

  // Appends a variable (offset and datasize updated). Fails on an empty name,
  // a name with white space, or a duplicate name.
  Status AddVariable(PtcType type, std::string name);
  // The variable called name, or nullptr.
  const PtcVariable* FindVariable(std::string_view name) const;
  // True when both have the same variables (types, names, order).
  bool SameVariables(const PtcHeader& other) const;

  static std::array<float, 16> Identity() {
    return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  }
};

// Bytes of one point record: 20 + 4 * datasize.
inline size_t PtcRecordBytes(int datasize) { return 20 + 4 * size_t(datasize); }
// Bytes of the header of a given version with the given variables (including
// the 8 unknown bytes after the specs for versions 1 and 2).
size_t PtcHeaderBytes(const PtcHeader& header, int version);

// Normal packing exactly as the format defines it: two uint16 (phi, z).
// PackNormal normalises n first; a zero (or non-finite) n packs to the
// sentinel (65535, 65535); a real normal that would pack to the sentinel is
// written with phi = 0.
struct PackedNormal {
  uint16_t phi = 0;
  uint16_t z = 0;
};
PackedNormal PackNormal(const float n[3]);
void UnpackNormal(PackedNormal p, float n[3]);

// Streaming reader. Open() validates the whole header (magic, version, point
// count, variable specs, datasize) and, for uncompressed files, that the file
// holds exactly the claimed points. ReadPoint never reads past the data and
// never allocates by a header field.
class PtcReader {
 public:
  PtcReader();
  ~PtcReader();
  PtcReader(PtcReader&&) noexcept;
  PtcReader& operator=(PtcReader&&) noexcept;

  static Expected<PtcReader> Open(const std::string& path);
  // Reads from memory (plain or gzip bytes); name is used in messages. The
  // bytes must outlive the reader.
  static Expected<PtcReader> OpenMemory(const void* data, size_t size, std::string name);

  const PtcHeader& header() const;
  const std::string& path() const;
  bool compressed() const;

  // Reads the next point: position[3], normal[3] (unpacked; zero for the
  // zero-normal sentinel), *radius and data[datasize] (any pointer may be
  // null to skip that field). Returns true with a point, false after the last
  // point (when the file ends exactly there), or an error: truncated data
  // ("... only K of N points are readable"), trailing bytes after the last
  // point, or a non-finite position/radius (with the point's byte offset).
  Expected<bool> ReadPoint(float* position, float* normal, float* radius, float* data);

  // Copies the next record verbatim (PtcRecordBytes(datasize) bytes: the
  // packed normal stays packed), after the same checks as ReadPoint. For
  // tools that copy points (ptcmerge) bit-exactly.
  Expected<bool> ReadRecord(void* record);

  uint64_t pointsRead() const;
  // True when Open checked numPoints against the file size (uncompressed
  // files); a gzip stream's count is only confirmed by reading to the end.
  bool countVerified() const;
  // Offset of the next unread byte (in the decompressed stream).
  uint64_t byteOffset() const;

 private:
  Expected<bool> NextRecord(const uint8_t*& record);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct PtcWriteOptions {
  int version = 0;    // 0, 1 or 2
  bool gzip = false;  // compress the whole file
  int gzipLevel = 6;
};

// Streaming writer. The point count, bbox and (v2) max radius are filled in
// by Finish(). Output goes to a temporary beside the path (util/atomicfile.h)
// and is renamed by Finish(); a writer destroyed without Finish leaves any
// previous file intact. For gzip the records are spooled uncompressed to a
// second temporary and deflated into the output temporary by Finish, because
// the header (count, bbox) precedes the points.
class PtcWriter {
 public:
  PtcWriter();
  ~PtcWriter();
  PtcWriter(PtcWriter&&) noexcept;
  PtcWriter& operator=(PtcWriter&&) noexcept;

  // header supplies variables, world2eye, world2ndc, format and the unknown
  // fields; its version, numPoints, bbox and maxRadius are ignored.
  static Expected<PtcWriter> Create(const std::string& path, const PtcHeader& header,
                                    const PtcWriteOptions& options = {});

  // position and radius must be finite; normal may be null (zero normal);
  // data holds datasize floats (may be null only when datasize is 0).
  Status WritePoint(const float* position, const float* normal, float radius, const float* data);
  // Appends a record as read by PtcReader::ReadRecord (same datasize).
  Status WriteRecord(const void* record);
  Status Finish();

  const PtcHeader& header() const;
  uint64_t pointsWritten() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A whole cloud in structure-of-arrays form, for lookups and tools.
struct PtcCloud {
  PtcHeader header;
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;     // zero for the zero-normal sentinel
  std::vector<float> radii;
  // One array per variable (header.variables order): size() floats per point,
  // point i at [i * size(), (i + 1) * size()).
  std::vector<std::vector<float>> channels;

  size_t size() const { return positions.size(); }
  // Index of a variable by name, or -1.
  int ChannelIndex(std::string_view name) const;
};

// Loads every point of a file (memory grows with the points actually read,
// not with the header's claim).
Expected<PtcCloud> LoadPtc(const std::string& path);
Expected<PtcCloud> LoadPtc(PtcReader& reader);
// Writes a cloud (header variables/matrices/format from cloud.header).
Status SavePtc(const std::string& path, const PtcCloud& cloud, const PtcWriteOptions& options = {});

}  // namespace shl
