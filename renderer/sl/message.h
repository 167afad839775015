// Message passing and renderer queries: lightsource(), surface(),
// displacement(), atmosphere(), attribute(), option(), rendererinfo().
// Each takes (string name, output variable) and returns 1 with the variable
// set when the value exists and its type matches, else 0 (the variable is
// left alone).
#pragma once

#include "renderer/sl/builtins.h"

namespace shl::sl {

// lightsource("name", v): a parameter of the light of the current
// illuminance iteration (0 outside illuminance).
void LightsourceFn(CallContext& c, ArgRef* a, int count);
// surface/displacement/atmosphere("name", v): a parameter of the shader set
// with Shader::SetMessageShader(kind, ...).
void SurfaceMessageFn(CallContext& c, ArgRef* a, int count);
void DisplacementMessageFn(CallContext& c, ArgRef* a, int count);
void AtmosphereMessageFn(CallContext& c, ArgRef* a, int count);
// attribute/option/rendererinfo("name", v): ShadingHost::Query (uniform).
void AttributeFn(CallContext& c, ArgRef* a, int count);
void OptionFn(CallContext& c, ArgRef* a, int count);
void RendererInfoFn(CallContext& c, ArgRef* a, int count);
// The same into an array of floats or triples: found when the host's value
// has exactly the array's length ("Format": 3 floats).
void AttributeArrayFn(CallContext& c, ArgRef* a, int count);
void OptionArrayFn(CallContext& c, ArgRef* a, int count);
void RendererInfoArrayFn(CallContext& c, ArgRef* a, int count);

}  // namespace shl::sl
