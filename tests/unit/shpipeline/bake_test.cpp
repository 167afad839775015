#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <unistd.h>
#include <vector>

#include "ptc/ptccamera.h"
#include "raytrace/mesh.h"
#include "raytrace/scene.h"
#include "shadeops/sh/basis.h"
#include "pipeline/bake.h"
#include "pipeline/camera.h"
#include "pipeline/relight.h"

namespace shl {
namespace {

double Legendre(int l, double x) {
  double p0 = 1, p1 = x;
  if (l == 0) return p0;
  for (int k = 2; k <= l; ++k) {
    const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
    p0 = p1, p1 = p2;
  }
  return p1;
}
double K(int l) { return std::sqrt((2 * l + 1) / (4 * kPi)); }

// SH coefficients of the visibility of a point whose +z cap of half-angle
// alpha (cos alpha = a) is blocked: zonal, c_l0 = int Y_l0 - int_cap Y_l0,
// int_a^1 P_l = (P_{l-1}(a) - P_{l+1}(a)) / (2l + 1).
std::vector<double> CapBlockedVisibility(int bands, double a) {
  std::vector<double> c(size_t(bands * bands), 0.0);
  for (int l = 0; l < bands; ++l) {
    const double capIntegral = l == 0 ? 1 - a : (Legendre(l - 1, a) - Legendre(l + 1, a)) / (2 * l + 1);
    c[ShIndex(l, 0)] = (l == 0 ? 2 * std::sqrt(kPi) : 0.0) - 2 * kPi * K(l) * capIntegral;
  }
  return c;
}

struct OnePoint {
  std::vector<Vec3> p, n;
  std::vector<float> r;
  BakePoints points() const { return {p, n, r, Mat4(1.0f)}; }
};

std::vector<float> BakeOne(const Scene& scene, const OnePoint& pt, const BakeOptions& o, float* occ = nullptr) {
  std::vector<float> c(size_t(o.Coefficients()) * pt.p.size()), oc(pt.p.size());
  EXPECT_TRUE(Bake(scene, pt.points(), {0, pt.p.size()}, o, c, oc).ok());
  if (occ) *occ = oc[0];
  return c;
}

TEST(Bake, HalfSpaceMatchesAnalyticProjection) {
  // A plane z = 0 under a point facing +z: the lower half of the sphere is
  // blocked; the cap formula with a = 0.
  Scene scene;
  TriangleMesh plane;
  plane.positions = {{-1e4f, -1e4f, 0}, {1e4f, -1e4f, 0}, {1e4f, 1e4f, 0}, {-1e4f, 1e4f, 0}};
  plane.indices = {0, 1, 2, 0, 2, 3};
  ASSERT_TRUE(scene.AddMesh(plane));
  ASSERT_TRUE(scene.Commit().ok());
  OnePoint pt{{{0, 0, 1e-3f}}, {{0, 0, 1}}, {0.01f}};
  BakeOptions o;
  o.bias = 1e-4f;
  o.samples = 1024;
  float occ = 0;
  const std::vector<float> c = BakeOne(scene, pt, o, &occ);
  // Blocked: the hemisphere below, i.e. the cap around -z; visible above.
  // By symmetry z -> -z: c_l0(visible above) = (-1)^l c_l0(cap below blocked).
  const std::vector<double> expect = CapBlockedVisibility(4, 0.0);
  for (int l = 0; l < 4; ++l)
    for (int m = -l; m <= l; ++m) {
      const double e = m == 0 ? expect[ShIndex(l, 0)] * (l % 2 ? -1 : 1) : 0.0;
      EXPECT_NEAR(c[ShIndex(l, m)], e, 0.01) << "l " << l << " m " << m;
    }
  EXPECT_NEAR(c[0], std::sqrt(kPi), 0.01);
  EXPECT_NEAR(c[2], kPi * std::sqrt(3 / (4 * kPi)), 0.01);
  EXPECT_NEAR(occ, 0.5, 2e-3);
}

TEST(Bake, DiskOfKnownAngularSizeMatchesAnalyticAndReference) {
  const float dist = 1.0f, radius = 1.5f;
  const double a = dist / std::sqrt(dist * dist + radius * radius);
  Scene scene;
  std::vector<Vec3> dp = {{0, 0, dist}}, dn = {{0, 0, -1}};
  std::vector<float> dr = {radius};
  ASSERT_TRUE(scene.AddDisks(dp, dn, dr));
  ASSERT_TRUE(scene.Commit().ok());
  OnePoint pt{{{0, 0, 0}}, {{0, 0, 1}}, {0.01f}};
  const std::vector<double> expect = CapBlockedVisibility(6, a);
  for (SampleDistribution d : {SampleDistribution::Hammersley, SampleDistribution::Halton,
                               SampleDistribution::Stratified}) {
    BakeOptions o;
    o.bands = 6;
    o.samples = 4096;
    o.distribution = d;
    float occ = 0;
    const std::vector<float> c = BakeOne(scene, pt, o, &occ);
    for (int i = 0; i < 36; ++i) EXPECT_NEAR(c[i], expect[i], 0.02) << "i " << i << " dist " << int(d);
    EXPECT_NEAR(occ, (1 - a) / 2, 3e-3);
  }
  // The brute-force reference converges to the same analytic projection.
  BakeOptions o;
  o.bands = 6;
  std::vector<double> ref(36);
  double occ = 0;
  ASSERT_TRUE(BakeReference(scene, pt.p[0], pt.n[0], pt.r[0], Mat4(1.0f), o, 400000, 5, ref, occ).ok());
  for (int i = 0; i < 36; ++i) EXPECT_NEAR(ref[i], expect[i], 0.02) << "i " << i;
  EXPECT_NEAR(occ, (1 - a) / 2, 3e-3);
}

TEST(Bake, HemisphereAndDiffuseTransfer) {
  // No occluder in reach (maxdist): the diffuse transfer of an unoccluded
  // point is max(n.w, 0), whose c_00 = pi Y_00 = sqrt(pi)/2 and c_10 =
  // (2pi/3) sqrt(3/4pi); hemisphere and sphere sampling agree.
  Scene scene;
  std::vector<Vec3> dp = {{0, 0, 100}}, dn = {{0, 0, 1}};
  std::vector<float> dr = {1};
  ASSERT_TRUE(scene.AddDisks(dp, dn, dr));
  ASSERT_TRUE(scene.Commit().ok());
  const Vec3 n = glm::normalize(Vec3(0.3f, -0.2f, 0.9f));
  OnePoint pt{{{0, 0, 0}}, {n}, {0.01f}};
  for (bool hemi : {false, true}) {
    BakeOptions o;
    o.transfer = Transfer::Diffuse;
    o.hemisphere = hemi;
    o.maxDistance = 10;
    o.samples = 2048;
    const std::vector<float> c = BakeOne(scene, pt, o);
    std::vector<double> exact(16);
    ShUnshadowedDiffuseExact(4, DVec3(n), exact.data());
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(c[i], exact[i], 0.01) << "i " << i << " hemi " << hemi;
    EXPECT_NEAR(c[0], std::sqrt(kPi) / 2, 0.01);
  }
}

TEST(Bake, OwnDiskDoesNotOccludeAndResultsAreThreadAndShardIndependent) {
  // Points of a flat grid with their own disks as occluders: nothing blocks
  // the upper hemisphere nor (own/coplanar disks skipped) the lower one.
  std::vector<Vec3> p, n;
  std::vector<float> r;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      p.emplace_back(0.1f * i, 0.1f * j, 0.0f);
      n.emplace_back(0, 0, 1);
      r.push_back(0.08f);
    }
  Scene scene;
  ASSERT_TRUE(scene.AddDisks(p, n, r));
  ASSERT_TRUE(scene.Commit().ok());
  BakePoints pts{p, n, r, Mat4(1.0f)};
  BakeOptions o;
  o.samples = 64;
  std::vector<float> c(16 * p.size()), occ(p.size());
  ASSERT_TRUE(Bake(scene, pts, {0, p.size()}, o, c, occ).ok());
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(occ[i], 0.0f) << i;
    ASSERT_NEAR(c[16 * i], 2 * std::sqrt(kPi), 1e-4);
  }
  // Shards reproduce the one-pass values bit for bit.
  auto range = ShardRange(p.size(), 2, 3);
  ASSERT_TRUE(range);
  EXPECT_EQ(range->begin % kBakeBatch, 0u);
  std::vector<float> cs(16 * (range->end - range->begin)), os(range->end - range->begin);
  ASSERT_TRUE(Bake(scene, pts, *range, o, cs, os).ok());
  for (size_t i = 0; i < cs.size(); ++i) ASSERT_EQ(cs[i], c[16 * range->begin + i]);
  // Interleaved output (coefficients then occlusion per point, as shbake
  // hands records to its writer) holds the same bits; a stride shorter than
  // the coefficients is refused.
  std::vector<float> rec(17 * p.size(), -1.0f);
  ASSERT_TRUE(Bake(scene, pts, {0, p.size()}, o, BakeOutput{rec.data(), rec.data() + 16, 17}).ok());
  for (size_t i = 0; i < p.size(); ++i) {
    for (int k = 0; k < 16; ++k) ASSERT_EQ(rec[17 * i + k], c[16 * i + k]) << i;
    ASSERT_EQ(rec[17 * i + 16], occ[i]) << i;
  }
  EXPECT_FALSE(Bake(scene, pts, {0, p.size()}, o, BakeOutput{rec.data(), rec.data() + 16, 15}).ok());
  // Shard ranges tile [0, n).
  size_t end = 0;
  for (int s = 0; s < 7; ++s) {
    auto rr = ShardRange(1001, s, 7);
    ASSERT_TRUE(rr);
    EXPECT_EQ(rr->begin, end);
    end = rr->end;
  }
  EXPECT_EQ(end, 1001u);
  int a, b;
  EXPECT_FALSE(ParseShard("3/3", a, b).ok());
  EXPECT_FALSE(ParseShard("-1/3", a, b).ok());
  EXPECT_FALSE(ParseShard("1/0", a, b).ok());
  EXPECT_FALSE(ParseShard("1", a, b).ok());
  EXPECT_TRUE(ParseShard("2/3", a, b).ok());
  EXPECT_EQ(a, 2);
  EXPECT_EQ(b, 3);
}

TEST(Bake, PointsInAnyOrderBakeAsEachPointAlone) {
  // A floor of points listed in a scrambled order (the bake takes them along
  // a Morton curve) under a roof of disks over half of it: each point's
  // values are those of baking it alone, bit for bit, so neither the order
  // nor the company of a point in a ray stream changes its result.
  std::vector<Vec3> p, n, rp, rn;
  std::vector<float> r, rr;
  for (int k = 0; k < 900; ++k) {
    const int cell = (k * 397) % 900;  // 397 is prime to 900: a permutation
    p.emplace_back(0.1f * float(cell % 30), 0.1f * float(cell / 30), 0.0f);
    n.emplace_back(0, 0, 1);
    r.push_back(0.08f);
  }
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 30; ++j) {
      rp.emplace_back(0.1f * i, 0.1f * j, 0.4f);
      rn.emplace_back(0, 0, -1);
      rr.push_back(0.08f);
    }
  Scene scene;
  ASSERT_TRUE(scene.AddDisks(p, n, r));
  ASSERT_TRUE(scene.AddDisks(rp, rn, rr));
  ASSERT_TRUE(scene.Commit().ok());
  BakePoints pts{p, n, r, Mat4(1.0f)};
  BakeOptions o;
  o.samples = 64;
  o.bands = 3;
  const size_t nc = 9;
  std::vector<float> c(nc * p.size()), occ(p.size());
  ASSERT_TRUE(Bake(scene, pts, {0, p.size()}, o, c, occ).ok());
  int covered = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    std::vector<float> one(nc), oneOcc(1);
    ASSERT_TRUE(Bake(scene, pts, {i, i + 1}, o, one, oneOcc).ok());
    ASSERT_EQ(oneOcc[0], occ[i]) << i;
    for (size_t k = 0; k < nc; ++k) ASSERT_EQ(one[k], c[nc * i + k]) << i;
    covered += occ[i] > 0.2f;
  }
  EXPECT_GT(covered, 200);  // the roof occludes a good part of the floor
  EXPECT_LT(covered, 700);
}

TEST(Relight, ConvergesToReferenceVisibilityAsBandsGrow) {
  // L2 error of the relit visibility against directly traced visibility over
  // many light directions shrinks as bands grow (Parseval).
  Scene scene;
  std::vector<Vec3> dp = {{0, 0, 1}, {1, 0, 0.2f}}, dn = {{0, 0, -1}, {-1, 0, 0}};
  std::vector<float> dr = {0.8f, 0.5f};
  ASSERT_TRUE(scene.AddDisks(dp, dn, dr));
  ASSERT_TRUE(scene.Commit().ok());
  OnePoint pt{{{0, 0, 0}}, {{0, 0, 1}}, {0.01f}};
  BakeOptions o;
  o.bands = 8;
  o.samples = 16384;
  const std::vector<float> c = BakeOne(scene, pt, o);
  double previous = 1e30;
  for (int bands : {1, 2, 4, 8}) {
    double err = 0;
    const int n = 2000;
    for (int k = 0; k < n; ++k) {
      const double z = 1 - (2 * k + 1.0) / n, phi = k * kPi * (3 - std::sqrt(5.0));
      const Vec3 l(float(std::sqrt(1 - z * z) * std::cos(phi)), float(std::sqrt(1 - z * z) * std::sin(phi)), float(z));
      Ray ray(Vec3(0), l, 0.01f, 1e30f);
      const double truth = scene.Occluded(ray) ? 0 : 1;
      LightSpec light;
      light.direction = l;
      auto basis = MakeRelightBasis({light}, bands, Mat3(1.0f), MapUp::Z);
      ASSERT_TRUE(basis);
      std::vector<float> cb(size_t(bands * bands));
      for (int i = 0; i < bands * bands; ++i) cb[i] = c[i];
      float relit = 0;
      ASSERT_TRUE(Relight(*basis, cb.data(), 1, &relit, nullptr).ok());
      err += (relit - truth) * (relit - truth);
    }
    err = std::sqrt(err / n);
    EXPECT_LT(err, previous) << bands << " bands";
    previous = err;
  }
  EXPECT_LT(previous, 0.25);
}

TEST(Relight, EyeFrameBakeAndRelightAgreeWithWorldFrame) {
  // A left-handed RenderMan camera: baking in its space and relighting with
  // the light transformed by world2eye gives the world-frame result.
  Scene scene;
  std::vector<Vec3> dp = {{0.3f, 0.2f, 1}}, dn = {{0, 0, -1}};
  std::vector<float> dr = {0.7f};
  ASSERT_TRUE(scene.AddDisks(dp, dn, dr));
  ASSERT_TRUE(scene.Commit().ok());
  BakeCamera cam;
  cam.from = {3, -2, 5};
  cam.at = {0, 0, 0};
  cam.up = {0, 0, 1};
  ASSERT_TRUE(cam.Validate().ok());
  const Mat4 w2e(cam.Camera().worldToEye);
  EXPECT_LT(glm::determinant(Mat3(w2e)), 0);  // left-handed
  std::vector<Vec3> p = {{0, 0, 0}}, n = {{0, 0, 1}};
  std::vector<float> r = {0.01f};
  BakeOptions o;
  o.samples = 4096;
  std::vector<float> ce(16), cw(16), occ(1);
  o.frame = BakeFrame::Eye;
  ASSERT_TRUE(Bake(scene, {p, n, r, w2e}, {0, 1}, o, ce, occ).ok());
  o.frame = BakeFrame::World;
  ASSERT_TRUE(Bake(scene, {p, n, r, w2e}, {0, 1}, o, cw, occ).ok());
  for (const Vec3& l : {Vec3(0, 0, 1), Vec3(0.6f, 0, 0.8f), Vec3(0, -0.8f, 0.6f)}) {
    LightSpec light;
    light.direction = l;
    auto be = MakeRelightBasis({light}, 4, Mat3(w2e), MapUp::Z);
    auto bw = MakeRelightBasis({light}, 4, Mat3(1.0f), MapUp::Z);
    float ue = 0, uw = 0;
    ASSERT_TRUE(Relight(*be, ce.data(), 1, &ue, nullptr).ok());
    ASSERT_TRUE(Relight(*bw, cw.data(), 1, &uw, nullptr).ok());
    EXPECT_NEAR(ue, uw, 2e-3) << l.x << " " << l.y << " " << l.z;
  }
}

TEST(Relight, ReprojectionIsExactForRotationsAndReflections) {
  std::vector<Vec3> c(16);
  for (int i = 0; i < 16; ++i) c[i] = Vec3(0.1f * i, std::sin(float(i)), 1.0f / (i + 1));
  // Identity: unchanged.
  auto same = ReprojectRgb(4, c, Mat3(1.0f));
  ASSERT_TRUE(same);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(glm::length((*same)[i] - c[i]), 0.0f, 1e-5f);
  // Mirror z: Y_lm(x, y, -z) = (-1)^(l+m) Y_lm(x, y, z).
  auto mirrored = ReprojectRgb(4, c, Mat3(Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, -1)));
  ASSERT_TRUE(mirrored);
  for (int l = 0; l < 4; ++l)
    for (int m = -l; m <= l; ++m) {
      const float s = (l + m) % 2 ? -1.0f : 1.0f;
      EXPECT_NEAR(glm::length((*mirrored)[ShIndex(l, m)] - s * c[ShIndex(l, m)]), 0.0f, 1e-5f);
    }
}

TEST(Relight, ParsesLightsAndRejectsBadSyntax) {
  auto d = ParseLight("dir:0,0,2:3.5");
  ASSERT_TRUE(d) << d.message();
  EXPECT_EQ(d->direction, Vec3(0, 0, 1));
  EXPECT_EQ(d->intensity, 3.5f);
  auto e = ParseLight("env:/maps/a:b.exr:90");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->path, "/maps/a:b.exr");
  EXPECT_EQ(e->rotationDegrees, 90.0f);
  for (const char* bad : {"dir:1,2", "dir:0,0,0", "dir:1,x,2", "dir:0,0,1:bright", "spot:1,2,3", "dir",
                          "env:", "dir:1,2,3,4"}) {
    auto r = ParseLight(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.message().find('\n'), std::string::npos);
    EXPECT_NE(r.message().find(bad), std::string::npos) << r.message();
  }
}

// shfit's JSON carries string keys ("frame", "source") that may hold escaped
// quotes (file names); shrelight's sh: reader must skip them correctly.
TEST(Relight, ReadsShJsonWithEscapedStrings) {
  const std::string path = testing::TempDir() + "escaped_" + std::to_string(getpid()) + ".json";
  std::ofstream(path) << "{\n  \"bands\": 1,\n  \"frame_note\": \"camera \\\\ space\",\n"
                         "  \"source\": \"shfit --ball a \\\"b\\\".exr\",\n"
                         "  \"coefficients\": [\n    [1.5, 2, -3e-1]\n  ]\n}\n";
  auto sh = ReadShJson(path);
  ASSERT_TRUE(sh) << sh.message();
  ASSERT_EQ(sh->coefficients.size(), 1u);
  EXPECT_EQ(sh->coefficients[0], Vec3(1.5f, 2.0f, -0.3f));
  for (const char* frame : {"camera", "eye"}) {
    std::ofstream(path) << "{\"bands\": 1, \"frame\": \"" << frame << "\", \"coefficients\": [[1, 1, 1]]}";
    auto wrong = ReadShJson(path);
    ASSERT_FALSE(wrong) << frame;
    EXPECT_NE(wrong.message().find(std::string(frame) == "camera" ? "refit with shfit --frame map" : "unknown frame"),
              std::string::npos)
        << wrong.message();
  }
  std::ofstream(path) << "{\"bands\": 1, \"frame\": \"map\", \"coefficients\": [[1, 1, 1]]}";
  EXPECT_TRUE(ReadShJson(path));
  std::ofstream(path) << "{\"bands\": 1, \"coefficients\": [[1, 1e39, 1]]}";
  auto huge = ReadShJson(path);
  ASSERT_FALSE(huge);
  EXPECT_EQ(huge.message(), path + ": byte 34: number beyond the float range");
  std::ofstream(path) << "{\"bands\": 1, \"source\": \"never closed\\\"}";
  auto bad = ReadShJson(path);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("unterminated string"), std::string::npos) << bad.message();
  std::remove(path.c_str());
}

// Lights and coefficients near the float maximum: sums are taken in double
// and a result beyond float is an error naming the point, not inf.
TEST(Relight, ResultsBeyondFloatRangeAreErrors) {
  RelightBasis basis;
  basis.bands = 1;
  basis.hasDirectional = basis.hasEnvironment = true;
  basis.directional = {2e38f};
  basis.environment = {Vec3(1.f, 3e38f, 1.f)};
  const std::vector<float> c = {0.5f, 1.5f, 0.25f};
  std::vector<float> un(3);
  std::vector<Vec3> irr(3);
  const Status s = Relight(basis, c.data(), 3, un.data(), irr.data());
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "point 1: the relit value is beyond the float range");
  // 3e38 + 3e38 - 3e38 is inf in float, 3e38 in double.
  basis.bands = 2;
  basis.directional = {3e38f, 3e38f, -3e38f, 0.f};
  basis.hasEnvironment = false;
  const std::vector<float> d = {1.f, 1.f, 1.f, 0.f};
  float u = 0;
  ASSERT_TRUE(Relight(basis, d.data(), 1, &u, nullptr).ok());
  EXPECT_EQ(u, 3e38f);
  // Four directional lights whose sum overflows (4 Y00 3.4e38 = 3.8e38).
  LightSpec bright;
  bright.direction = Vec3(0, 0, 1);
  bright.intensity = 3.4e38f;
  ASSERT_TRUE(MakeRelightBasis({bright, bright, bright}, 1, Mat3(1.0f), MapUp::Z));
  auto sum = MakeRelightBasis({bright, bright, bright, bright}, 1, Mat3(1.0f), MapUp::Z);
  ASSERT_FALSE(sum);
  EXPECT_EQ(sum.message(),
            "--light 4 (dir:): SH coefficient 0 of the summed lights in the bake frame is beyond the float range");
}

TEST(Camera, ProjectsLikeRenderMan) {
  BakeCamera cam;
  cam.from = {0, 1, 10};
  cam.at = {0, 1, 0};
  cam.up = {0, 1, 0};
  cam.fovDegrees = 90;
  cam.width = 400;
  cam.height = 200;
  ASSERT_TRUE(cam.Validate().ok());
  const PtcCamera view = cam.Camera();
  const Mat4 w2e(view.worldToEye);
  const Vec4 e = w2e * Vec4(0, 1, 0, 1);
  EXPECT_NEAR(e.x, 0, 1e-6f);
  EXPECT_NEAR(e.y, 0, 1e-6f);
  EXPECT_NEAR(e.z, 10, 1e-5f);  // +z forward
  // +x world is to the right of this camera (looking down -z), +y up.
  const Vec4 right = w2e * Vec4(1, 1, 0, 1), up = w2e * Vec4(0, 2, 0, 1);
  EXPECT_GT(right.x, 0);
  EXPECT_GT(up.y, 0);
  auto ndc = [&](const Vec3& p) {
    const glm::dvec4 h = view.worldToNdc * glm::dvec4(DVec3(p), 1);
    return Vec2(float(h.x / h.w), float(h.y / h.w));
  };
  EXPECT_NEAR(ndc({0, 1, 0}).x, 0.5f, 1e-6f);
  EXPECT_NEAR(ndc({0, 1, 0}).y, 0.5f, 1e-6f);
  // fov 90 on the shorter (vertical) side: y = 1 + 10 is the top edge (ndc y 0);
  // the horizontal half-extent is 2 * 10 at aspect 2 (ndc x 1).
  EXPECT_NEAR(ndc({0, 11, 0}).y, 0.0f, 1e-5f);
  EXPECT_NEAR(ndc({20, 1, 0}).x, 1.0f, 1e-5f);
  EXPECT_TRUE(view.Sees({19, 1, 0}));
  EXPECT_FALSE(view.Sees({21, 1, 0}));
  EXPECT_TRUE(view.Sees({21, 1, 0}, 0.1));   // inside the widened frustum
  EXPECT_FALSE(view.Sees({0, 1, 20}));       // behind the camera
  EXPECT_FALSE(view.Sees({0, 1, 10 - 0.001})); // before the near plane
  // The header meshtoptc writes, exactly: world z mirrored (left-handed eye
  // space looking down world -z), row-major for row vectors (translation in
  // elements 12..14).
  PtcHeader h;
  view.ToHeader(h);
  const std::array<float, 16> expected = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, -1, 10, 1};
  EXPECT_EQ(h.world2eye, expected);
  EXPECT_EQ(h.format, (std::array<float, 3>{400, 200, 1}));
  EXPECT_EQ(FromPtcMatrix(h.world2eye), w2e);
  EXPECT_EQ(ToPtcMatrix(w2e), h.world2eye);
  cam.at = cam.from;
  EXPECT_FALSE(cam.Validate().ok());
}

}  // namespace
}  // namespace shl
