// The per-point work of the SH shadeops, shared by the iterator entries
// (shadeop_sh.cpp) and the classic table (shadeop_sh_classic.cpp), built on
// shadeops/sh and ptc. Conventions are those of the thesis (appendix C.4):
// theta from +z, phi from +x towards +y, coefficient i = l(l+1)+m, and the
// real basis with the Condon-Shortley phase (shadeops/sh/basis.h).
#pragma once

#include <string>

namespace shl::dso {

// Complete bands held by an array of `length` coefficients (floor(sqrt)),
// capped at the largest band count shadeops/sh supports.
int BandsForLength(int length);

// Y_l^m(theta, phi); l and m arrive as floats from the shader and are rounded
// to the nearest integer. 0 when (l, m) is not a basis function.
float BasisLm(float l, float m, float theta, float phi);
// Y_l^m in direction dir (normalised here; 0 for a zero vector).
float BasisLmDir(float l, float m, const float dir[3]);

// sum_i c_i Y_i(dir) over the complete bands of c (shOcclusion, shEval):
// the relighting integral of thesis eq. 3.20 for a light projected into SH
// as a delta in direction dir. dir is normalised; 0 for a zero vector.
float Reconstruct(const float* c, int length, const float dir[3]);
// Y_i(dir) for the complete bands; the remaining entries are set to 0.
void EvalBasis(const float dir[3], float* out, int length);
// c_i += weight * value * Y_i(dir): accumulates one sample of a projection
// (thesis eq. 2.13 with weight = solid angle per sample).
void Project(float* c, int length, const float dir[3], float value, float weight);
// Project for a batch of points sharing one array length (a grid in one
// shadeop call): point k adds weight[k] * Y_i(dir k) to coeffs[k], with the
// directions as SoA arrays x, y, z (normalised here; zero or non-finite
// ones add nothing). The basis is evaluated for the whole batch at once
// (ShEvalFastBatch), which costs a fraction of one evaluation per point.
void ProjectBatch(int length, int count, float* const* coeffs, const float* x, const float* y, const float* z,
                  const float* weight);
// Irradiance for the normal n from lighting coefficients L (Ramamoorthi
// eq. 24: E = sum Ahat_l L_lm Y_lm(n)).
float Irradiance(const float* lighting, int length, const float n[3]);

// Rotates the complete bands of c in place so that a function given in
// space A is expressed in space B, where the RSL matrix m (row-major,
// row-vector convention: vtransform(m, v) = v * m) maps A to B. Scale in m
// is removed and reflections (left-handed cameras) are handled; returns
// false (c untouched) when the rest of m is not orthogonal.
bool RotateInPlace(float* c, int length, const float m[16]);

// The world2eye matrix of a point cloud (thesis appendix C.4: the camera of
// the bake pass), cached per file name and modification time. On failure
// fills the identity, returns false and sets *error (once per file version;
// later calls return false with an empty error).
bool World2Eye(const char* filename, float out[16], std::string* error);

}  // namespace shl::dso
