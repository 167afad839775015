#include "tools/shpipeline/cloudio.h"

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

Status WriteCloud(const std::string& path, const PtcCloud& cloud, const PtcHeader& header,
                  const std::vector<int>& kept, size_t begin, size_t end, const std::vector<float>& results,
                  int resultFloats) {
  auto writer = PtcWriter::Create(path, header);
  if (!writer) return writer.status();
  std::vector<float> data(size_t(header.datasize));
  for (size_t p = begin; p < end; ++p) {
    float* d = data.data();
    for (int v : kept) {
      const int size = cloud.header.variables[v].size();
      const float* src = &cloud.channels[v][(p)*size_t(size)];
      d = std::copy(src, src + size, d);
    }
    const float* r = &results[(p - begin) * size_t(resultFloats)];
    std::copy(r, r + resultFloats, d);
    const Vec3& pos = cloud.positions[p];
    const Vec3& nrm = cloud.normals[p];
    if (Status s = writer->WritePoint(&pos.x, &nrm.x, cloud.radii[p], data.data()); !s) return s;
  }
  return writer->Finish();
}

Status AddCloudDisks(Scene& scene, const PtcCloud& cloud, const std::string& name) {
  auto id = scene.AddDisks(cloud.positions, cloud.normals, cloud.radii, name);
  return id ? Status() : id.status();
}

}  // namespace shl
