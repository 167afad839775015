// texture(), environment() and shadow(): the shading language's image
// lookups, implemented in the VM over OpenImageIO's shared TextureSystem
// (util/texture.h). docs/sl-services.md describes the forms and options.
//
// Filter footprints come from the grid: for texture(name, s, t) the lookup
// spans (du*Du(s), du*Du(t)) and (dv*Dv(s), dv*Dv(t)) as in PRMan; the
// 4-corner forms give the footprint explicitly. Without a grid topology
// (SetGrid(n) alone) lookups are point samples.
#pragma once

#include <string>

#include "renderer/sl/builtins.h"
#include "util/error.h"

namespace shl::sl {

// Built-in entry points, registered in builtins.cpp. Coords is the number of
// fixed arguments after the file name: texture 0 (global s, t), 2 or 8;
// environment 1 or 4 directions; shadow 1 or 4 points.
template <int Coords>
void TextureBuiltin(CallContext& c, ArgRef* a, int count);
template <int Dirs>
void EnvironmentBuiltin(CallContext& c, ArgRef* a, int count);
template <int Points>
void ShadowBuiltin(CallContext& c, ArgRef* a, int count);
// occlusion("map", P, N, samples, ...) over an occlusion map (a depth map of
// several views, util/texture.h ReadDepthMapViews): the views facing N (by
// the cosine between N and the direction each was rendered from) weigh the
// fraction of the point their depth hides, within the "blur" box of
// "samples" stratified texels in all; "bias" as shadow(). Other renderers'
// options of occlusion() are accepted and ignored.
void OcclusionMapBuiltin(CallContext& c, ArgRef* a, int count);
// Whether the file starts as a TIFF or OpenEXR image does (an occlusion map,
// not a point cloud).
bool IsImageFile(const std::string& path);
// name[k] on a string: channel selection, "name" -> "name[k]".
void TextureChannelBuiltin(CallContext& c, ArgRef* a, int count);

// Splits "file.tx[2]" into ("file.tx", 2); a name without a channel suffix
// gives channel 0.
void SplitTextureChannel(const std::string& name, std::string& file, int& channel);

// Direction -> lat-long coordinates in the RenderMan convention (RISpec
// MakeLatLongEnvironment): s = longitude / 2pi with longitude 0 along +x and
// 90 degrees along +y, t = 0 at +z (north pole, top row) and 1 at -z. This is
// the thesis layout of shadeops/sh/envmap.h.
void LatLongFromDirection(const Vec3& d, float& s, float& t);

// Direction -> coordinates of a cube-face environment (util/maketexture.h:
// faces px nx py ny pz nz in a 3x2 atlas, top row px py pz). face is the
// face of d's major axis (ties go to x, then y); (s, t) the atlas position,
// kept half a texel inside the face (faceTexels texels a side at level 0);
// cot = 1 / tan(fov / 2). CubeFaceCoords gives the position of d as seen on
// a given face (d must point into its half-space).
int CubeFaceOf(const Vec3& d);
void CubeFaceCoords(int face, const Vec3& d, float cot, float& s, float& t);
void CubeFaceFromDirection(const Vec3& d, float cot, int faceTexels, int& face, float& s, float& t);

// Forgets the depth maps shadow() has loaded (call after rewriting one).
void ForgetShadowMaps();

}  // namespace shl::sl
