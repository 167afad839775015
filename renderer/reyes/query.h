// The renderer's state as shaders query it: RIB values kept for attribute()
// and option(), and the camera's screen, raster and NDC spaces.
#pragma once

#include <map>
#include <string>
#include <string_view>

#include "renderer/reyes/attributes.h"
#include "renderer/reyes/options.h"
#include "renderer/reyes/shading.h"
#include "renderer/ri/params.h"

namespace shl::reyes {

// Keeps every parameter of an Attribute or Option request as
// "request:param" (Attribute "user" "float foo" [1] -> "user:foo"); integers
// become floats.
void StoreQueryValues(std::string_view request, const ri::ParamList& params, std::map<std::string, QueryValue>& out);

// Adds "screen", "raster" and "NDC" (camera from each) to spaces. Screen z
// is 0 at hither and 1 at yon; raster and NDC keep screen z.
void AddCameraSpaces(const Camera& camera, std::map<std::string, Xform>& spaces);

}  // namespace shl::reyes
