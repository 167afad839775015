// The options every tool shares and the conventions of docs/README.md, on the
// real binaries: --version, --threads, exit code 2 with "(see TOOL --help)"
// for every refused option value (NaN included), range messages a person can
// read, summaries on stdout (stderr only when the result is on stdout) and
// silenced by -q, progress bars never drawn into a file.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/unit/tools/toolrun.h"
#include "util/imageio.h"

namespace shl {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kTools = {"bkminfo", "bkmview",  "brickmake", "catrib", "meshtoptc",
                                         "ptcinfo", "ptcmerge", "ptcview",   "shbake", "shenv",
                                         "shfacts", "shfit",    "shrelight", "shsl",   "shtxmake"};

std::string Bin(const std::string& tool) { return std::string(SHL_BINARY_DIR) + "/tools/" + tool + "/" + tool; }

const std::string& Dir() {
  static const std::string d = tooltest::ProcessScratchDir("shl-options");
  return d;
}

using tooltest::Outcome;

Outcome Exec(const std::string& tool, const std::string& args) { return tooltest::RunIn(Dir(), Bin(tool), args); }

bool Has(const std::string& text, const std::string& needle) { return text.find(needle) != std::string::npos; }

// Files every test may use, made once: a mesh, its cloud, the baked cloud, a
// relit one with a scalar and one with an HDR colour channel, a brick map and
// a tiny ball image.
class Tools : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::ofstream(Dir() + "scene.obj") << "v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\n"
                                          "v -2 0 0\nv 2 0 0\nv 2 2 0\nv -2 2 0\n"
                                          "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\n";
    // Bright lighting: the relit irradiance is far above 1 (HDR).
    std::ofstream(Dir() + "bright.json") << "{\"bands\":1,\"frame\":\"map\",\"coefficients\":[[20,15,10]]}";
    ASSERT_EQ(Exec("meshtoptc", "-q scene.obj -o cloud.ptc --points 1500 --lookfrom 0,3,6 --lookat 0,0.5,0 "
                                "--resolution 64x48").code, 0);
    ASSERT_EQ(Exec("shbake", "-q cloud.ptc baked.ptc --samples 16").code, 0);
    ASSERT_EQ(Exec("shrelight", "-q baked.ptc lit.ptc --light dir:0,1,0").code, 0);
    ASSERT_EQ(Exec("shrelight", "-q baked.ptc hdr.ptc --light sh:bright.json").code, 0);
    ASSERT_EQ(Exec("brickmake", "-q lit.ptc lit.bkm").code, 0);
    Image ball(16, 16, 3, 0.f);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x)
        if ((x - 7.5) * (x - 7.5) + (y - 7.5) * (y - 7.5) < 49)
          for (int k = 0; k < 3; ++k) ball.At(x, y)[k] = 0.5f;
    ASSERT_TRUE(WriteImage(Dir() + "ball.exr", ball).ok());
  }
  static void TearDownTestSuite() { fs::remove_all(Dir()); }
};

TEST_F(Tools, EveryToolHasVersionAndRefusesNegativeThreads) {
  for (const std::string& tool : kTools) {
    const Outcome v = Exec(tool, "--version");
    EXPECT_EQ(v.code, 0) << tool;
    EXPECT_EQ(v.out, tool + " (shlight) " + SHL_TEST_VERSION + "\n") << tool;
    EXPECT_EQ(v.err, "") << tool;
    const Outcome t = Exec(tool, "--threads -1");
    EXPECT_EQ(t.code, 2) << tool << ": " << t.err;
    EXPECT_EQ(t.err, tool + ": --threads: expected a number in 0..4096, got '-1' (see " + tool + " --help)\n");
    EXPECT_EQ(t.out, "") << tool;
  }
}

// Every refused option: exit 2, one line on stderr that names the option and
// ends with the pointer to --help, nothing on stdout, no output file.
TEST_F(Tools, RefusedOptionsExitTwoWithOneLine) {
  struct Case {
    std::string tool, args, needle;
  };
  const std::vector<Case> cases = {
      {"shbake", "cloud.ptc never.ptc --bias -1", "--bias: expected a number >= 0, got '-1'"},
      {"shbake", "cloud.ptc never.ptc --samples 0", "--samples: expected a number in 1..1048576, got '0'"},
      {"shbake", "cloud.ptc never.ptc --bands 11", "--bands: expected a number in 1..10, got '11'"},
      {"shbake", "cloud.ptc never.ptc --maxdist nan", "--maxdist: expected a positive number, got 'nan'"},
      {"shbake", "cloud.ptc never.ptc --distribution sobol", "unknown sample distribution 'sobol'"},
      {"shbake", "cloud.ptc never.ptc --shard 3/3", "shard index must be in 0..2"},
      {"shbake", "cloud.ptc never.ptc --transfer glossy", "glossy"},
      {"shfit", "--ball ball.exr --center 8,8 --radius 7 -o never.json --robust nan",
       "--robust: expected a number >= 0, got 'nan'"},
      {"shfit", "--ball ball.exr --center 8,8 --radius 7 -o never.json --prior -1",
       "--prior: expected a number >= 0, got '-1'"},
      {"shfit", "--ball ball.exr --center 8,8 --radius 7 -o never.json --max-observations -1",
       "--max-observations: expected a number >= 0, got '-1'"},
      {"shfit", "--ball ball.exr --center 8,nan --radius 7 -o never.json", "--center: 'nan' is not a finite number"},
      {"ptcview", "lit.ptc -o never.png --fov nan", "--fov: expected a number in 0.1..179, got 'nan'"},
      {"ptcview", "lit.ptc -o never.png --range 1,0", "--range 1,0: expected lo,hi with lo < hi"},
      {"ptcview", "lit.ptc -o never.png --range nan,1", "--range: expected a finite number, got 'nan'"},
      {"ptcview", "lit.ptc -o never.png --exposure nan", "--exposure: expected a finite number, got 'nan'"},
      {"ptcview", "lit.ptc -o never.png --look-from nan,0,0", "--look-from: expected a finite number, got 'nan'"},
      {"ptcview", "lit.ptc -o never.png -c nope", "no channel 'nope' (channels: unoccluded)"},
      {"bkminfo", "lit.bkm --cache-mb -1", "--cache-mb: expected a positive number, got '-1'"},
      {"bkminfo", "lit.bkm --cache-mb nan", "--cache-mb: expected a positive number, got 'nan'"},
      {"brickmake", "lit.ptc never.bkm -progress 5", "--progress: expected a number in 0..2, got '5'"},
      {"brickmake", "lit.ptc never.bkm -radiusscale 0", "--radiusscale: expected a positive number, got '0'"},
      {"brickmake", "lit.ptc never.ptc", "the output should be a .bkm file"},
      // NaN used to reach the camera and come out as "--eye and --target must differ".
      {"bkmview", "lit.bkm -o never.png --fov nan", "--fov: expected a number in 1..170, got 'nan'"},
      {"bkmview", "lit.bkm -o never.png -c wrong", "no channel 'wrong' (channels: unoccluded)"},
      {"bkmview", "lit.bkm -o never.png --range 0,inf", "--range 0,inf: expected lo,hi with lo < hi"},
      {"shenv", "never.exr --width 3", "--width must be even"},
      {"shenv", "never.exr -b 0", "--bands: expected a number in 1..32, got '0'"},
      {"shenv", "never.exr --window box", "unknown SH window 'box'"},
      {"shrelight", "baked.ptc never.ptc --light dir:1,2", "--light 'dir:1,2'"},
      {"shrelight", "baked.ptc never.ptc --light dir:0,1,0 --bands 5", "--bands 5: the cloud has 4 bands"},
      {"shrelight", "baked.ptc never.ptc --light dir:0,1,0 --map-up x", "--map-up: 'x' is not one of z, y"},
      {"meshtoptc", "scene.obj -o never.ptc --points 10 --cull", "--cull needs a bake camera"},
      {"meshtoptc", "scene.obj -o never.ptc --points 10 --cull-margin nan",
       "--cull-margin: expected a finite number, got 'nan'"},
      {"meshtoptc", "scene.obj -o never.ptc --points 10 --lookfrom 0,3,6 --lookat 0,0,0 --resolution 100000x100000",
       "--resolution 100000x100000: width and height must be in 1..65536"},
      {"meshtoptc", "scene.obj -o never.ptc --points 10 --lookfrom 0,3,6 --lookat 0,0,0 --resolution 64by48",
       "--resolution: expected WIDTHxHEIGHT (e.g. 640x480), got '64by48'"},
      {"ptcinfo", "--points -1 cloud.ptc", "--points: expected a number >= 0, got '-1'"},
      {"ptcmerge", "cloud.ptc -o never.ptc --ptc-version 3", "--ptc-version: expected a number in 0..2, got '3'"},
  };
  for (const Case& c : cases) {
    const Outcome r = Exec(c.tool, c.args);
    const std::string what = c.tool + " " + c.args + "\n" + r.err;
    EXPECT_EQ(r.code, 2) << what;
    EXPECT_TRUE(Has(r.err, c.tool + ": ")) << what;
    EXPECT_TRUE(Has(r.err, c.needle)) << what;
    EXPECT_TRUE(Has(r.err, "(see " + c.tool + " --help)\n")) << what;
    EXPECT_EQ(r.errLines(), 1) << what;
    EXPECT_EQ(r.out, "") << what;
    for (const char* never : {"never.ptc", "never.png", "never.bkm", "never.json"})
      EXPECT_FALSE(fs::exists(Dir() + never)) << what;
  }
}

TEST_F(Tools, RangeMessagesAreShort) {
  // CLI::Range printed the largest double in full: 309 digits and ".000000".
  for (const auto& [tool, args] : std::vector<std::pair<std::string, std::string>>{
           {"ptcinfo", "--points -1 cloud.ptc"}, {"brickmake", "-radiusscale 0 lit.ptc x.bkm"},
           {"brickmake", "-maxerror -1 lit.ptc x.bkm"}, {"bkmview", "lit.bkm -o x.png -level -1"}}) {
    const Outcome r = Exec(tool, args);
    EXPECT_EQ(r.code, 2) << tool << " " << args;
    EXPECT_LT(r.err.size(), 120u) << r.err;
    EXPECT_FALSE(Has(r.err, "000000")) << r.err;
  }
}

TEST_F(Tools, SummariesGoToStdoutAndQuietSilencesThem) {
  struct Case {
    std::string tool, args, summary;
  };
  const std::vector<Case> cases = {
      {"meshtoptc", "scene.obj -o s1.ptc --points 200", "meshtoptc: 4 triangles, area 24, 200 points"},
      {"shbake", "cloud.ptc s2.ptc --samples 4", "shbake: 1500 points, 4 rays each"},
      {"shbake", "cloud.ptc s3.ptc --samples 4 --shard 1/3", "shbake: points 496..992 of 1500 (shard 1/3), 4 rays"},
      {"shrelight", "baked.ptc s4.ptc --light dir:0,1,0", "shrelight: 1500 points, 4 bands"},
      {"ptcmerge", "lit.ptc -o s5.ptc", "ptcmerge: wrote 1500 points from 1 files"},
      {"ptcview", "lit.ptc -o s6.png", "ptcview: s6.png: 64 x 48, channel unoccluded, colormap range "},
      {"brickmake", "lit.ptc s7.bkm -progress 1", "level     bricks"},
      {"bkmview", "lit.bkm -o s8.png --width 32 --height 32", "channel unoccluded, colormap range "},
      {"shenv", "s9.exr -o s9.json", "shenv: s9.exr: 64x32 -> 3 bands"},
      {"shfit", "--ball ball.exr --center 8,8 --radius 7 --bands 2 -o s10.json", "shfit: "},
  };
  // A small HDR lat-long map for shenv.
  ASSERT_TRUE(WriteImage(Dir() + "s9.exr", Image(64, 32, 3, 1.f)).ok());
  for (const Case& c : cases) {
    Outcome r = Exec(c.tool, c.args);
    const std::string what = c.tool + " " + c.args;
    ASSERT_EQ(r.code, 0) << what << "\n" << r.err;
    EXPECT_TRUE(Has(r.out, c.summary)) << what << "\nstdout: " << r.out;
    // Nothing on stderr: no summary, and no progress bar drawn into a file.
    EXPECT_EQ(r.err, "") << what;
    r = Exec(c.tool, "-q " + c.args);
    ASSERT_EQ(r.code, 0) << what << "\n" << r.err;
    EXPECT_EQ(r.out, "") << what << " -q";
    EXPECT_EQ(r.err, "") << what << " -q";
  }
  // The result on stdout: it stays parseable, the summary goes to stderr.
  Outcome r = Exec("shenv", "s9.exr");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("{\"bands\":3,", 0), 0u) << r.out;
  EXPECT_TRUE(Has(r.err, "shenv: s9.exr: 64x32 -> 3 bands")) << r.err;
  r = Exec("shfit", "--ball ball.exr --center 8,8 --radius 7 --bands 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("{\n  \"bands\": 2,", 0), 0u) << r.out;
  EXPECT_TRUE(Has(r.err, "observations")) << r.err;
  EXPECT_EQ(r.errLines(), 1) << r.err;
}

TEST_F(Tools, ShfitNamesItselfOnce) {
  // 16 bands need 256 observations; the ball has about 150 pixels.
  const Outcome r = Exec("shfit", "--ball ball.exr --center 8,8 --radius 7 --bands 16 -o never.json");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.err.rfind("shfit: ", 0), 0u) << r.err;
  EXPECT_FALSE(Has(r.err, "shfit: shfit:")) << r.err;
  EXPECT_TRUE(Has(r.err, "usable observations, need at least 256")) << r.err;
}

TEST_F(Tools, PtcviewDefaultsToTheFirstChannelAndExposesHdrColours) {
  Outcome r = Exec("ptcview", "lit.ptc -o first.png");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Has(r.out, "channel unoccluded, colormap range ")) << r.out;
  // Irradiance of a bright light: without an exposure nearly every pixel
  // would clip to white; the default puts the 99th percentile at white.
  r = Exec("ptcview", "hdr.ptc -c irradiance -o hdr.png");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Has(r.out, "channel irradiance, exposure -")) << r.out;
  EXPECT_TRUE(Has(r.out, "99th percentile")) << r.out;
  auto image = ReadImage(Dir() + "hdr.png");
  ASSERT_TRUE(image) << image.message();
  ASSERT_EQ(image->channels, 4);  // alpha marks the covered pixels
  int covered = 0, white = 0;
  for (int y = 0; y < image->height; ++y)
    for (int x = 0; x < image->width; ++x) {
      const float* p = image->At(x, y);
      if (p[3] == 0) continue;
      ++covered;
      if (p[0] > 0.99f && p[1] > 0.99f && p[2] > 0.99f) ++white;
    }
  ASSERT_GT(covered, 100);
  EXPECT_LT(white, covered / 20) << white << " of " << covered << " pixels are white";
  // A given exposure is used as given.
  r = Exec("ptcview", "hdr.ptc -c irradiance -o hdr0.png --exposure 0");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Has(r.out, "exposure 0\n")) << r.out;
}

TEST_F(Tools, BkminfoVerifySaysOk) {
  const Outcome r = Exec("bkminfo", "lit.bkm --verify");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Has(r.out, "\nverify      ok")) << r.out;
  const Outcome j = Exec("bkminfo", "lit.bkm --verify --json");
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_TRUE(Has(j.out, "\"verified\": true")) << j.out;
}

// One camera vocabulary (--look-from, --look-at, --up, --fov, --resolution)
// in meshtoptc, ptcview and bkmview; the old spellings stay aliases and give
// identical files (pixels, for images).
TEST_F(Tools, CameraVocabularyIsSharedAndOldSpellingsAreAliases) {
  auto bytes = [](const std::string& name) {
    std::ifstream in(Dir() + name, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  auto same = [&](const std::string& tool, const std::string& a, const std::string& b) {
    const Outcome ra = Exec(tool, "-q " + a + " -o vocab_a.exr"), rb = Exec(tool, "-q " + b + " -o vocab_b.exr");
    ASSERT_EQ(ra.code, 0) << tool << " " << a << "\n" << ra.err;
    ASSERT_EQ(rb.code, 0) << tool << " " << b << "\n" << rb.err;
    // EXR headers carry the time of writing: compare the pixels.
    const auto ia = ReadImage(Dir() + "vocab_a.exr"), ib = ReadImage(Dir() + "vocab_b.exr");
    ASSERT_TRUE(ia && ib);
    EXPECT_GT(ia->pixels.size(), 100u) << a;
    EXPECT_TRUE(ia->pixels == ib->pixels) << tool << ": '" << a << "' and '" << b << "' differ";
  };
  const std::string view = " --up 0,1,0 --fov 35";
  same("ptcview", "lit.ptc --look-from 0,3,6 --look-at 0,0.5,0 --resolution 40x30" + view,
       "lit.ptc --eye 0,3,6 --target 0,0.5,0 --size 40x30" + view);
  same("ptcview", "lit.ptc --look-from 0,3,6 --look-at 0,0.5,0 --resolution 40x30" + view,
       "lit.ptc --lookfrom 0,3,6 --lookat 0,0.5,0 --size 40x30" + view);
  same("bkmview", "lit.bkm --look-from 3,4,6 --look-at 0,0.5,0 --resolution 40x30" + view,
       "lit.bkm -eye 3,4,6 -target 0,0.5,0 -width 40 -height 30" + view);
  same("bkmview", "lit.bkm -look-from 3,4,6 -look-at 0,0.5,0 -resolution 40x30" + view,
       "lit.bkm --lookfrom 3,4,6 --lookat 0,0.5,0 --width 40 --height 30" + view);
  // meshtoptc writes the bake camera into the cloud: same bytes either way.
  for (const char* spelling : {"--look-from 0,3,6 --look-at 0,0.5,0", "--lookfrom 0,3,6 --lookat 0,0.5,0"}) {
    const Outcome r = Exec("meshtoptc", std::string("-q scene.obj --points 200 --resolution 64x48 -o vocab_") +
                                            (spelling[6] == '-' ? "new" : "old") + ".ptc " + spelling);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  EXPECT_EQ(bytes("vocab_new.ptc"), bytes("vocab_old.ptc"));
  EXPECT_GT(bytes("vocab_new.ptc").size(), 1000u);
  // bkmview's fov spans the shorter side too (as ptcview and RenderMan): a
  // 20x40 portrait view at fov F holds the 20x20 view at fov F in its middle
  // rows (with a vertical fov, its pixels would be twice as dense).
  ASSERT_EQ(Exec("bkmview", "-q lit.bkm --look-from 3,4,6 --look-at 0,0.5,0 --fov 35 --resolution 20x20 -o sq.exr").code, 0);
  ASSERT_EQ(Exec("bkmview", "-q lit.bkm --look-from 3,4,6 --look-at 0,0.5,0 --fov 35 --resolution 20x40 -o tall.exr").code, 0);
  const auto sq = ReadImage(Dir() + "sq.exr"), tall = ReadImage(Dir() + "tall.exr");
  ASSERT_TRUE(sq && tall);
  int differ = 0, lit = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) {
      lit += sq->At(x, y)[0] > 0;
      differ += std::abs(sq->At(x, y)[0] - tall->At(x, y + 10)[0]) > 1e-6f;
    }
  EXPECT_GT(lit, 20);
  EXPECT_LE(differ, lit / 50) << "rounding of the ray directions may flip an edge pixel, no more";
}

TEST_F(Tools, HelpAgreesWithTheCode) {
  const Outcome mesh = Exec("meshtoptc", "--help");
  EXPECT_TRUE(Has(mesh.out, "OBJ or PLY meshes")) << mesh.out;
  const Outcome bake = Exec("shbake", "--help");
  EXPECT_TRUE(Has(bake.out, "hammersley | halton | stratified")) << bake.out;
  EXPECT_TRUE(Has(bake.out, "SH bands, 1..10")) << bake.out;
  EXPECT_TRUE(Has(bake.out, "OBJ or PLY meshes that occlude")) << bake.out;
  // What the help lists is accepted.
  EXPECT_EQ(Exec("shbake", "-q cloud.ptc h1.ptc --samples 4 --distribution stratified --bands 10").code, 0);
}

}  // namespace
}  // namespace shl
