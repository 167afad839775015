// Procedural "DynamicLoad": finding and loading a DSO procedural, a shared
// library with the three entry points of RISpec 3.2 section 5.7 (PRMan's
// and Aqsis' convention):
//   RtPointer ConvertParameters(RtString paramstr);
//   RtVoid Subdivide(RtPointer data, RtFloat detail);
//   RtVoid Free(RtPointer data);
// The DSO calls Ri* functions from Subdivide; the renderer lends it a C API
// context (renderer/ri/capi.h) for that.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "renderer/ri/ri.h"
#include "util/error.h"

namespace shl::reyes {

struct ProceduralDso {
  std::shared_ptr<void> library;  // dlclose'd with the last holder
  RtPointer (*convertParameters)(RtString) = nullptr;
  RtProcSubdivFunc subdivide = nullptr;
  RtProcFreeFunc free = nullptr;
};

// The path of DSO `name` ("name", "name.so", absolute or relative to each
// of dirs in order), "" when there is none.
std::string FindProceduralDso(std::string_view name, const std::vector<std::string>& dirs);

// Loads the DSO at path and looks up its entry points (an error names the
// one missing, or what dlopen said).
Expected<ProceduralDso> LoadProceduralDso(const std::string& path);

}  // namespace shl::reyes
