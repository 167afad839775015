// C++ side of the Ri C API: start a context that drives your own target.
#pragma once

#include "renderer/ri/frontend.h"
#include "renderer/ri/ri.h"

namespace shl::ri {

// Like RiBegin, but the requests go to target (not owned; it must outlive
// the context, which RiEnd closes). Options control checking and archives.
void RiBeginTarget(RiTarget* target, const FrontendOptions& options = {});

}  // namespace shl::ri
