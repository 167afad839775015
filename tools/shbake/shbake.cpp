// shbake IN.ptc OUT.ptc: bakes SH visibility (or shadowed diffuse transfer)
// coefficients coeff_00.. and occlusion into a point cloud (see
// pipeline/bake.h for the method and the frame of the coefficients).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "raytrace/mesh.h"
#include "raytrace/scene.h"
#include "tools/common/toolmain.h"
#include "util/filecheck.h"
#include "pipeline/bake.h"
#include "pipeline/camera.h"
#include "pipeline/cloudio.h"
#include "util/parallel.h"
#include "util/progress.h"

using namespace shl;

int main(int argc, char** argv) {
  Tool tool("shbake", "Bake spherical-harmonic visibility / diffuse transfer into a point cloud");
  std::string input, output, distribution = "hammersley", transfer = "visibility", frame = "eye", shard;
  std::vector<std::string> occluders;
  BakeOptions o;
  DiskOptions disks;
  bool reference = false;
  auto& app = tool.app();
  app.add_option("input", input, "point cloud with normals (.ptc)")->required();
  app.add_option("output", output, "output point cloud (.ptc)")->required();
  app.add_option("--samples,-n", o.samples, "rays per point")->capture_default_str()->check(InRange(1, kBakeMaxSamples));
  app.add_option("--bands,-b", o.bands,
                 "SH bands, 1.." + std::to_string(kBakeMaxBands) + " (bands^2 coefficients coeff_00..coeff_99)")
      ->capture_default_str()
      ->check(InRange(1, kBakeMaxBands));
  app.add_option("--distribution", distribution, "hammersley | halton | stratified (or its alias jittered)")
      ->capture_default_str();
  app.add_flag("--hemisphere", o.hemisphere, "sample only the hemisphere the normal faces (default: full sphere)");
  app.add_option("--transfer", transfer, "visibility (shOcclusion) | diffuse (V max(n.w,0), Sloan PRT)")
      ->capture_default_str();
  app.add_option("--occluders", occluders,
                 "OBJ or PLY meshes that occlude (several allowed; default: the cloud's own points as disks)");
  app.add_option("--occluder-radius-scale", disks.radiusScale,
                 "disk occluders' radius as a multiple of each point's radius (default 1; clouds are usually "
                 "written with overlapping radii)")
      ->capture_default_str()
      ->check(Positive());
  app.add_option("--bias", o.bias, "ray start offset in world units (default: each point's radius)")
      ->check(NonNegative());
  app.add_option("--maxdist", o.maxDistance, "ignore occluders further than this")->check(Positive());
  app.add_option("--seed", o.seed, "sample pattern seed")->capture_default_str();
  app.add_option("--frame", frame, "coefficient frame: eye (the cloud's world2eye, as shRelight.sl) | world")
      ->capture_default_str();
  app.add_option("--shard", shard, "bake only shard i of N (i/N, contiguous ranges; merge with ptcmerge)");
  app.add_flag("--reference", reference,
               "brute-force Monte Carlo (independent random rays, single queries, double precision) for checks");
  return tool.Run(argc, argv, [&] {
    auto dist = ParseSampleDistribution(distribution);
    if (!dist) throw UsageError("--distribution: " + dist.message());
    o.distribution = *dist;
    o.transfer = RequireOption(ParseTransfer(transfer));
    o.frame = RequireOption(ParseBakeFrame(frame));
    RequireOption(o.Validate());
    if (!occluders.empty() && disks.radiusScale != 1.0f)
      throw UsageError("--occluder-radius-scale applies to the cloud's disks, not to --occluders meshes");
    int shardIndex = 0, shards = 1;
    if (!shard.empty()) RequireOption(ParseShard(shard, shardIndex, shards));
    Require(CheckNotSameFile(input, output));
    for (const std::string& f : occluders) Require(CheckNotSameFile(f, output));

    const auto t0 = std::chrono::steady_clock::now();
    PtcCloud cloud = Require(LoadPtc(input));
    if (cloud.size() == 0) throw ToolError(input + ": no points");
    BakePoints points{cloud.positions, cloud.normals, cloud.radii, FromPtcMatrix(cloud.header.world2eye)};
    Require(CheckBakeInput(points, input));
    Scene scene;
    if (occluders.empty()) {
      Require(AddCloudDisks(scene, cloud, input, disks));
    } else {
      for (const std::string& f : occluders) {
        TriangleMesh mesh = Require(LoadMesh(f));
        auto id = scene.AddMesh(mesh, f);
        if (!id) throw ToolError(id.message());
      }
    }
    Require(scene.Commit());
    const auto t1 = std::chrono::steady_clock::now();

    const PointRange range = Require(ShardRange(cloud.size(), shardIndex, shards));
    const size_t count = range.end - range.begin;
    const int nc = o.Coefficients();
    const int stride = nc + 1;  // coefficients then occlusion: the record the writer takes

    std::vector<OutputChannel> outs;
    for (int i = 0; i < nc; ++i) outs.push_back({PtcType::Float, CoefficientChannelName(i)});
    outs.push_back({PtcType::Float, "occlusion"});
    std::vector<int> kept;
    PtcHeader header = Require(MakeOutputHeader(cloud.header, outs, true, kept));
    CloudWriter writer = Require(CloudWriter::Create(output, cloud, header, kept));

    // Bake and write block by block: only one block of results is held
    // (17 MB at 16 coefficients). The bake orders each block's points along
    // a Morton curve, so a block of points in random order still bakes
    // coherently; results do not depend on the block size.
    constexpr size_t kBlock = size_t(1) << 18;
    std::vector<float> results(std::min(count, kBlock) * size_t(stride));
    double writeSeconds = 0;
    {
      ProgressBar bar("shbake", count);
      for (size_t b0 = range.begin; b0 < range.end; b0 += kBlock) {
        const size_t b1 = std::min(range.end, b0 + kBlock);
        if (reference) {
          ParallelFor(int64_t(b0), int64_t(b1), 1, [&](int64_t b, int64_t e) {
            std::vector<double> c(static_cast<size_t>(nc));
            for (int64_t p = b; p < e; ++p) {
              double occ = 0;
              Require(BakeReference(scene, cloud.positions[p], cloud.normals[p], cloud.radii[p], points.worldToEye,
                                    o, uint64_t(o.samples), o.seed * 0x9E3779B97F4A7C15ull + uint64_t(p), c, occ));
              float* rec = &results[size_t(p - int64_t(b0)) * size_t(stride)];
              for (int i = 0; i < nc; ++i) rec[i] = float(c[i]);
              rec[nc] = float(occ);
              bar.Update(1);
            }
          });
        } else {
          Require(Bake(scene, points, {b0, b1}, o, BakeOutput{results.data(), results.data() + nc, size_t(stride)},
                       &bar));
        }
        const auto w0 = std::chrono::steady_clock::now();
        Require(writer.Write(b0, b1, results, stride));
        writeSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      }
    }
    const auto t2 = std::chrono::steady_clock::now();
    Require(writer.Finish());
    const auto t3 = std::chrono::steady_clock::now();
    auto s = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    const double write = writeSeconds + s(t2, t3);
    const double bake = s(t1, t2) - writeSeconds;
    // "points 0..5152 of 15461 (shard 0/3)" for a shard, "15461 points" for the whole cloud.
    const std::string which = shards > 1 ? "points " + std::to_string(range.begin) + ".." +
                                               std::to_string(range.end) + " of " + std::to_string(cloud.size()) +
                                               " (shard " + std::to_string(shardIndex) + "/" +
                                               std::to_string(shards) + ")"
                                         : std::to_string(count) + " points";
    tool.Summary("shbake: %s, %d rays each, %d coefficients, %s occluders (%zu triangles, %zu disks, BVH %.1f MiB)\n",
                 which.c_str(), o.samples, nc, occluders.empty() ? "disk" : "mesh", scene.TriangleCount(),
                 scene.DiskCount(), double(scene.MemoryBytes()) / (1 << 20));
    tool.Summary("shbake: load+BVH %.2f s, bake %.2f s (%s points/s, %s rays/s, %d threads), write %.2f s\n",
                 s(t0, t1), bake, HumanCount(double(count) / bake).c_str(),
                 HumanCount(double(count) * o.samples / bake).c_str(), MaxThreads(), write);
    return 0;
  });
}
