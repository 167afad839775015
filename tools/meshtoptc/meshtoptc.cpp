// meshtoptc MESH... -o OUT.ptc: a point cloud from meshes for users without
// a bake pass: blue-noise samples with interpolated normals, a radius from
// the spacing, Morton-sorted, with an optional bake camera (thesis fig. 4.2).
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <unistd.h>

#include "ptc/ptcfile.h"
#include "raytrace/mesh.h"
#include "raytrace/surfacesample.h"
#include "tools/common/toolmain.h"
#include "util/filecheck.h"
#include "pipeline/camera.h"

using namespace shl;

int main(int argc, char** argv) {
  Tool tool("meshtoptc", "Sample meshes into a point cloud (.ptc) with normals and radii");
  std::vector<std::string> meshes;
  std::string output, from, at, up = "0,1,0", resolution = "640x480";
  int64_t points = 0;  // signed: CLI11 would wrap "-5" into a huge unsigned count
  double spacing = 0;
  uint64_t seed = 1;
  float overlap = 1.5f, fov = 45, margin = 0;
  int subdivide = 0;
  bool cull = false;
  auto& app = tool.app();
  app.add_option("meshes", meshes, "OBJ or PLY meshes (merged)")->required();
  app.add_option("-o,--output", output, "output point cloud")->required();
  auto* pointsOpt = app.add_option("--points,-n", points, "number of points");
  auto* spacingOpt = app.add_option("--spacing", spacing, "mean distance between points (points = area / spacing^2)");
  pointsOpt->excludes(spacingOpt);
  app.add_option("--seed", seed, "sampling seed")->capture_default_str();
  app.add_option("--overlap", overlap, "disk radius as a multiple of the spacing radius sqrt(A/(pi n))")
      ->capture_default_str();
  app.add_option("--subdivide", subdivide, "split every triangle into 4, this many times, before sampling");
  auto* fromOpt = app.add_option("--lookfrom", from, "bake camera position x,y,z");
  auto* atOpt = app.add_option("--lookat", at, "bake camera target x,y,z");
  fromOpt->needs(atOpt);
  atOpt->needs(fromOpt);
  app.add_option("--up", up, "bake camera up vector")->capture_default_str();
  app.add_option("--fov", fov, "bake camera field of view in degrees (shorter image side)")->capture_default_str();
  app.add_option("--resolution", resolution, "bake camera image size WxH")->capture_default_str();
  app.add_flag("--cull", cull, "keep only points inside the bake camera's frustum");
  app.add_option("--cull-margin", margin, "widen the culling frustum by this much NDC on each side")
      ->capture_default_str()->check(Finite());
  return tool.Run(argc, argv, [&] {
    if (points < 0 || points > 4000000000ll)
      throw UsageError("--points " + std::to_string(points) + " is outside 1..4000000000");
    if (!points && !(spacing > 0)) throw UsageError("give --points N or --spacing S (> 0)");
    if (subdivide < 0 || subdivide > 8) throw UsageError("--subdivide must be in 0..8");
    if (!(overlap > 0)) throw UsageError("--overlap must be positive");
    const bool camera = !from.empty();
    if (cull && !camera) throw UsageError("--cull needs a bake camera (--lookfrom and --lookat)");
    BakeCamera cam;
    PtcCamera view;
    if (camera) {
      cam.from = RequireOption(ParseVec3(from, "--lookfrom"));
      cam.at = RequireOption(ParseVec3(at, "--lookat"));
      cam.up = RequireOption(ParseVec3(up, "--up"));
      cam.fovDegrees = fov;
      const auto res = RequireOption(ParseResolution(resolution, "--resolution"));
      cam.width = res[0], cam.height = res[1];
      RequireOption(cam.Validate());
      view = cam.Camera();
    }
    for (const std::string& m : meshes) Require(CheckNotSameFile(m, output));
    TriangleMesh mesh;
    for (const std::string& m : meshes) {
      const TriangleMesh part = Require(LoadMesh(m));
      if (!(SurfaceArea(part) > 0)) throw ToolError(m + ": mesh has no surface area (every triangle is degenerate)");
      mesh.Append(part);
    }
    if (subdivide) mesh = Subdivide(mesh, subdivide);
    const double area = SurfaceArea(mesh);
    if (!points) {
      const double n = area / (spacing * spacing);
      if (!(n >= 1) || n > 4e9) throw UsageError("--spacing gives " + FormatNumber(n) + " points (1..4e9)");
      points = int64_t(n + 0.5);
    }
    // Refuse before allocating what the machine cannot hold (the placement
    // would otherwise grow until the kernel kills it).
    const uint64_t need = SampleSurfaceBytes(uint64_t(points));
    const uint64_t have = uint64_t(sysconf(_SC_PHYS_PAGES)) * uint64_t(sysconf(_SC_PAGE_SIZE));
    if (need > have) {
      char why[200];
      std::snprintf(why, sizeof why, "%lld points need about %.1f GB of memory (%llu bytes a point); this machine has %.1f GB",
                    (long long)points, double(need) / 1e9, (unsigned long long)(need / uint64_t(points)),
                    double(have) / 1e9);
      throw ToolError(why);
    }
    std::vector<SurfaceSample> samples = Require(SampleSurface(mesh, uint64_t(points), seed, overlap));
    if (cull) {
      std::erase_if(samples, [&](const SurfaceSample& s) { return !view.Sees(DVec3(s.position), margin); });
      if (samples.empty()) throw ToolError("no point is inside the bake camera's frustum");
    }
    MortonSort(samples);
    PtcHeader header;
    if (camera) view.ToHeader(header);
    auto writer = PtcWriter::Create(output, header);
    if (!writer) throw ToolError(writer.message());
    for (const SurfaceSample& s : samples) Require(writer->WritePoint(&s.position.x, &s.normal.x, s.radius, nullptr));
    Require(writer->Finish());
    tool.Summary("meshtoptc: %zu triangles, area %.6g, %zu points (radius %.4g)%s -> %s\n", mesh.TriangleCount(),
                 area, samples.size(), samples.empty() ? 0.0 : double(samples[0].radius),
                 cull ? " after frustum culling" : "", output.c_str());
    return 0;
  });
}
