#include "pipeline/cloudio.h"

#include <cstdio>

namespace shl {

std::string CoefficientChannelName(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "coeff_%02d", index);
  return buf;
}

Expected<PtcHeader> MakeOutputHeader(const PtcHeader& input, const std::vector<OutputChannel>& outputs,
                                     bool keepInput, std::vector<int>& kept) {
  PtcHeader h;
  h.world2eye = input.world2eye;
  h.world2ndc = input.world2ndc;
  h.format = input.format;
  h.unknownV1 = input.unknownV1;
  h.unknownAfterSpecs = input.unknownAfterSpecs;
  kept.clear();
  if (keepInput) {
    for (size_t v = 0; v < input.variables.size(); ++v) {
      bool replaced = false;
      for (const OutputChannel& o : outputs) replaced |= o.name == input.variables[v].name;
      if (replaced) continue;
      if (Status s = h.AddVariable(input.variables[v].type, input.variables[v].name); !s) return s;
      kept.push_back(int(v));
    }
  }
  for (const OutputChannel& o : outputs)
    if (Status s = h.AddVariable(o.type, o.name); !s) return s;
  return h;
}

Expected<CloudWriter> CloudWriter::Create(const std::string& path, const PtcCloud& cloud, const PtcHeader& header,
                                          const std::vector<int>& kept) {
  auto writer = PtcWriter::Create(path, header);
  if (!writer) return writer.status();
  CloudWriter w;
  w.writer_ = std::move(*writer);
  w.cloud_ = &cloud;
  w.kept_ = kept;
  w.record_.resize(size_t(header.datasize));
  return w;
}

Status CloudWriter::Write(size_t begin, size_t end, std::span<const float> results, int resultFloats) {
  if (end < begin || end > cloud_->size() || results.size() < (end - begin) * size_t(resultFloats))
    return MakeError("cloud writer: bad point range");
  for (size_t p = begin; p < end; ++p) {
    float* d = record_.data();
    for (int v : kept_) {
      const int size = cloud_->header.variables[v].size();
      const float* src = &cloud_->channels[v][p * size_t(size)];
      d = std::copy(src, src + size, d);
    }
    const float* r = &results[(p - begin) * size_t(resultFloats)];
    std::copy(r, r + resultFloats, d);
    const Vec3& pos = cloud_->positions[p];
    const Vec3& nrm = cloud_->normals[p];
    if (Status s = writer_.WritePoint(&pos.x, &nrm.x, cloud_->radii[p], record_.data()); !s) return s;
  }
  return {};
}

Status WriteCloud(const std::string& path, const PtcCloud& cloud, const PtcHeader& header,
                  const std::vector<int>& kept, size_t begin, size_t end, const std::vector<float>& results,
                  int resultFloats) {
  auto writer = CloudWriter::Create(path, cloud, header, kept);
  if (!writer) return writer.status();
  if (Status s = writer->Write(begin, end, results, resultFloats); !s) return s;
  return writer->Finish();
}

Status AddCloudDisks(Scene& scene, const PtcCloud& cloud, const std::string& name, const DiskOptions& options) {
  auto id = scene.AddDisks(cloud.positions, cloud.normals, cloud.radii, name, options);
  return id ? Status() : id.status();
}

}  // namespace shl
