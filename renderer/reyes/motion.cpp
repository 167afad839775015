#include "renderer/reyes/motion.h"

namespace shl::reyes {
namespace {

void AddMovedBox(const Box& b, const Xform& moved, Box& out) {
  for (int c = 0; c < 8; ++c)
    out.Add(moved.Point(DVec3((c & 1) ? b.hi.x : b.lo.x, (c & 2) ? b.hi.y : b.lo.y, (c & 4) ? b.hi.z : b.lo.z)));
}

}  // namespace

Box MotionBound(const Primitive& p) {
  Box b = p.CameraBound();
  if (!p.motion || b.Empty()) return b;
  const MotionKeys& m = *p.motion;
  const auto* piece = dynamic_cast<const ParametricSurface*>(&p);
  Box out = b;
  for (size_t k = 1; k < m.times.size(); ++k) {
    Box key = b;
    if (piece && k < m.shapes.size()) {
      // The same part of the surface at that time.
      std::unique_ptr<ParametricSurface> shape = m.shapes[k]->Clone();
      shape->u0 = piece->u0, shape->u1 = piece->u1, shape->v0 = piece->v0, shape->v1 = piece->v1;
      key = shape->CameraBound();
    }
    AddMovedBox(key, m.moved[k], out);
  }
  return out;
}

DVec3 MotionKeyPoint(const ParametricSurface& s, size_t k, double u, double v) {
  const auto rounded = [](const DVec3& p) { return DVec3(float(p.x), float(p.y), float(p.z)); };
  const MotionKeys* m = k > 0 ? s.motion.get() : nullptr;
  const ParametricSurface* shape = m && k < m->shapes.size() ? m->shapes[k].get() : nullptr;
  if (shape) return rounded(m->moved[k].Point(shape->cameraFromObject.Point(shape->Eval(u, v))));
  // Transformation motion moves the key-0 point as DiceMotion moves a grid's.
  const DVec3 P = rounded(s.cameraFromObject.Point(s.Eval(u, v)));
  return m ? rounded(m->moved[k].Point(P)) : P;
}

void DiceMotion(const Primitive& p, int nu, int nv, Grid& g) {
  if (!p.motion) return;
  const MotionKeys& m = *p.motion;
  const auto* piece = dynamic_cast<const ParametricSurface*>(&p);
  g.motionTimes = m.times;
  g.motionP.assign(m.times.size() - 1, std::vector<float>(g.P.size()));
  for (size_t k = 1; k < m.times.size(); ++k) {
    std::vector<float>& out = g.motionP[k - 1];
    const ParametricSurface* shape = piece && k < m.shapes.size() ? m.shapes[k].get() : nullptr;
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const size_t idx = size_t(j) * nu + i;
        DVec3 P(g.P[idx * 3], g.P[idx * 3 + 1], g.P[idx * 3 + 2]);
        if (shape) {
          const double u = piece->u0 + (piece->u1 - piece->u0) * i / (nu - 1);
          const double v = piece->v0 + (piece->v1 - piece->v0) * j / (nv - 1);
          P = MotionKeyPoint(*piece, k, u, v);
        } else {
          P = m.moved[k].Point(P);
        }
        out[idx * 3] = float(P.x), out[idx * 3 + 1] = float(P.y), out[idx * 3 + 2] = float(P.z);
      }
  }
}

void MoveMotionWithShading(const std::vector<float>& dicedP, Grid& g) {
  if (dicedP.size() != g.P.size()) return;
  for (std::vector<float>& key : g.motionP)
    for (size_t i = 0; i < key.size(); ++i) key[i] += g.P[i] - dicedP[i];
}

}  // namespace shl::reyes
