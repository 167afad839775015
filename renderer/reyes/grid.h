// A diced grid: nu x nv vertices in camera space, structure of arrays, the
// unit the shaders run on (one sl::Shader::Run per grid) and the hider
// samples (one micropolygon per cell).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace shl::reyes {

struct Attributes;

// A primitive variable on the grid that is not one of the standard globals;
// bound to the shader parameter of the same name.
struct GridVar {
  std::string name;
  int comps = 1;
  bool varying = false;  // n*comps values, else comps
  std::vector<float> values;
};

struct Grid {
  int nu = 0, nv = 0;  // vertices along u and v; index = j * nu + i
  std::vector<float> P, N, Ng, I, dPdu, dPdv;  // 3n each, camera space
  std::vector<float> s, t, u, v;               // n each
  float du = 0, dv = 0;                        // parameter steps (uniform)
  std::vector<float> Cs, Os;                   // 3n each
  std::vector<GridVar> vars;
  std::vector<float> Ci, Oi;  // 3n each, after shading
  const Attributes* attributes = nullptr;
  uint64_t randomSeed = 0;  // for the shaders' random(): the same in every bucket and thread
  // --- shade: half-extents (camera axes) of the primitive's displacement bound
  float displacementPad[3] = {0, 0, 0};
  // --- hider: the displays' output variables after shading (AovLayout order, comps per point)
  std::vector<float> aov;
  // --- hider: motion blur: the times (empty: still) and P at each time after the first (3n each)
  std::vector<float> motionTimes;
  std::vector<std::vector<float>> motionP;
  // --- rendersh: a grid of a mesh's vertices (meshvertices.h), not a
  // lattice: four point indices per micropolygon (its patch corners,
  // u-major), which bake3d's "interpolate" reads; empty for lattices.
  std::vector<int> micropolygons;

  int Size() const { return nu * nv; }
  void Resize(int nu, int nv);
  // The grid variable called name, or nullptr.
  const GridVar* Var(const std::string& name) const;
  // --- perf21: the points' raster positions as the static hider samples
  // them, and each row j of micropolygons' raster box (min x, max x, min y,
  // max y over the points of rows j and j + 1; infinite when one is NaN),
  // set once when the grid is made: every bucket the grid reaches samples
  // it, most of them only a few of its rows. Empty for grids that move or
  // blur (their samples see them elsewhere at other times).
  std::vector<float> rasterX, rasterY, rowBox;
};

}  // namespace shl::reyes
