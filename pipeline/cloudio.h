// Point-cloud plumbing shared by shbake and shrelight: channel names, output
// headers that replace channels of the same name, loading occluders.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "ptc/ptcfile.h"
#include "raytrace/scene.h"
#include "util/error.h"

namespace shl {

// "coeff_00" .. "coeff_99" (two digits, as the thesis' shaders).
std::string CoefficientChannelName(int index);

// Result channels of a tool: float channels (size 1) or colors (size 3).
struct OutputChannel {
  PtcType type = PtcType::Float;
  std::string name;
};

// The output header: the input's camera and format, the input's variables
// (if keepInput) minus any that share a name with an output channel, then the
// output channels. keptVariables receives the indices of the input variables
// copied, in order.
Expected<PtcHeader> MakeOutputHeader(const PtcHeader& input, const std::vector<OutputChannel>& outputs,
                                     bool keepInput, std::vector<int>& keptVariables);

// Streams a cloud's points with the kept input channels followed by result
// floats into a new file, block by block, so a tool needs only one block of
// results in memory. Nothing appears under path unless Finish succeeds.
class CloudWriter {
 public:
  static Expected<CloudWriter> Create(const std::string& path, const PtcCloud& cloud, const PtcHeader& header,
                                      const std::vector<int>& keptVariables);
  // The cloud's points [begin, end) in order after those written before;
  // results holds resultFloats floats per point, point-major.
  Status Write(size_t begin, size_t end, std::span<const float> results, int resultFloats);
  Status Finish() { return writer_.Finish(); }

 private:
  PtcWriter writer_;
  const PtcCloud* cloud_ = nullptr;
  std::vector<int> kept_;
  std::vector<float> record_;
};

// Writes the cloud's points [begin, end) with the kept input channels
// followed by `results` (resultFloats floats per point, point-major) to path
// (atomically: nothing appears under path on failure).
Status WriteCloud(const std::string& path, const PtcCloud& cloud, const PtcHeader& header,
                  const std::vector<int>& keptVariables, size_t begin, size_t end,
                  const std::vector<float>& results, int resultFloats);

// Adds the cloud's points as oriented disks (error naming the first point
// with a zero normal or a non-positive radius).
Status AddCloudDisks(Scene& scene, const PtcCloud& cloud, const std::string& name,
                     const DiskOptions& options = {});

}  // namespace shl
