// The Ptc* C API over PtcReader / PtcWriter. Every entry point catches
// everything: nothing may unwind into C callers.
#include "ptc/pointcloud.h"

#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <new>
#include <string>
#include <vector>

#include "ptc/ptcfile.h"

namespace shl {
namespace {

constexpr uint32_t kReaderTag = 0x50544352;  // "PTCR"
constexpr uint32_t kWriterTag = 0x50544357;  // "PTCW"

struct Handle {
  uint32_t tag;
  explicit Handle(uint32_t t) : tag(t) {}
};

struct ReadHandle : Handle {
  ReadHandle() : Handle(kReaderTag) {}
  PtcReader reader;
  // Arrays handed out by "vartypes"/"varnames" (interned, see below).
  char** typePtrs = nullptr;
  char** namePtrs = nullptr;
  int nvars = 0;
  bool reported = false;  // one diagnostic per damaged file, not one per call
};

struct WriteHandle : Handle {
  WriteHandle() : Handle(kWriterTag) {}
  PtcWriter writer;
};

ReadHandle* AsReader(PtcPointCloud p) {
  auto* h = static_cast<Handle*>(p);
  return h && h->tag == kReaderTag ? static_cast<ReadHandle*>(h) : nullptr;
}
WriteHandle* AsWriter(PtcPointCloud p) {
  auto* h = static_cast<Handle*>(p);
  return h && h->tag == kWriterTag ? static_cast<WriteHandle*>(h) : nullptr;
}

// Code written for PRMan's API (the thesis' tool among it) closes the input
// cloud and then passes its vartypes/varnames to PtcCreatePointCloudFile, so
// the arrays must outlive the handle. They are interned for the life of the
// process: one copy per distinct list of strings, so memory is bounded by the
// distinct variable lists a program sees, not by the files it opens.
char** Intern(const std::vector<std::string>& strings) {
  static std::mutex mutex;
  static std::map<std::vector<std::string>, std::unique_ptr<std::vector<char*>>> pool;
  static std::set<std::string> texts;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = pool[strings];
  if (!slot) {
    slot = std::make_unique<std::vector<char*>>();
    for (const std::string& s : strings) slot->push_back(const_cast<char*>(texts.insert(s).first->c_str()));
    slot->push_back(nullptr);  // NULL-terminated as a courtesy
  }
  return slot->data();
}

void ReportError(const std::string& message) { Report(Severity::Error, {}, message); }

ReadHandle* OpenForReading(const char* filename) {
  if (!filename) {
    ReportError("PtcOpenPointCloudFile: no file name");
    return nullptr;
  }
  Expected<PtcReader> r = PtcReader::Open(filename);
  if (!r) {
    ReportError(r.message());
    return nullptr;
  }
  auto* h = new ReadHandle;
  h->reader = std::move(*r);
  std::vector<std::string> types, names;
  for (const PtcVariable& v : h->reader.header().variables) {
    types.emplace_back(PtcTypeName(v.type));
    names.push_back(v.name);
  }
  h->typePtrs = Intern(types);
  h->namePtrs = Intern(names);
  h->nvars = int(types.size());
  return h;
}

template <typename T>
void CopyOut(void* result, const T* values, size_t n) {
  std::memcpy(result, values, n * sizeof(T));
}

}  // namespace
}  // namespace shl

using namespace shl;

extern "C" {

PtcPointCloud PtcCreatePointCloudFile(char* filename, int nvars, char** vartypes, char** varnames,
                                      float* world2eye, float* world2ndc, float* format) {
  try {
    if (!filename) {
      ReportError("PtcCreatePointCloudFile: no file name");
      return nullptr;
    }
    if (nvars < 0 || (nvars > 0 && (!vartypes || !varnames))) {
      ReportError(std::string(filename) + ": PtcCreatePointCloudFile: invalid variable list");
      return nullptr;
    }
    PtcHeader header;
    for (int i = 0; i < nvars; ++i) {
      if (!vartypes[i] || !varnames[i]) {
        ReportError(std::string(filename) + ": variable " + std::to_string(i + 1) + " has no type or name");
        return nullptr;
      }
      auto type = ParsePtcType(vartypes[i]);
      if (!type) {
        ReportError(std::string(filename) + ": unknown variable type '" + vartypes[i] + "'");
        return nullptr;
      }
      if (Status s = header.AddVariable(*type, varnames[i]); !s) {
        ReportError(std::string(filename) + ": " + s.message());
        return nullptr;
      }
    }
    if (world2eye) std::memcpy(header.world2eye.data(), world2eye, 16 * sizeof(float));
    if (world2ndc) std::memcpy(header.world2ndc.data(), world2ndc, 16 * sizeof(float));
    if (format) std::memcpy(header.format.data(), format, 3 * sizeof(float));
    Expected<PtcWriter> w = PtcWriter::Create(filename, header);
    if (!w) {
      ReportError(w.message());
      return nullptr;
    }
    auto* h = new WriteHandle;
    h->writer = std::move(*w);
    return h;
  } catch (...) {
    ReportError("PtcCreatePointCloudFile: out of memory");
    return nullptr;
  }
}

int PtcWriteDataPoint(PtcPointCloud pointcloud, float* point, float* normal, float radius, float* data) {
  try {
    WriteHandle* h = AsWriter(pointcloud);
    if (!h) return 0;
    Status s = h->writer.WritePoint(point, normal, radius, data);
    if (!s) {
      ReportError(s.message());
      return 0;
    }
    return 1;
  } catch (...) {
    return 0;
  }
}

void PtcFinishPointCloudFile(PtcPointCloud pointcloud) {
  WriteHandle* h = AsWriter(pointcloud);
  if (!h) return;
  try {
    if (Status s = h->writer.Finish(); !s) ReportError(s.message());
  } catch (...) {
    ReportError("PtcFinishPointCloudFile: out of memory");
  }
  h->tag = 0;
  delete h;
}

PtcPointCloud PtcOpenPointCloudFile(char* filename, int* nvars, char** vartypes, char** varnames) {
  try {
    ReadHandle* h = OpenForReading(filename);
    if (!h) return nullptr;
    const int n = h->nvars;
    if (nvars) *nvars = n;
    for (int i = 0; i < n; ++i) {
      if (vartypes) vartypes[i] = h->typePtrs[i];
      if (varnames) varnames[i] = h->namePtrs[i];
    }
    return h;
  } catch (...) {
    ReportError("PtcOpenPointCloudFile: out of memory");
    return nullptr;
  }
}

PtcPointCloud PtcSafeOpenPointCloudFile(char* filename) {
  try {
    return OpenForReading(filename);
  } catch (...) {
    ReportError("PtcSafeOpenPointCloudFile: out of memory");
    return nullptr;
  }
}

int PtcGetPointCloudInfo(PtcPointCloud pointcloud, char* request, void* result) {
  ReadHandle* h = AsReader(pointcloud);
  if (!h || !request || !result) return 0;
  const PtcHeader& hd = h->reader.header();
  const std::string_view r(request);
  if (r == "npoints") {
    if (hd.numPoints > uint64_t(INT32_MAX)) return 0;
    *static_cast<int*>(result) = int(hd.numPoints);
  } else if (r == "bbox") {
    CopyOut(result, hd.bbox.data(), 6);
  } else if (r == "datasize") {
    *static_cast<int*>(result) = hd.datasize;
  } else if (r == "world2eye") {
    CopyOut(result, hd.world2eye.data(), 16);
  } else if (r == "world2ndc") {
    CopyOut(result, hd.world2ndc.data(), 16);
  } else if (r == "format") {
    CopyOut(result, hd.format.data(), 3);
  } else if (r == "nvars") {
    *static_cast<int*>(result) = int(hd.variables.size());
  } else if (r == "vartypes") {
    *static_cast<char***>(result) = h->typePtrs;
  } else if (r == "varnames") {
    *static_cast<char***>(result) = h->namePtrs;
  } else {
    return 0;
  }
  return 1;
}

int PtcReadDataPoint(PtcPointCloud pointcloud, float* point, float* normal, float* radius, float* data) {
  try {
    ReadHandle* h = AsReader(pointcloud);
    if (!h) return 0;
    Expected<bool> more = h->reader.ReadPoint(point, normal, radius, data);
    if (!more) {
      if (!h->reported) ReportError(more.message());
      h->reported = true;
      return 0;
    }
    return *more ? 1 : 0;
  } catch (...) {
    return 0;
  }
}

void PtcClosePointCloudFile(PtcPointCloud pointcloud) {
  if (ReadHandle* h = AsReader(pointcloud)) {
    h->tag = 0;
    delete h;
  } else if (WriteHandle* w = AsWriter(pointcloud)) {
    // Closing an unfinished writer abandons it: the temporary is removed.
    w->tag = 0;
    delete w;
  }
}

}  // extern "C"
