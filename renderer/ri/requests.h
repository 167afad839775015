// The data-driven request table built from requests.def: RIB names, the
// argument kinds each request takes (derived from its RiTarget signature)
// and the dispatch from a generic RiRequest to the typed virtual.
#pragma once

#include <span>
#include <string_view>

#include "renderer/ri/target.h"

namespace shl::ri {

struct RequestInfo {
  RequestId id;
  std::string_view name;           // as spelled in RIB
  std::span<const ArgKind> kinds;  // one per argument; a trailing Params if it takes a list
  void (*dispatch)(RiTarget&, const RiRequest&);
  bool TakesParams() const { return !kinds.empty() && kinds.back() == ArgKind::Params; }
  size_t ArgCount() const { return kinds.size() - (TakesParams() ? 1 : 0); }
};

const RequestInfo& GetRequestInfo(RequestId id);
// nullptr if name is not a RIB request.
const RequestInfo* FindRequest(std::string_view name);
inline std::string_view RequestName(RequestId id) { return GetRequestInfo(id).name; }

// Requests naming a shader (Surface, Displacement, LightSource,
// AreaLightSource, Atmosphere, Interior, Exterior, Imager, Deformation):
// their parameters may be undeclared, the shader types them (RISpec).
bool NamesShader(RequestId id);

// Delivers r to target: GenericTargets get it as is, others through the typed virtual.
void Deliver(RiTarget& target, const RiRequest& r);

}  // namespace shl::ri
