// meshrefine MESH -o OUT.obj|OUT.rib --triangles N: the examples' meshes of
// the thesis' sizes, made reproducibly from one model (the Stanford bunny):
// longest-edge splits on smooth edge curves to exactly N triangles, then an
// optional procedural displacement along the normals (raytrace/meshrefine.h).
// The same input and options give the same file, byte for byte.
// OUT.rib is a RIB archive of one PointsPolygons with "P" and "N", for
// ReadArchive in a scene. Its triangles keep OBJ's counter-clockwise
// outward winding; the normals are written too, so shading does not depend
// on the scene's Orientation.
#include <cinttypes>
#include <cstdio>
#include <string>

#include "raytrace/mesh.h"
#include "raytrace/meshrefine.h"
#include "tools/common/toolmain.h"
#include "util/filecheck.h"

using namespace shl;

namespace {

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// One PointsPolygons of triangles, written under a temporary name and renamed.
void WriteRibArchive(const TriangleMesh& mesh, const std::string& path, const std::string& comment) {
  const std::string tmp = path + ".tmp";
  FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw ToolError(path + ": cannot write");
  std::fprintf(f, "# %s\n# %zu triangles, %zu vertices\nPointsPolygons [", comment.c_str(), mesh.TriangleCount(),
               mesh.positions.size());
  for (size_t t = 0; t < mesh.TriangleCount(); ++t) std::fputs(t % 40 == 39 ? "3\n" : "3 ", f);
  std::fputs("]\n[", f);
  for (size_t i = 0; i < mesh.indices.size(); ++i)
    std::fprintf(f, i % 24 == 23 ? "%" PRIu32 "\n" : "%" PRIu32 " ", mesh.indices[i]);
  std::fputs("]\n\"P\" [", f);
  for (size_t i = 0; i < mesh.positions.size(); ++i)
    std::fprintf(f, "%.9g %.9g %.9g\n", mesh.positions[i].x, mesh.positions[i].y, mesh.positions[i].z);
  std::fputs("]\n\"N\" [", f);
  for (size_t i = 0; i < mesh.normals.size(); ++i)
    std::fprintf(f, "%.6g %.6g %.6g\n", mesh.normals[i].x, mesh.normals[i].y, mesh.normals[i].z);
  std::fputs("]\n", f);
  const bool ok = !std::ferror(f);
  if (std::fclose(f) != 0 || !ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw ToolError(path + ": write failed");
  }
}

}  // namespace

int main(int argc, char** argv) {
  Tool tool("meshrefine", "Refine a mesh to an exact triangle count (smooth edge splits) and displace it");
  std::string input, output;
  int64_t triangles = 0;
  DisplaceOptions displace;
  auto& app = tool.app();
  app.add_option("mesh", input, "OBJ or PLY mesh")->required();
  app.add_option("-o,--output", output, "output mesh: .obj, or .rib (a PointsPolygons archive)")->required();
  app.add_option("--triangles,-t", triangles, "triangle count of the result (at least the input's)")->required();
  app.add_option("--displace", displace.amplitude, "peak displacement along the normals, world units")
      ->capture_default_str()->check(NonNegative());
  app.add_option("--frequency", displace.frequency, "displacement features per world unit")
      ->capture_default_str()->check(Positive());
  app.add_option("--octaves", displace.octaves, "noise octaves")->capture_default_str()->check(InRange(1, 16));
  app.add_option("--seed", displace.seed, "noise seed")->capture_default_str();
  return tool.Run(argc, argv, [&] {
    const bool rib = EndsWith(output, ".rib");
    if (!rib && !EndsWith(output, ".obj")) throw UsageError("-o " + output + ": expected a .obj or .rib file");
    // About 100 bytes of working memory a triangle; refuse absurd counts first.
    if (triangles < 1 || triangles > 200000000)
      throw UsageError("--triangles " + std::to_string(triangles) + " is outside 1..200000000");
    Require(CheckNotSameFile(input, output));
    const TriangleMesh mesh = Require(LoadMesh(input));
    if (size_t(triangles) < mesh.TriangleCount())
      throw UsageError("--triangles " + std::to_string(triangles) + " is below the input's " +
                       std::to_string(mesh.TriangleCount()));
    TriangleMesh refined = Require(RefineToCount(mesh, size_t(triangles)));
    refined.normals.clear();  // the face normals of the refined surface, then displaced
    DisplaceAlongNormals(refined, displace);
    char what[256];
    std::snprintf(what, sizeof what, "meshrefine --triangles %lld --displace %g --frequency %g --octaves %d --seed %llu",
                  (long long)triangles, displace.amplitude, displace.frequency, displace.octaves,
                  (unsigned long long)displace.seed);
    if (rib)
      WriteRibArchive(refined, output, what);
    else
      Require(WriteObj(refined, output));
    tool.Summary("meshrefine: %zu -> %zu triangles, %zu vertices -> %s\n", mesh.TriangleCount(),
                 refined.TriangleCount(), refined.positions.size(), output.c_str());
    return 0;
  });
}
