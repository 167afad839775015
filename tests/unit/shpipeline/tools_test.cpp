// The tools as a user runs them: exit codes, one-line errors, no partial
// output, shards that merge into the one-machine file byte for byte.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "ptc/ptcfile.h"
#include "shadeops/sh/envmap.h"
#include "tests/unit/scratch.h"
#include "util/imageio.h"

namespace shl {
namespace {

namespace fs = std::filesystem;

const std::string kBin = SHL_BINARY_DIR "/tools/";

// One folder per process: several builds may run these tests at once.
std::string Dir() { return shl::test::ProcessScratchDir("shpipeline"); }

struct RunResult {
  int code;
  std::string err;
};

RunResult Exec(const std::string& args) {
  const std::string errFile = Dir() + "stderr.txt";
  const int status = std::system((args + " >/dev/null 2>" + errFile).c_str());
  std::ifstream in(errFile);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A small scene: a box-ish open mesh (ground and a wall) as OBJ.
std::string SceneObj() {
  const std::string path = Dir() + "scene.obj";
  std::ofstream(path) << "v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\n"
                         "v -2 0 0\nv 2 0 0\nv 2 2 0\nv -2 2 0\n"
                         "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\n";
  return path;
}

std::string MakeCloud(int points = 700) {
  const std::string out = Dir() + "cloud.ptc";
  const RunResult r = Exec(kBin + "meshtoptc/meshtoptc -q " + SceneObj() + " -o " + out + " --points " +
                     std::to_string(points) + " --lookfrom 0,3,6 --lookat 0,0.5,0 --resolution 320x240");
  EXPECT_EQ(r.code, 0) << r.err;
  return out;
}

TEST(Tools, MeshToPtcWritesCameraMortonSortedPointsAndCulls) {
  const std::string cloud = MakeCloud();
  auto c = LoadPtc(cloud);
  ASSERT_TRUE(c) << c.message();
  EXPECT_EQ(c->size(), 700u);
  EXPECT_EQ(c->header.format[0], 320.0f);
  EXPECT_EQ(c->header.format[1], 240.0f);
  EXPECT_NE(c->header.world2eye, PtcHeader::Identity());
  for (size_t i = 0; i < c->size(); ++i) ASSERT_NEAR(glm::length(c->normals[i]), 1.0f, 1e-3f);
  // Culling to a camera that sees only part of the scene keeps fewer points.
  const std::string culled = Dir() + "culled.ptc";
  RunResult r = Exec(kBin + "meshtoptc/meshtoptc -q " + SceneObj() + " -o " + culled +
               " --points 700 --lookfrom 1.5,4,0.01 --lookat 1.5,0,0 --up 0,0,-1 --fov 30 --cull");
  ASSERT_EQ(r.code, 0) << r.err;
  auto k = LoadPtc(culled);
  ASSERT_TRUE(k);
  EXPECT_GT(k->size(), 10u);
  EXPECT_LT(k->size(), 350u);
  for (const Vec3& p : k->positions) EXPECT_GT(p.x, 0.0f);
  r = Exec(kBin + "meshtoptc/meshtoptc " + SceneObj() + " -o " + culled + " --points 10 --cull");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--cull needs a bake camera"), std::string::npos) << r.err;
}

double MeanOcclusion(const std::string& path) {
  auto c = LoadPtc(path);
  EXPECT_TRUE(c) << c.message();
  const int k = c->ChannelIndex("occlusion");
  EXPECT_GE(k, 0);
  double sum = 0;
  for (float v : c->channels[size_t(k)]) sum += v;
  return sum / double(c->size());
}

TEST(Tools, MeshToPtcDisksOccludeLikeTheMesh) {
  // Two 4 x 4 planes facing each other 1 apart: the bake's default disk
  // occluders (the cloud's own points) must block about as many rays as the
  // mesh. Independently placed points left 10.5% of each plane uncovered
  // and gave 0.200 against the mesh's 0.222; blue-noise points give 0.229
  // (a little high: disks reach past the planes' edges).
  const std::string obj = Dir() + "sandwich.obj";
  std::ofstream(obj) << "v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\nv -2 1 -2\nv 2 1 -2\nv 2 1 2\nv -2 1 2\n"
                        "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\n";
  const std::string cloud = Dir() + "sandwich.ptc", disks = Dir() + "disks.ptc", mesh = Dir() + "mesh.ptc";
  RunResult r = Exec(kBin + "meshtoptc/meshtoptc -q " + obj + " -o " + cloud + " --points 3000");
  ASSERT_EQ(r.code, 0) << r.err;
  r = Exec(kBin + "shbake/shbake -q " + cloud + " " + disks + " --samples 128 --threads 2");
  ASSERT_EQ(r.code, 0) << r.err;
  r = Exec(kBin + "shbake/shbake -q " + cloud + " " + mesh + " --samples 128 --threads 2 --occluders " + obj);
  ASSERT_EQ(r.code, 0) << r.err;
  const double fromMesh = MeanOcclusion(mesh);
  EXPECT_NEAR(fromMesh, 0.222, 0.01);
  EXPECT_NEAR(MeanOcclusion(disks), fromMesh, 0.012);
}

TEST(Tools, MeshToPtcRefusesMorePointsThanMemoryHolds) {
  // 4e9 points (the top of --points' range) need 1.28 TB: refused with the
  // figure before anything is allocated, and no output is written.
  const std::string out = Dir() + "huge.ptc";
  const RunResult r = Exec(kBin + "meshtoptc/meshtoptc " + SceneObj() + " -o " + out + " --points 4000000000");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("4000000000 points need about 1280.0 GB of memory (320 bytes a point); this machine has"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// Peak resident memory (KB) of a shell command and everything it ran.
long PeakKb(const std::string& cmd) {
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", (cmd + " >/dev/null 2>&1").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  struct rusage usage {};
  if (wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
  return usage.ru_maxrss;
}

TEST(Tools, PtcViewLargeImagesStayWithinTheirMemoryFigure) {
  // ptcview documents about 64 bytes a pixel (4.3 GB at its 8192 x 8192
  // limit; 16384 x 16384 used to take 25 GB). A 2048 x 1024 image of a tiny
  // cloud needs at most 72 bytes a pixel more than a 16 x 8 one.
  const std::string cloud = MakeCloud();
  const std::string baked = Dir() + "baked.ptc";
  ASSERT_EQ(Exec(kBin + "shbake/shbake -q " + cloud + " " + baked + " --samples 8").code, 0);
  const std::string viewBaked = kBin + "ptcview/ptcview -q " + baked + " -c coeff_00 -o " + Dir() + "big.png --size ";
  const long small = PeakKb(viewBaked + "16x8"), large = PeakKb(viewBaked + "2048x1024");
  ASSERT_GT(small, 0);
  ASSERT_GT(large, small);
  EXPECT_LT(double(large - small) * 1024, 72.0 * 2048 * 1024) << small << " KB, then " << large << " KB";
}

TEST(Tools, ShardsMergeIntoTheOneMachineFileByteForByte) {
  const std::string cloud = MakeCloud();
  const std::string whole = Dir() + "whole.ptc";
  RunResult r = Exec(kBin + "shbake/shbake -q " + cloud + " " + whole + " --samples 64 --threads 2");
  ASSERT_EQ(r.code, 0) << r.err;
  // Merge three shards with the ptc library (what ptcmerge does).
  PtcHeader header;
  std::vector<std::string> parts;
  for (int s = 0; s < 3; ++s) {
    parts.push_back(Dir() + "part" + std::to_string(s) + ".ptc");
    r = Exec(kBin + "shbake/shbake -q " + cloud + " " + parts.back() + " --samples 64 --threads 1 --shard " +
             std::to_string(s) + "/3");
    ASSERT_EQ(r.code, 0) << r.err;
  }
  auto first = PtcReader::Open(parts[0]);
  ASSERT_TRUE(first);
  const std::string merged = Dir() + "merged.ptc";
  auto writer = PtcWriter::Create(merged, first->header());
  ASSERT_TRUE(writer);
  size_t total = 0;
  for (const std::string& part : parts) {
    auto reader = PtcReader::Open(part);
    ASSERT_TRUE(reader) << reader.message();
    std::vector<float> data(size_t(reader->header().datasize));
    float p[3], n[3], radius;
    for (;;) {
      auto more = reader->ReadPoint(p, n, &radius, data.data());
      ASSERT_TRUE(more) << more.message();
      if (!*more) break;
      ASSERT_TRUE(writer->WritePoint(p, n, radius, data.data()).ok());
      ++total;
    }
  }
  ASSERT_TRUE(writer->Finish().ok());
  EXPECT_EQ(total, 700u);
  EXPECT_EQ(Slurp(merged), Slurp(whole));
  // The whole bake has the channels the thesis' shaders read.
  auto c = LoadPtc(whole);
  ASSERT_TRUE(c);
  EXPECT_GE(c->ChannelIndex("coeff_00"), 0);
  EXPECT_GE(c->ChannelIndex("coeff_15"), 0);
  EXPECT_LT(c->ChannelIndex("coeff_16"), 0);
  EXPECT_GE(c->ChannelIndex("occlusion"), 0);
}

TEST(Tools, RelightWritesUnoccludedAndIrradiance) {
  const std::string cloud = MakeCloud(300);
  const std::string baked = Dir() + "diffuse.ptc";
  // An occluder out of reach (maxdist): shadowed diffuse transfer = the
  // clamped cosine lobe.
  const std::string far = Dir() + "far.obj";
  std::ofstream(far) << "v 0 100 0\nv 1 100 0\nv 0 100 1\nf 1 2 3\n";
  RunResult r = Exec(kBin + "shbake/shbake -q " + cloud + " " + baked + " --occluders " + far +
                     " --samples 1024 --transfer diffuse --maxdist 10");
  ASSERT_EQ(r.code, 0) << r.err;
  // A constant white environment gives irradiance pi on every point.
  Image white;
  white.width = 64, white.height = 32, white.channels = 3;
  white.pixels.assign(64 * 32 * 3, 1.0f);
  const std::string map = Dir() + "white.exr";
  ASSERT_TRUE(WriteImage(map, white).ok());
  const std::string lit = Dir() + "lit.ptc";
  r = Exec(kBin + "shrelight/shrelight -q " + baked + " " + lit + " --light env:" + map + ":30 --light dir:0,1,0:2");
  ASSERT_EQ(r.code, 0) << r.err;
  // The same white light as shenv's JSON (1 band: L_00 = 2 sqrt(pi)).
  const std::string json = Dir() + "white.json";
  std::ofstream(json) << "{\"bands\":1,\"coefficients\":[\n[3.5449077,3.5449077,3.5449077]\n]}\n";
  const std::string litJson = Dir() + "litjson.ptc";
  r = Exec(kBin + "shrelight/shrelight -q " + baked + " " + litJson + " --light sh:" + json);
  ASSERT_EQ(r.code, 0) << r.err;
  auto cj = LoadPtc(litJson);
  ASSERT_TRUE(cj) << cj.message();
  ASSERT_EQ(cj->header.variables.size(), 1u);
  for (size_t i = 0; i < cj->size(); ++i) ASSERT_NEAR(cj->channels[0][3 * i + 1], kPi, 0.03) << i;
  auto c = LoadPtc(lit);
  ASSERT_TRUE(c) << c.message();
  const int irr = c->ChannelIndex("irradiance"), un = c->ChannelIndex("unoccluded");
  ASSERT_GE(irr, 0);
  ASSERT_GE(un, 0);
  for (size_t i = 0; i < c->size(); ++i) {
    ASSERT_NEAR(c->channels[irr][3 * i], kPi, 0.03) << i;
    // The distant light from +y: 2 max(n.y, 0), n = +y (ground) or +z (wall);
    // 4 bands of the clamped cosine ring a little.
    const float expect = c->normals[i].y > 0.5f ? 2.0f : 0.0f;
    ASSERT_NEAR(c->channels[un][i], expect, 0.25) << i;
  }
}

// The hybrid (--trace-sun): the map's sun is taken out of the SH and ray
// traced. On the scene's ground (y = 0) and wall (z = 0, facing +z) under a
// constant sky plus a sun from (0, 1, -1), the traced run minus the sky-only
// run is the sun's irradiance I cos 45 on the ground in front of the wall
// (z < 0), zero in its shadow (z > 0) and zero on the wall (facing away).
TEST(Tools, RelightTracedSunCastsTheWallsShadow) {
  const std::string cloud = MakeCloud(600), baked = Dir() + "sunbake.ptc";
  RunResult r = Exec(kBin + "shbake/shbake -q " + cloud + " " + baked + " --occluders " + SceneObj() +
                     " --samples 256 --transfer diffuse --bands 3");
  ASSERT_EQ(r.code, 0) << r.err;
  // Thesis layout, map up = world y: world (0, 1, -1) is map (0, 0.71, 0.71),
  // theta 45 and phi 90 degrees: texel (64, 32) of 256 x 128, whose centre is
  // half a texel further (so the sun leans 0.7 degrees: the margins below).
  Image map(256, 128, 3, 0.2f), sky = map;
  double sun = 0;
  for (int y = 31; y <= 33; ++y)
    for (int x = 63; x <= 65; ++x) {
      float* p = map.At(x, y);
      p[0] = p[1] = p[2] = 1000;
      sun += (1000 - 0.2) * LatLongTexelSolidAngle(y, 256, 128);
    }
  // The sun's height: world y is map z = cos(theta) at the texel's centre.
  const double cosine = LatLongDirection(64.5, 32.5, 256, 128).z;
  const std::string sunMap = Dir() + "sun.exr", skyMap = Dir() + "sky.exr";
  ASSERT_TRUE(WriteImage(sunMap, map).ok());
  ASSERT_TRUE(WriteImage(skyMap, sky).ok());
  const std::string traced = Dir() + "traced.ptc", skyOnly = Dir() + "skyonly.ptc";
  const std::string common = " --map-up y --frame eye";
  r = Exec(kBin + "shrelight/shrelight -q " + baked + " " + traced + " --light env:" + sunMap + common +
           " --trace-sun --occluders " + SceneObj());
  ASSERT_EQ(r.code, 0) << r.err;
  r = Exec(kBin + "shrelight/shrelight -q " + baked + " " + skyOnly + " --light env:" + skyMap + common);
  ASSERT_EQ(r.code, 0) << r.err;
  auto a = LoadPtc(traced), b = LoadPtc(skyOnly);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->size(), b->size());
  int front = 0, shadowed = 0;
  for (size_t i = 0; i < a->size(); ++i) {
    const double d = a->channels[0][3 * i + 1] - b->channels[0][3 * i + 1];
    const Vec3 p = a->positions[i];
    if (a->normals[i].y > 0.5f && p.z < -0.1f) {
      ASSERT_NEAR(d, sun * cosine, 0.002 * sun) << "lit ground point " << i;
      ++front;
    } else if (a->normals[i].y > 0.5f && p.z > 0.3f && p.z < 1.9f && std::abs(p.x) < 1.9f) {
      ASSERT_NEAR(d, 0, 1e-4) << "shadowed ground point " << i;
      ++shadowed;
    } else if (a->normals[i].z > 0.5f) {
      ASSERT_NEAR(d, 0, 1e-4) << "wall point " << i;
    }
  }
  EXPECT_GT(front, 20);
  EXPECT_GT(shadowed, 20);
  // The two options go together.
  r = Exec(kBin + "shrelight/shrelight -q " + baked + " " + traced + " --light env:" + sunMap + " --trace-sun");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--trace-sun and --occluders"), std::string::npos) << r.err;
}

// ptcview --cull-backfacing: of two disks on the axis of the camera, the
// nearer one faces away (value 1), the farther one faces the camera (0.25).
TEST(Tools, PtcViewCullsBackfacingDisks) {
  const std::string path = Dir() + "twodisks.ptc";
  {
    PtcHeader h;
    ASSERT_TRUE(h.AddVariable(PtcType::Float, "value").ok());
    auto w = PtcWriter::Create(path, h);
    ASSERT_TRUE(w);
    const float near[3] = {0, 0, 1}, away[3] = {0, 0, 1}, far[3] = {0, 0, 2}, facing[3] = {0, 0, -1};
    const float one = 1, quarter = 0.25f;
    ASSERT_TRUE(w->WritePoint(near, away, 0.5f, &one).ok());
    ASSERT_TRUE(w->WritePoint(far, facing, 0.5f, &quarter).ok());
    ASSERT_TRUE(w->Finish().ok());
  }
  for (const bool cull : {false, true}) {
    const std::string out = Dir() + (cull ? "culled.exr" : "all.exr");
    const RunResult r = Exec(kBin + "ptcview/ptcview -q " + path + " -c value --range 0,1 -o " + out +
                             " --look-from 0,0,-5 --look-at 0,0,0 --fov 10 --size 16x16" +
                             (cull ? " --cull-backfacing" : ""));
    ASSERT_EQ(r.code, 0) << r.err;
    auto img = ReadImage(out);
    ASSERT_TRUE(img) << img.message();
    // Scalars are shown through the colormap over --range.
    const Vec3 expect = Colormap(cull ? 0.25f : 1.0f);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(img->At(8, 8)[k], expect[k], 0.01f) << (cull ? "culled" : "all");
  }
}

// The same lat-long map must light the cloud from the same directions whether
// shrelight projects it (env:) or reads shenv's projection (sh:), for both
// layouts and both up axes.
TEST(Tools, RelightEnvMatchesShenvJsonForEveryLayoutAndUp) {
  const std::string cloud = MakeCloud(200);
  const std::string baked = Dir() + "envdiffuse.ptc";
  RunResult r = Exec(kBin + "shbake/shbake -q " + cloud + " " + baked + " --samples 256 --transfer diffuse --bands 3");
  ASSERT_EQ(r.code, 0) << r.err;
  // An asymmetric map: one bright patch off every axis, a dim rest.
  Image map;
  map.width = 64, map.height = 32, map.channels = 3;
  map.pixels.assign(64 * 32 * 3, 0.05f);
  for (int y = 8; y < 12; ++y)
    for (int x = 10; x < 16; ++x) map.At(x, y)[0] = map.At(x, y)[1] = map.At(x, y)[2] = 20.0f;
  const std::string mapPath = Dir() + "patch.exr";
  ASSERT_TRUE(WriteImage(mapPath, map).ok());
  for (const std::string layout : {"thesis", "blender"}) {
    const std::string json = Dir() + "patch_" + layout + ".json";
    r = Exec(kBin + "shenv/shenv -q " + mapPath + " -b 3 --layout " + layout + " -o " + json);
    ASSERT_EQ(r.code, 0) << r.err;
    for (const std::string up : {"z", "y"}) {
      const std::string a = Dir() + "env_a.ptc", b = Dir() + "env_b.ptc";
      r = Exec(kBin + "shrelight/shrelight -q " + baked + " " + a + " --light env:" + mapPath + " --layout " + layout +
               " --map-up " + up);
      ASSERT_EQ(r.code, 0) << r.err;
      r = Exec(kBin + "shrelight/shrelight -q " + baked + " " + b + " --light sh:" + json + " --map-up " + up);
      ASSERT_EQ(r.code, 0) << r.err;
      auto ca = LoadPtc(a), cb = LoadPtc(b);
      ASSERT_TRUE(ca && cb);
      ASSERT_EQ(ca->size(), cb->size());
      for (size_t i = 0; i < ca->size(); ++i)
        for (int k = 0; k < 3; ++k)
          ASSERT_NEAR(ca->channels[0][3 * i + k], cb->channels[0][3 * i + k], 1e-3f)
              << layout << " " << up << " point " << i;
    }
  }
  // shenv: an image output that cannot be written leaves no JSON behind.
  const std::string never = Dir() + "never.json";
  fs::remove(never);
  r = Exec(kBin + "shenv/shenv -q " + mapPath + " -o " + never + " --irradiance /nonexistent/dir/irr.exr");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/dir/irr.exr"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(never));
  // The two layouts are not the same lighting (mirror images; turned by 90
  // degrees the mirror flips y, which the ground's normals see).
  const std::string t = Dir() + "env_t.ptc", bl = Dir() + "env_bl.ptc";
  ASSERT_EQ(Exec(kBin + "shrelight/shrelight -q " + baked + " " + t + " --light env:" + mapPath + ":90").code, 0);
  ASSERT_EQ(Exec(kBin + "shrelight/shrelight -q " + baked + " " + bl + " --light env:" + mapPath + ":90 --layout blender").code,
            0);
  auto ct = LoadPtc(t), cbl = LoadPtc(bl);
  ASSERT_TRUE(ct && cbl);
  double diff = 0;
  for (size_t i = 0; i < ct->size(); ++i) diff = std::max(diff, double(std::abs(ct->channels[0][3 * i] - cbl->channels[0][3 * i])));
  EXPECT_GT(diff, 0.1);
}

// Numbers that are not finite, or whose results leave the float range: one
// line naming the file, exit 1, nothing written (issue 11).
TEST(Tools, NonFiniteNumbersFailNamingTheFile) {
  const std::string out = Dir() + "never.out";
  auto expectFailure = [&](const std::string& cmd, const std::string& message) {
    fs::remove(out);
    const RunResult r = Exec(cmd);
    EXPECT_EQ(r.code, 1) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << cmd << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << cmd;
  };
  // A map of 3e38 (finite) used to give inf in shenv's JSON and 200 of 200
  // non-finite irradiance values in shrelight.
  const std::string map = Dir() + "huge.pfm";
  {
    std::ofstream pfm(map, std::ios::binary);
    pfm << "PF\n16 8\n-1.0\n";
    const std::vector<float> pixels(16 * 8 * 3, 3e38f);
    pfm.write(reinterpret_cast<const char*>(pixels.data()), std::streamsize(pixels.size() * sizeof(float)));
  }
  const std::string tooLarge = map + ": the map's values are too large: SH coefficient 0 (r) is 1.06";
  expectFailure(kBin + "shenv/shenv -q " + map + " -o " + out, tooLarge);
  const RunResult toStdout = Exec(kBin + "shenv/shenv -q " + map + " > " + out);
  EXPECT_EQ(toStdout.code, 1);
  EXPECT_EQ(Slurp(out), "") << "no JSON on stdout";
  // 5e37 projects, but its irradiance (pi L00) is beyond float.
  const std::string bright = Dir() + "bright.pfm";
  {
    std::ofstream pfm(bright, std::ios::binary);
    pfm << "PF\n16 8\n-1.0\n";
    const std::vector<float> pixels(16 * 8 * 3, 5e37f);
    pfm.write(reinterpret_cast<const char*>(pixels.data()), std::streamsize(pixels.size() * sizeof(float)));
  }
  ASSERT_EQ(Exec(kBin + "shenv/shenv -q " + bright + " -o " + Dir() + "bright.json").code, 0);
  expectFailure(kBin + "shenv/shenv -q " + bright + " -o " + out + " --irradiance " + Dir() + "irr.exr",
                bright + ": the irradiance is too large: SH coefficient 0 (r) is 5.5");
  EXPECT_FALSE(fs::exists(Dir() + "irr.exr"));

  const std::string cloud = MakeCloud(100);
  const std::string baked = Dir() + "nonfinite_baked.ptc";
  ASSERT_EQ(Exec(kBin + "shbake/shbake -q " + cloud + " " + baked + " --samples 16 --bands 2").code, 0);
  const std::string shrelight = kBin + "shrelight/shrelight -q " + baked + " " + out;
  expectFailure(shrelight + " --light env:" + map, tooLarge);
  const std::string json = Dir() + "huge.json";
  std::ofstream(json) << "{\"bands\":1,\"coefficients\":[[1,2,3e39]]}";
  expectFailure(shrelight + " --light sh:" + json, json + ": byte 32: number beyond the float range");
  // Coefficients that fit, but a relit value that does not (sums of 3e38).
  std::ofstream(json) << "{\"bands\":1,\"coefficients\":[[1,3.4e38,1]]}";
  expectFailure(shrelight + " --light sh:" + json + " --light sh:" + json + " --light sh:" + json + " --light sh:" + json,
                "SH coefficient 0 of the summed lights in the bake frame is beyond the float range");

  // OBJ vertices that are not finite were read as 0 and their triangle dropped.
  for (const std::string bad : {"nan", "inf"}) {
    const std::string obj = Dir() + bad + ".obj";
    std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv " << bad << " 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n";
    expectFailure(kBin + "meshtoptc/meshtoptc -q " + obj + " -o " + out + " --points 10", obj + ":3: vertex is not finite");
    expectFailure(kBin + "shbake/shbake -q " + cloud + " " + out + " --occluders " + obj,
                  obj + ":3: vertex is not finite");
  }
  // A mesh of degenerate triangles names its file.
  const std::string flat = Dir() + "flat.obj";
  std::ofstream(flat) << "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n";
  expectFailure(kBin + "meshtoptc/meshtoptc -q " + SceneObj() + " " + flat + " -o " + out + " --points 10",
                flat + ": mesh has no surface area");
}

TEST(Tools, BadInputFailsWithOneLineAndNoOutput) {
  const std::string cloud = MakeCloud(100);
  const std::string out = Dir() + "never.ptc";
  fs::remove(out);
  auto expectFailure = [&](const std::string& cmd, const std::string& needle) {
    const RunResult r = Exec(cmd);
    EXPECT_NE(r.code, 0) << cmd;
    EXPECT_NE(r.err.find(needle), std::string::npos) << cmd << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << cmd;
  };
  const std::string shbake = kBin + "shbake/shbake -q ";
  expectFailure(shbake + cloud + " " + out + " --shard 3/3", "shard index must be in 0..2");
  expectFailure(shbake + cloud + " " + out + " --shard x", "expected i/N");
  expectFailure(shbake + cloud + " " + out + " --occluders /nonexistent.obj", "/nonexistent.obj: cannot open");
  expectFailure(shbake + cloud + " " + out + " --distribution sobol", "sobol");
  expectFailure(shbake + cloud + " " + out + " --bands 11", "--bands: expected a number in 1..10, got '11'");
  expectFailure(shbake + "/nonexistent.ptc " + out, "/nonexistent.ptc");
  expectFailure(shbake + cloud + " " + out + " --occluder-radius-scale 0", "--occluder-radius-scale: expected a positive number");
  expectFailure(shbake + cloud + " " + out + " --occluder-radius-scale 0.5 --occluders " + Dir() + "scene.obj",
                "applies to the cloud's disks");
  // A cloud without normals.
  const std::string flat = Dir() + "nonormals.ptc";
  {
    auto w = PtcWriter::Create(flat, PtcHeader());
    ASSERT_TRUE(w);
    const float p[3] = {0, 0, 0}, q[3] = {1, 0, 0}, n[3] = {0, 0, 1};
    ASSERT_TRUE(w->WritePoint(p, n, 0.1f, nullptr).ok());
    ASSERT_TRUE(w->WritePoint(q, nullptr, 0.1f, nullptr).ok());
    ASSERT_TRUE(w->Finish().ok());
  }
  expectFailure(shbake + flat + " " + out, "point 1: zero normal");
  // shrelight: bad light syntax, a cloud without coefficients, a missing map.
  const std::string shrelight = kBin + "shrelight/shrelight -q ";
  expectFailure(shrelight + cloud + " " + out + " --light dir:1,2", "--light 'dir:1,2'");
  expectFailure(shrelight + cloud + " " + out + " --light spot:1,2,3", "unknown light kind 'spot'");
  expectFailure(shrelight + cloud + " " + out + " --light dir:0,1,0", "no coeff_00 channel");
  const std::string baked = Dir() + "b.ptc";
  ASSERT_EQ(Exec(shbake + cloud + " " + baked + " --samples 16").code, 0);
  expectFailure(shrelight + baked + " " + out + " --light env:/nonexistent.exr", "/nonexistent.exr");
  const std::string badJson = Dir() + "bad.json";
  std::ofstream(badJson) << "{\"bands\":2,\"coefficients\":[[1,2,3],[4,5]]}";
  expectFailure(shrelight + baked + " " + out + " --light sh:" + badJson, badJson + ": byte ");
  std::ofstream(badJson) << "{\"bands\":2,\"coefficients\":[[1,2,3]]}";
  expectFailure(shrelight + baked + " " + out + " --light sh:" + badJson, "1 coefficients for 2 bands");
  expectFailure(shrelight + baked + " " + out + " --light dir:0,1,0 --bands 5", "--bands 5");
  // A truncated cloud.
  const std::string cut = Dir() + "cut.ptc";
  {
    std::string bytes = Slurp(baked);
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - 7);
  }
  expectFailure(shrelight + cut + " " + out + " --light dir:0,1,0", cut);
  // meshtoptc: a bad mesh.
  const std::string bad = Dir() + "bad.obj";
  std::ofstream(bad) << "v 0 0 0\nv 1 0 0\nf 1 2 3\n";
  expectFailure(kBin + "meshtoptc/meshtoptc -q " + bad + " -o " + out + " --points 10", bad);
  expectFailure(kBin + "meshtoptc/meshtoptc -q " + SceneObj() + " -o " + out + " --points -5",
                "--points -5 is outside 1..4000000000");
  expectFailure(kBin + "meshtoptc/meshtoptc -q " + SceneObj() + " -o " + out + " --points 10 --lookfrom 0,0,0 --lookat 0,0,0",
                "look-from and look-at coincide");
}

}  // namespace
}  // namespace shl
