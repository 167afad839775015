#include "renderer/sl/services.h"

#include <algorithm>
#include <mutex>
#include <set>

#include "renderer/sl/vmstate.h"
#include "util/error.h"

namespace shl::sl {

CallOptions::CallOptions(const ArgRef* a, int count, int fixed) {
  for (int k = fixed + 1; k + 1 < count; k += 2) {
    CallOption o;
    o.name = a[k].s ? a[k].s[0] : "";
    o.value = &a[k + 1];
    options_.push_back(o);
  }
}

const ArgRef* CallOptions::Find(const std::string& name) {
  const ArgRef* found = nullptr;
  for (CallOption& o : options_)
    if (o.name == name) {
      o.used = true;
      found = o.value;  // the last one wins, as with repeated RIB parameters
    }
  return found;
}

float CallOptions::Float(CallContext& c, const std::string& fn, const std::string& name, int i, float def) {
  const ArgRef* v = Find(name);
  if (!v) return def;
  if (v->type != BaseType::Float || v->len >= 0) {
    c.error = "option \"" + name + "\" takes a float";
    return def;
  }
  return GetF(*v, i);
}

std::string CallOptions::String(CallContext& c, const std::string& fn, const std::string& name,
                                const std::string& def) {
  const ArgRef* v = Find(name);
  if (!v) return def;
  if (v->type != BaseType::String || !v->s || v->len >= 0) {
    c.error = "option \"" + name + "\" takes a string";
    return def;
  }
  return v->s[0];
}

bool CallOptions::CheckAllUsed(CallContext& c, const std::string& fn, const std::vector<std::string>& ignored) {
  for (const CallOption& o : options_) {
    if (o.used || std::find(ignored.begin(), ignored.end(), o.name) != ignored.end()) continue;
    c.error = "unknown option \"" + o.name + "\"";
    return false;
  }
  return true;
}

float DiffU(const CallContext& c, const ArgRef& x, int i, int comp) { return GridNeighbours(c, i).U(x, i, comp); }

float DiffV(const CallContext& c, const ArgRef& x, int i, int comp) { return GridNeighbours(c, i).V(x, i, comp); }

ArgRef GlobalArg(const CallContext& c, const char* name) {
  static float zero[16] = {};
  ArgRef r;
  r.f = zero;
  RegData* g = c.state ? c.state->Global(name) : nullptr;
  if (!g || g->f.empty()) return r;
  r.f = g->f.data();
  r.type = g->type;
  r.varying = g->varying;
  r.stride = g->varying ? g->comps : 0;
  return r;
}

void WarnOnce(const std::string& key, const std::string& message) {
  static std::mutex mutex;
  static std::set<std::string> seen;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (!seen.insert(key).second) return;
  }
  Warning({}, message);
}

bool CurrentToSpace(CallContext& c, const std::string& fn, const std::string& space, bool named, Matrix16& m) {
  m = Matrix16{};
  if (space.empty() || space == "current") return true;
  Matrix16 toCurrent;
  if (!c.state || !c.state->SpaceMatrix(space, toCurrent)) {
    if (space == "world" && !named) return true;
    c.error = "unknown coordinate system '" + space + "'";
    return false;
  }
  if (!MatInverse(toCurrent, m)) {
    c.error = "coordinate system '" + space + "' is singular";
    return false;
  }
  return true;
}

}  // namespace shl::sl
