#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <vector>

#include "util/atomicfile.h"
#include "util/error.h"
#include "util/imageio.h"
#include "util/math.h"
#include "util/morton.h"
#include "util/parallel.h"
#include "util/progress.h"
#include "util/random.h"

namespace shl {
namespace {

class RecordingHandler : public ErrorHandler {
 public:
  void Report(const Diagnostic& d) override { seen.push_back(d); }
  std::vector<Diagnostic> seen;
};

TEST(Error, LocationFormats) {
  EXPECT_EQ((SourceLocation{"a.rib", 3, 7}).ToString(), "a.rib:3:7");
  EXPECT_EQ((SourceLocation{"a.rib", 3, 0}).ToString(), "a.rib:3");
  SourceLocation bin{"x.ptc"};
  bin.byteOffset = 188;
  EXPECT_EQ(bin.ToString(), "x.ptc: byte 188");
  EXPECT_EQ((Diagnostic{Severity::Warning, {"s.sl", 1, 2}, "unused"}).ToString(),
            "s.sl:1:2: warning: unused");
  EXPECT_EQ(MakeError({"f", 2, 1}, "bad").message, "f:2:1: bad");
}

TEST(Error, HandlerIsScoped) {
  RecordingHandler rec;
  {
    ScopedErrorHandler scope(&rec);
    Report(Severity::Error, {"f.rib", 9, 1}, "unknown request 'Foo'");
  }
  ASSERT_EQ(rec.seen.size(), 1u);
  EXPECT_EQ(rec.seen[0].where.line, 9);
  EXPECT_NE(GetErrorHandler(), &rec);
}

Expected<int> Half(int x) {
  if (x % 2) return Error{"odd"};
  return x / 2;
}

TEST(Error, ExpectedAndStatus) {
  auto a = Half(4);
  ASSERT_TRUE(a);
  EXPECT_EQ(*a, 2);
  auto b = Half(3);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.message(), "odd");
  Status s = b.status();
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "odd");
  EXPECT_TRUE(Status::Ok().ok());
}

TEST(AtomicFile, CommitReplacesAndAbandonKeepsPrevious) {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / ("shl_atomic_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::string path = (dir / "out.bin").string();
  {
    AtomicFile f;
    ASSERT_TRUE(f.Open(path).ok());
    ASSERT_TRUE(f.Write("first", 5).ok());
    ASSERT_TRUE(f.Commit().ok());
  }
  {
    AtomicFile f;
    ASSERT_TRUE(f.Open(path).ok());
    ASSERT_TRUE(f.Write("second-partial", 14).ok());
    // destroyed without Commit: an interrupted writer
  }
  std::ifstream in(path);
  std::string content((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(content, "first");
  int files = 0;
  for (auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1) << "temporary left behind";
  AtomicFile bad;
  EXPECT_FALSE(bad.Open((dir / "no/such/dir/x").string()).ok());
  fs::remove_all(dir);
}

TEST(Parallel, CoversRangeOnce) {
  std::vector<std::atomic<int>> hits(10007);
  ParallelFor(0, int64_t(hits.size()), 64, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) hits[i]++;
  });
  for (auto& h : hits) ASSERT_EQ(h.load(), 1);
  ThreadLimit limit(1);
  EXPECT_EQ(MaxThreads(), 1);
}

TEST(Progress, CountsAndFormats) {
  ProgressBar bar("test", 100, ProgressBar::Mode::Never);
  for (int i = 0; i < 10; ++i) bar.Update(3);
  EXPECT_EQ(bar.Count(), 30u);
  EXPECT_EQ(HumanCount(1234567), "1.23M");
  EXPECT_EQ(HumanCount(999), "999");
  EXPECT_EQ(HumanDuration(3723), "1:02:03");
  EXPECT_EQ(HumanDuration(65), "1:05");
}

TEST(Math, SphericalRoundTrip) {
  DVec3 d = DirectionFromSpherical(0.7, 4.0);
  double t, p;
  SphericalFromDirection(d, t, p);
  EXPECT_NEAR(t, 0.7, 1e-12);
  EXPECT_NEAR(p, 4.0, 1e-12);
  EXPECT_TRUE(IsUnit(d));
  EXPECT_FALSE(IsUnit(DVec3(1, 1, 0)));
  EXPECT_FALSE(IsFinite(Vec3(NAN, 0, 0)));
}

TEST(ImageIO, ExrRoundTripAndErrors) {
  namespace fs = std::filesystem;
  std::string path = (fs::temp_directory_path() / ("shl_img_" + std::to_string(getpid()) + ".exr")).string();
  Image img(4, 3, 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float(i) * 0.25f;
  ASSERT_TRUE(WriteImage(path, img).ok());
  auto back = ReadImage(path);
  ASSERT_TRUE(back) << back.message();
  EXPECT_EQ(back->width, 4);
  EXPECT_EQ(back->height, 3);
  ASSERT_EQ(back->channels, 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) EXPECT_FLOAT_EQ(back->pixels[i], img.pixels[i]);
  fs::remove(path);
  auto missing = ReadImage("/nonexistent/x.exr");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("/nonexistent/x.exr"), std::string::npos);
  EXPECT_FALSE(WriteImage("/tmp/x.unknownext", img).ok());
}

TEST(Morton, InterleavesAndRoundTrips) {
  EXPECT_EQ(morton::Encode(1, 0, 0), 1u);
  EXPECT_EQ(morton::Encode(0, 1, 0), 2u);
  EXPECT_EQ(morton::Encode(0, 0, 1), 4u);
  EXPECT_EQ(morton::Encode(3, 0, 0), 9u);
  uint32_t x, y, z;
  morton::Decode(morton::Encode(0x1fffff, 12345, 777), x, y, z);
  EXPECT_EQ(x, 0x1fffffu);
  EXPECT_EQ(y, 12345u);
  EXPECT_EQ(z, 777u);
}

TEST(Random, SplitMix64KnownSequence) {
  SplitMix64 rng{0};
  EXPECT_EQ(rng.Next(), 0xe220a8397b1dcdafull);  // the reference first output for seed 0
  SplitMix64 a{42}, b{42};
  for (int i = 0; i < 100; ++i) {
    const double u = a.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const float f = b.UniformFloat();
    ASSERT_GE(f, 0.f);
    ASSERT_LT(f, 1.f);
  }
}

TEST(ImageIO, ColormapEnds) {
  Vec3 lo = Colormap(0), hi = Colormap(1);
  EXPECT_NEAR(lo.r, 0.267f, 1e-3);
  EXPECT_NEAR(hi.g, 0.906f, 1e-3);
  EXPECT_EQ(Colormap(NAN), lo);
}

}  // namespace
}  // namespace shl
