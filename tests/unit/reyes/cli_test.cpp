// shrender's command line: the image module loaded only when an image is
// touched, --frames, --stats and Option "statistics", -D option overrides,
// no progress bar into pipes.
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/shrendertest.h"

namespace shl::reyes {
namespace {

namespace fs = std::filesystem;

// A constant-shaded square filling a 32x32 image; frames 1..3 when framed,
// each writing frameN.tif.
std::string Scene(const std::string& name, bool framed, const std::string& options = "") {
  const std::string d = SceneDir(name);
  std::ofstream rib(d + "scene.rib");
  auto world = [&](int frame) {
    rib << "Display \"frame" << frame << ".tif\" \"file\" \"rgba\"\nFormat 32 32 1\n" << options
        << "Projection \"orthographic\"\nWorldBegin\nSurface \"constant\"\n"
           "Polygon \"P\" [-1 -1 1  1 -1 1  1 1 1  -1 1 1]\nWorldEnd\n";
  };
  if (!framed) {
    world(0);
  } else {
    for (int f = 1; f <= 3; ++f) {
      rib << "FrameBegin " << f << "\n";
      world(f);
      rib << "FrameEnd\n";
    }
  }
  return d;
}

// The number before `what` in the statistics ("5184 samples").
long long Count(const std::string& out, const std::string& what) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex("([0-9]+) " + what))) return -1;
  return std::stoll(m[1]);
}

// A RIB that makes a texture of frame0.tif (a request that needs
// OpenImageIO) and renders an empty world into a null display.
void WriteTextureRib(const std::string& d) {
  std::ofstream(d + "tex.rib") << "MakeTexture \"frame0.tif\" \"frame0.tx\" \"periodic\" \"periodic\" \"box\" 1 1\n"
                                  "Display \"none\" \"null\" \"rgba\"\nFormat 8 8 1\nWorldBegin\nWorldEnd\n";
}

TEST(ShrenderCli, HelpAndTiffDisplaysDoNotLoadOpenImageIO) {
  const std::string d = Scene("cli_help", false);
  // The dynamic linker lists every library it loads (LD_DEBUG=libs).
  const RunResult help = Exec(d, "LD_DEBUG=libs " + kShrender + " --help");
  ASSERT_EQ(help.code, 0);
  EXPECT_EQ(help.err.find("libOpenImageIO"), std::string::npos);
  EXPECT_EQ(help.err.find("libshl_oiio_module"), std::string::npos);
  // A TIFF display is written by the writer of our own (util/tiffwrite.h).
  const RunResult render = Exec(d, "LD_DEBUG=libs " + kShrender + " -q scene.rib");
  ASSERT_EQ(render.code, 0);
  EXPECT_TRUE(fs::exists(d + "frame0.tif"));
  EXPECT_EQ(render.err.find("libshl_oiio_module"), std::string::npos);
  EXPECT_EQ(render.err.find("libOpenImageIO"), std::string::npos);
  // Making a texture loads it (so the checks above can fail).
  WriteTextureRib(d);
  const RunResult texture = Exec(d, "LD_DEBUG=libs " + kShrender + " -q tex.rib");
  ASSERT_EQ(texture.code, 0) << texture.err.substr(texture.err.size() > 2000 ? texture.err.size() - 2000 : 0);
  EXPECT_TRUE(fs::exists(d + "frame0.tx"));
  EXPECT_NE(texture.err.find("libshl_oiio_module"), std::string::npos);
  EXPECT_NE(texture.err.find("libOpenImageIO"), std::string::npos);
}

TEST(ShrenderCli, MissingImageModuleIsOneErrorNamingIt) {
  const std::string d = Scene("cli_nomodule", false);
  // The display needs no module; the texture does.
  const RunResult r = Exec(d, "SHL_IMAGE_MODULE=/nonexistent/mod.so " + kShrender + " -q scene.rib");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d + "frame0.tif"));
  WriteTextureRib(d);
  const RunResult t = Exec(d, "SHL_IMAGE_MODULE=/nonexistent/mod.so " + kShrender + " -q tex.rib");
  EXPECT_EQ(t.code, 1);
  EXPECT_EQ(t.err, "shrender: tex.rib:1:1: error: MakeTexture: frame0.tx: cannot load the image module "
                   "(OpenImageIO): libshl_oiio_module.so not found (tried /nonexistent/mod.so; SHL_IMAGE_MODULE "
                   "names it)\n");
  EXPECT_FALSE(fs::exists(d + "frame0.tx"));
}

TEST(ShrenderCli, FramesSelectsFrameBeginNumbers) {
  const std::string d = Scene("cli_frames", true);
  const RunResult r = Exec(d, kShrender + " --frames 2-3 scene.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "shrender: wrote frame2.tif\nshrender: wrote frame3.tif\n");
  EXPECT_FALSE(fs::exists(d + "frame1.tif"));
  const RunResult one = Exec(d, kShrender + " --frames 1 scene.rib");
  EXPECT_EQ(one.out, "shrender: wrote frame1.tif\n");
  const RunResult none = Exec(d, kShrender + " --frames 7-9 scene.rib");
  EXPECT_EQ(none.code, 1);
  EXPECT_EQ(none.err, "shrender: scene.rib: no frame in --frames 7-9, nothing rendered\n");
  for (const char* bad : {"3-1", "x", "2-", "1-2-3"}) {
    const RunResult b = Exec(d, kShrender + " --frames " + bad + " scene.rib");
    EXPECT_EQ(b.code, 2) << bad;
    EXPECT_NE(b.err.find("--frames: expected A-B"), std::string::npos) << b.err;
  }
}

// Samples are counted per bucket with the filter's margin: the default
// 16x16 buckets, gaussian 2x2 (a margin of 1 pixel) and 2x2 samples give
// 4 buckets of 18 x 18 pixels x 4 samples on a 32x32 image.
TEST(ShrenderCli, StatsCountSamplesPerBucketAndPhases) {
  const std::string d = Scene("cli_stats", false);
  const RunResult r = Exec(d, kShrender + " -q --stats scene.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Count(r.out, "samples"), 4 * 18 * 18 * 4) << r.out;
  EXPECT_EQ(Count(r.out, "micropolygons"), 32 * 32 / 1) << r.out;  // ShadingRate 1 over 32x32 pixels
  // Every sample inside the image that the filter weighs sees the square
  // once: per bucket 17x17 of its 18x18 pixels lie inside (the margin
  // beyond the image's edge does not), and of the inner margin's pixel the
  // gaussian (radius 1) reaches the near stratum of each axis, 33 x 33
  // strata; the far stratum only where the jitter puts it within the
  // 0.01-pixel pad of that reach (about 2% of its 4 x 67).
  const long long fragments = Count(r.out, "fragments");
  EXPECT_GE(fragments, 4 * 33 * 33) << r.out;
  EXPECT_LE(fragments, 4 * 33 * 33 + 4 * 67 / 10) << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("wall: parse [0-9.]+ s, render [0-9.]+ s, write [0-9.]+ s; peak "
                                                  "memory [1-9][0-9.]* MB")))
      << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("threads: bound/split [0-9.]+ s, dice [0-9.]+ s, shade [0-9.]+ "
                                                  "s, sample [0-9.]+ s, filter [0-9.]+ s")))
      << r.out;
  EXPECT_EQ(r.err, "");  // no progress bar into a file
  // Option "statistics" "endofframe" prints the same without --stats.
  const std::string e = Scene("cli_endofframe", false, "Option \"statistics\" \"endofframe\" [1]\n");
  const RunResult eof = Exec(e, kShrender + " -q scene.rib");
  ASSERT_EQ(eof.code, 0) << eof.err;
  EXPECT_EQ(Count(eof.out, "samples"), 4 * 18 * 18 * 4) << eof.out;
  const RunResult quiet = Exec(d, kShrender + " -q scene.rib");
  EXPECT_EQ(quiet.out, "");
  // Set inside frame 1, the option ends with it: frame 2 prints nothing.
  const std::string f = SceneDir("cli_endofframe_framed");
  std::ofstream(f + "scene.rib") << "Format 8 8 1\nFrameBegin 1\nOption \"statistics\" \"endofframe\" [1]\n"
                                    "Display \"f1.tif\" \"file\" \"rgba\"\nWorldBegin\nWorldEnd\nFrameEnd\n"
                                    "FrameBegin 2\nDisplay \"f2.tif\" \"file\" \"rgba\"\nWorldBegin\nWorldEnd\n"
                                    "FrameEnd\n";
  const RunResult framed = Exec(f, kShrender + " -q scene.rib");
  ASSERT_EQ(framed.code, 0) << framed.err;
  EXPECT_NE(framed.out.find("shrender: frame 1: "), std::string::npos) << framed.out;
  EXPECT_EQ(framed.out.find("shrender: frame 2: "), std::string::npos) << framed.out;
}

TEST(ShrenderCli, DefineOverridesTheFilesOption) {
  // The file asks for 32x32 buckets; -D wins: 16 buckets of 10x10 pixels.
  const std::string d = Scene("cli_define", false, "Option \"limits\" \"bucketsize\" [32 32]\n");
  const RunResult r = Exec(d, kShrender + " -q --stats -D limits:bucketsize=8,8 scene.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Count(r.out, "samples"), 16 * 10 * 10 * 4) << r.out;
  const RunResult file = Exec(d, kShrender + " -q --stats scene.rib");
  EXPECT_EQ(Count(file.out, "samples"), 34 * 34 * 4) << file.out;
  const RunResult noColon = Exec(d, kShrender + " -D bucketsize=8 scene.rib");
  EXPECT_EQ(noColon.code, 2);
  EXPECT_NE(noColon.err.find("-D: expected category:name=value"), std::string::npos) << noColon.err;
  const RunResult badType = Exec(d, kShrender + " -D limits:bucketsize=a,b scene.rib");
  EXPECT_EQ(badType.code, 2);
  EXPECT_NE(badType.err.find("-D limits:bucketsize=a,b"), std::string::npos) << badType.err;
}

TEST(ShrenderCli, DefinedShaderPathFindsAnImagerNamedBeforeWorldBegin) {
  // The Imager request comes before WorldBegin, after the file's own search
  // path; the path of -D (with "&" for the file's) must already hold there.
  const std::string d = Scene("cli_define_path", false,
                              "Option \"searchpath\" \"shader\" [\".:&\"]\nImager \"greybackground\"\n");
  fs::create_directories(d + "extra");
  std::ofstream(d + "extra/greybackground.sl") << "imager greybackground() { Ci += (1 - alpha) * 0.25; alpha = 1; }\n";
  const RunResult r = Exec(d, kShrender + " -q --res 8x8 -D searchpath:shader=extra:\\& scene.rib");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("greybackground"), std::string::npos) << r.err;
  const RunResult without = Exec(d, kShrender + " -q --res 8x8 scene.rib");
  EXPECT_NE(without.err.find("shader 'greybackground' not found"), std::string::npos) << without.err;
}

}  // namespace
}  // namespace shl::reyes
