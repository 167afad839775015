// Point-cloud plumbing shared by shbake and shrelight: channel names, output
// headers that replace channels of the same name, loading occluders.
#pragma once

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

// Writes the cloud's points [begin, end) with the kept input channels
// followed by `results` (resultFloats floats per point, point-major) to path
// (atomically: nothing appears under path on failure).
Status WriteCloud(const std::string& path, const PtcCloud& cloud, const PtcHeader& header,
                  const std::vector<int>& keptVariables, size_t begin, size_t end,
                  const std::vector<float>& results, int resultFloats);

// Adds the cloud's points as oriented disks (error naming the first point
// with a zero normal or a non-positive radius).
Status AddCloudDisks(Scene& scene, const PtcCloud& cloud, const std::string& name);

}  // namespace shl
