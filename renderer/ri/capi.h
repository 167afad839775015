// C++ side of the Ri C API: start a context that drives your own target.
#pragma once

#include <functional>

#include "renderer/ri/frontend.h"
#include "renderer/ri/ri.h"

namespace shl::ri {

// Like RiBegin, but the requests go to target (not owned; it must outlive
// the context, which RiEnd closes). Options control checking and archives.
void RiBeginTarget(RiTarget* target, const FrontendOptions& options = {});

// --- lazyproc: a context lent to DSO procedurals (Procedural "DynamicLoad").
// Until RiEndBorrowed, Ri* calls go through frontend (not owned: its
// declarations and checks apply) into target, which expands the procedural
// in its own state; RiProcedural with subdivide and free functions other
// than the standard three goes to onProcedural (which then owns the data),
// where an ordinary context reports an error. RiEndBorrowed makes the
// context that was current before current again; RiEnd inside is refused.
using ProceduralHook = std::function<void(RtPointer data, const RtFloat bound[6], RtProcSubdivFunc subdivide,
                                          RtProcFreeFunc free)>;
RtContextHandle RiBeginBorrowed(RiTarget& target, Frontend& frontend, ProceduralHook onProcedural);
void RiEndBorrowed(RtContextHandle context);

}  // namespace shl::ri
