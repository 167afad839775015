// Point-based occlusion in shrender as a user runs it: the RIB pair of
// tests/data/pointbased (bake _area/_radiosity, then occlusion and colour
// bleeding from the cloud) against the ray-traced occlusion() of the same
// scene, and a missing cloud.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "ptc/ptcfile.h"
#include "tests/unit/reyes/shrendertest.h"

namespace shl::reyes {
namespace {

// The example's files copied to a fresh scene directory.
std::string ExampleDir(const std::string& name) { return SceneFromData(name, "pointbased"); }

void Replace(std::string& s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  s.replace(at, from.size(), to);
}

// The occlusion pass at 32 x 32 pixels, one unjittered sample each, with
// extra parameters for its surface shader; written as name.rib.
void WritePass(const std::string& dir, const std::string& name, const std::string& params) {
  std::string rib = Slurp(dir + "occlusion.rib");
  Replace(rib, "Format 64 64 1", "Format 32 32 1\nPixelSamples 1 1\nHider \"hidden\" \"jitter\" [0]\nQuantize \"rgba\" 0 0 0 0");
  Replace(rib, "\"filename\" \"area.ptc\"", "\"filename\" \"area.ptc\" " + params);
  Replace(rib, "occlusion.tif", name + ".tif");
  std::ofstream(dir + name + ".rib") << rib;
}

TEST(PointBasedPass, BakedDisksOccludeLikeTracedRays) {
  const std::string dir = ExampleDir("pointbased");
  RunResult r = Exec(dir, kShrender + " -q bake.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  // The disks cover the ground and the sphere once: their areas sum to
  // the surfaces' (4 + 4 pi 0.3^2).
  auto cloud = LoadPtc(dir + "area.ptc");
  ASSERT_TRUE(cloud) << cloud.message();
  const int area = cloud->ChannelIndex("_area");
  ASSERT_GE(area, 0);
  ASSERT_GE(cloud->ChannelIndex("_radiosity"), 0);
  double total = 0;
  for (float a : cloud->channels[size_t(area)]) total += a;
  EXPECT_NEAR(total, 4 + 4 * kPi * 0.09, 0.03 * (4 + 4 * kPi * 0.09));

  WritePass(dir, "pb", "");
  WritePass(dir, "rt", "\"pointbased\" 0 \"samples\" 1024");
  r = Exec(dir, kShrender + " -q pb.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  r = Exec(dir, kShrender + " -q rt.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  auto pb = ReadImage(dir + "pb.tif"), rt = ReadImage(dir + "rt.tif");
  ASSERT_TRUE(pb) << pb.message();
  ASSERT_TRUE(rt) << rt.message();
  double sum = 0, worst = 0, groundGreen = 0;
  int n = 0;
  for (int y = 0; y < pb->height; ++y)
    for (int x = 0; x < pb->width; ++x) {
      const double e = std::abs(double(pb->At(x, y)[0]) - rt->At(x, y)[0]);
      sum += e, worst = std::max(worst, e), ++n;
      // The ground (beyond the sphere's 4.8 pixel radius) sees only the
      // sphere: green at most 0.2 (Cs 0.2 times N.L) of what it covers.
      if (std::hypot(x + 0.5 - 16, y + 0.5 - 16) > 6)
        groundGreen = std::max(groundGreen, pb->At(x, y)[1] - 0.2 * pb->At(x, y)[0]);
    }
  std::printf("point-based vs ray-traced occlusion (1024 rays) on %d pixels: mean error %.4f, max error %.4f\n", n,
              sum / n, worst);
  EXPECT_LT(sum / n, 0.02);
  EXPECT_LT(worst, 0.06);  // the rays' own noise: 0.016 standard deviation at 1024
  EXPECT_LE(groundGreen, 0.005);
  // The ground next to the sphere sees it: occluded and lit by it; the top
  // of the sphere sees nothing; its side sees the white ground.
  const float* beside = pb->At(16 + 6, 16);  // 0.40 from the centre
  EXPECT_GT(beside[0], 0.1f);
  EXPECT_GT(beside[1], 0.0f);
  EXPECT_LT(pb->At(16, 16)[0], 0.02f);
  EXPECT_LT(pb->At(16, 16)[1], 0.02f);
  EXPECT_GT(pb->At(16 + 4, 16)[1], 0.02f);
}

// Aqsis' point-based GI shaders name only the cloud: occlusion() with a
// "filename" and no "pointbased" reads the cloud too, and gives exactly the
// image of "pointbased" 1.
TEST(PointBasedPass, AFilenameAloneAsksForTheCloudAsInAqsis) {
  const std::string dir = ExampleDir("pointbased-aqsis");
  ASSERT_EQ(Exec(dir, kShrender + " -q bake.rib").code, 0);
  std::ofstream(dir + "aqsisao.sl") << "surface aqsisao(string pointCloudName = \"\") {\n"
                                       "  float occl = occlusion(P, normalize(N), 0, \"filename\", pointCloudName);\n"
                                       "  Ci = color(occl, 0, 0); Oi = 1; }\n";
  std::ofstream(dir + "explicit.sl") << "surface explicit(string pointCloudName = \"\") {\n"
                                        "  float occl = occlusion(P, normalize(N), 0, \"pointbased\", 1, \"filename\", pointCloudName);\n"
                                        "  Ci = color(occl, 0, 0); Oi = 1; }\n";
  for (const std::string shader : {"aqsisao", "explicit"}) {
    std::string rib = Slurp(dir + "occlusion.rib");
    Replace(rib, "Surface \"pointocclusion\" \"filename\" \"area.ptc\"",
            "Surface \"" + shader + "\" \"string pointCloudName\" \"area.ptc\"");
    Replace(rib, "Format 64 64 1", "Format 16 16 1\nPixelSamples 1 1\nHider \"hidden\" \"jitter\" [0]");
    Replace(rib, "occlusion.tif", shader + ".tif");
    std::ofstream(dir + shader + ".rib") << rib;
    const RunResult r = Exec(dir, kShrender + " -q " + shader + ".rib");
    ASSERT_EQ(r.code, 0) << r.err;
  }
  auto a = ReadImage(dir + "aqsisao.tif"), b = ReadImage(dir + "explicit.tif");
  ASSERT_TRUE(a) << a.message();
  ASSERT_TRUE(b) << b.message();
  EXPECT_GT(ChannelSum(*a, 0), 1.0);  // the sphere occludes the ground around it
  EXPECT_EQ(ChannelSum(*a, 0), ChannelSum(*b, 0));
}

TEST(PointBasedPass, AnUnknownHitsidesIsAnErrorNamingIt) {
  const std::string dir = ExampleDir("pointbased-hitsides");  // the options are read before the (missing) cloud
  WritePass(dir, "sideways", "\"hitsides\" \"sideways\"");
  const RunResult r = Exec(dir, kShrender + " -q sideways.rib");
  // One error (the shader's grids are skipped), naming the value and the call.
  EXPECT_NE(r.err.find("pointocclusion.sl:10:11: occlusion: \"hitsides\" \"sideways\" is not one of front, back, both"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
}

TEST(PointBasedPass, AMissingCloudIsOneWarningAndNoOcclusion) {
  const std::string dir = ExampleDir("pointbased-missing");
  WritePass(dir, "missing", "");
  const RunResult r = Exec(dir, kShrender + " -q missing.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("area.ptc: no such file (occlusion 0, no indirect light)"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;  // one line
  auto img = ReadImage(dir + "missing.tif");
  ASSERT_TRUE(img) << img.message();
  EXPECT_EQ(ChannelSum(*img, 0), 0.0);
  EXPECT_EQ(ChannelSum(*img, 1), 0.0);
}

}  // namespace
}  // namespace shl::reyes
