// Internal helpers shared by the renderer-service built-ins (texturing.cpp,
// bake3d.cpp): the ("name", value) options after a call's fixed arguments,
// grid derivatives of arguments, and warn-once reporting of bad files.
#pragma once

#include <string>
#include <vector>

#include "renderer/sl/builtins.h"
#include "util/math.h"

namespace shl::sl {

// One ("name", value) option of a call.
struct CallOption {
  std::string name;
  const ArgRef* value = nullptr;
  bool used = false;
};

class CallOptions {
 public:
  // Options are the pairs after the first `fixed` arguments (a[0] is the result).
  CallOptions(const ArgRef* a, int count, int fixed);
  std::vector<CallOption>& all() { return options_; }
  // The option called name (marked used), or nullptr.
  const ArgRef* Find(const std::string& name);
  // Float / string value of an option at point i, or def when absent. A type
  // mismatch sets c.error and returns def.
  float Float(CallContext& c, const std::string& fn, const std::string& name, int i, float def);
  std::string String(CallContext& c, const std::string& fn, const std::string& name, const std::string& def);
  // Fails the call (c.error) when an option was neither used nor in `ignored`.
  bool CheckAllUsed(CallContext& c, const std::string& fn, const std::vector<std::string>& ignored = {});

 private:
  std::vector<CallOption> options_;
};

// The grid neighbours point i's differences are taken with: forward along u
// (within a row) and v (between rows), backward on the last column/row.
// Found once per point (its row and column cost an integer division) and
// shared by every argument differenced there.
struct GridNeighbours {
  int uStep = 0, vStep = 0;  // index offsets of the neighbours (0: no differences that way)
  bool uForward = true, vForward = true;

  GridNeighbours(const CallContext& c, int i) {
    if (c.uSize < 1) return;
    const int row = i / c.uSize, col = i % c.uSize;
    if (c.uSize >= 2) uForward = col + 1 < c.uSize, uStep = uForward ? 1 : -1;
    if (c.vSize >= 2) vForward = row + 1 < c.vSize, vStep = vForward ? c.uSize : -c.uSize;
  }
  // Grid differences of component comp of x at point i along u and v (the
  // du*Du(x) / dv*Dv(x) of RenderMan), 0 without a grid topology.
  float U(const ArgRef& x, int i, int comp) const { return Diff(x, i, uStep, uForward, comp); }
  float V(const ArgRef& x, int i, int comp) const { return Diff(x, i, vStep, vForward, comp); }
  Vec3 UT(const ArgRef& x, int i) const { return {U(x, i, 0), U(x, i, 1), U(x, i, 2)}; }
  Vec3 VT(const ArgRef& x, int i) const { return {V(x, i, 0), V(x, i, 1), V(x, i, 2)}; }

 private:
  static float Diff(const ArgRef& x, int i, int step, bool forward, int comp) {
    if (step == 0 || !x.varying) return 0;
    const float d = x.f[size_t(i + step) * x.stride + comp] - x.f[size_t(i) * x.stride + comp];
    return forward ? d : -d;
  }
};

// GridNeighbours' differences at one point.
float DiffU(const CallContext& c, const ArgRef& x, int i, int comp);
float DiffV(const CallContext& c, const ArgRef& x, int i, int comp);
inline Vec3 DiffUT(const CallContext& c, const ArgRef& x, int i) { return GridNeighbours(c, i).UT(x, i); }
inline Vec3 DiffVT(const CallContext& c, const ArgRef& x, int i) { return GridNeighbours(c, i).VT(x, i); }
// An ArgRef over a global of the running shader (s, t, P, ...), or a zero
// uniform float when the global is missing.
ArgRef GlobalArg(const CallContext& c, const char* name);

// Reports a warning about a file once per process (missing textures must not
// flood the log with one line per grid).
void WarnOnce(const std::string& key, const std::string& message);

// Matrix from "current" to `space` (the inverse of the host's space matrix).
// A missing "world" space is taken to be "current" unless the shader named it
// (renderers without a world/camera distinction, tests).
bool CurrentToSpace(CallContext& c, const std::string& fn, const std::string& space, bool named, Matrix16& m);

}  // namespace shl::sl
