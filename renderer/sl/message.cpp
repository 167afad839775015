#include "renderer/sl/message.h"

#include <algorithm>

#include "renderer/sl/vmstate.h"

namespace shl::sl {
namespace {

// A value of type `have` may be read into a variable of type `want`:
// the same type, or point/vector/normal among themselves.
bool Compatible(BaseType have, BaseType want) {
  return have == want || (IsPointLike(have) && IsPointLike(want));
}

// Copies parameter p (n points) into the output argument for the active
// points; the float result says whether it was found.
void Deliver(CallContext& c, ArgRef* a, const ParamValue* p, int pointsOfP) {
  const ArgRef& out = a[2];
  bool ok = p && p->arrayLen < 0 && Compatible(p->type, out.type);
  if (ok && p->type == BaseType::String) ok = !p->s.empty() && out.s;
  if (ok && p->type != BaseType::String) {
    size_t comps = size_t(Components(p->type));
    // A varying value from a grid of another size cannot be matched point by point.
    if (p->varying && pointsOfP != c.n) ok = false;
    if (p->f.size() < comps * (p->varying ? size_t(c.n) : 1)) ok = false;
  }
  if (ok && p->type == BaseType::String) out.s[0] = p->s[0];
  ForPoints(c, a[0], [&](int i) {
    SetF(a[0], i, ok ? 1.f : 0.f);
    if (!ok || p->type == BaseType::String) return;
    const int comps = Components(p->type);
    const float* src = p->f.data() + (p->varying ? size_t(i) * comps : 0);
    // A uniform output (uniform name, uniform value) is written once.
    if (out.stride == 0 && i > 0) return;
    std::copy(src, src + comps, out.f + size_t(i) * out.stride);
  });
  // Uniform result with a varying value: not reachable (the result is varying then).
}

void FromShader(CallContext& c, ArgRef* a, const char* kind) {
  if (!c.state || !a[1].s) return Deliver(c, a, nullptr, 0);
  auto it = c.state->messageShaders.find(kind);
  if (it == c.state->messageShaders.end() || !it->second) return Deliver(c, a, nullptr, 0);
  ParamValue v;
  if (!it->second->Parameter(a[1].s[0], v)) return Deliver(c, a, nullptr, 0);
  Deliver(c, a, &v, it->second->GridSize());
}

void FromHost(CallContext& c, ArgRef* a, const char* function) {
  ParamValue v;
  std::vector<float> f;
  std::vector<std::string> s;
  const ParamValue* found = nullptr;
  if (c.host && a[1].s && c.host->Query(function, a[1].s[0], f, s)) {
    v.type = a[2].type;
    v.varying = false;
    size_t want = size_t(Components(v.type));
    if (v.type == BaseType::String ? s.size() == 1 : f.size() == want) {
      v.f = std::move(f);
      v.s = std::move(s);
      found = &v;
    }
  }
  Deliver(c, a, found, c.n);
}

// FromHost into an array output (through the ArgRef's strides).
void FromHostArray(CallContext& c, ArgRef* a, const char* function) {
  std::vector<float> f;
  std::vector<std::string> s;
  const ArgRef& out = a[2];
  const size_t comps = size_t(Components(out.type));
  bool ok = c.host && a[1].s && out.f && out.len > 0 && c.host->Query(function, a[1].s[0], f, s) &&
            f.size() == comps * size_t(out.len);
  ForPoints(c, a[0], [&](int i) {
    SetF(a[0], i, ok ? 1.f : 0.f);
    if (!ok || (out.stride == 0 && i > 0)) return;
    for (int e = 0; e < out.len; ++e)
      std::copy(f.begin() + std::ptrdiff_t(size_t(e) * comps), f.begin() + std::ptrdiff_t(size_t(e + 1) * comps),
                out.f + size_t(e) * out.elemStride + size_t(i) * out.stride);
  });
}

}  // namespace

void LightsourceFn(CallContext& c, ArgRef* a, int) {
  const LightSample* ls = c.state ? c.state->currentLight : nullptr;
  const ParamValue* p = nullptr;
  if (ls && a[1].s)
    for (const ParamValue& v : ls->params)
      if (v.name == a[1].s[0]) p = &v;
  Deliver(c, a, p, c.n);  // LightList runs lights on the surface's grid
}

void SurfaceMessageFn(CallContext& c, ArgRef* a, int) { FromShader(c, a, "surface"); }
void DisplacementMessageFn(CallContext& c, ArgRef* a, int) { FromShader(c, a, "displacement"); }
void AtmosphereMessageFn(CallContext& c, ArgRef* a, int) { FromShader(c, a, "atmosphere"); }
void AttributeFn(CallContext& c, ArgRef* a, int) { FromHost(c, a, "attribute"); }
void OptionFn(CallContext& c, ArgRef* a, int) { FromHost(c, a, "option"); }
void RendererInfoFn(CallContext& c, ArgRef* a, int) { FromHost(c, a, "rendererinfo"); }
void AttributeArrayFn(CallContext& c, ArgRef* a, int) { FromHostArray(c, a, "attribute"); }
void OptionArrayFn(CallContext& c, ArgRef* a, int) { FromHostArray(c, a, "option"); }
void RendererInfoArrayFn(CallContext& c, ArgRef* a, int) { FromHostArray(c, a, "rendererinfo"); }

}  // namespace shl::sl
