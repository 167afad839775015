// occlusion(P, N, samples, "pointbased", 1, "filename", "cloud.ptc", ...)
// and indirectdiffuse(P, N, samples, "pointbased", 1, ...) in shrender:
// the shading host hands them here instead of tracing rays; the work is
// pointbased/'s (the baked cloud's disks drawn into a raster per point).
// P and N come in "current" (camera) space and go to world space, the
// space bake3d writes clouds in by default.
#pragma once

#include <string>
#include <vector>

#include "renderer/sl/vm.h"
#include "util/error.h"

namespace shl::reyes {

struct FrameShading;
struct Grid;

// True when the call's options hold "pointbased" with a nonzero value, or,
// without "pointbased", a non-empty "filename" (Aqsis' convention).
bool AsksPointBased(const std::vector<sl::NamedArg>& options);

// Options: "filename" (the cloud), "maxsolidangle" (default 0.05),
// "coneangle", "maxdist", "bias", "hitsides" ("both", "front", "back"),
// "environmentcolor" (indirectdiffuse: the colour where no disk is seen),
// "clamp" (accepted; overlapping disks are always resolved per pixel
// layer), "maxvariation" (default kDefaultMaxVariation: on a grid's n =
// nu x nv points, every other vertex is looked up and the points between
// take their neighbours' mean where those agree within it; 0 looks up
// every point; pointbased/gridshading.h); "samples" is not used. A
// missing or unreadable cloud, or no "filename": one warning, occlusion 0
// and no indirect light. grid: the shaded grid (every point is looked up
// when it is null, of another size than n, or under 3 points along u or v,
// as polygon meshes' and hit shading's grids are).
Status PointBasedService(const FrameShading& frame, const Grid* grid, const std::string& function, int n,
                         const uint8_t* mask, const std::vector<sl::NamedArg>& args,
                         const std::vector<sl::NamedArg>& options, float* out);
constexpr float kDefaultMaxVariation = 0.02f;

}  // namespace shl::reyes
