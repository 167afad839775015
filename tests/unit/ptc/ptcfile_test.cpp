#include "ptc/ptcfile.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "tests/unit/ptc/testutil.h"

namespace shl {
namespace {

using test::Bytes;
using test::Scratch;

std::vector<uint8_t> Gzip(const std::vector<uint8_t>& in) {
  z_stream z{};
  EXPECT_EQ(deflateInit2(&z, 6, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::vector<uint8_t> out(deflateBound(&z, uLong(in.size())) + 64);
  z.next_in = const_cast<Bytef*>(in.data());
  z.avail_in = uInt(in.size());
  z.next_out = out.data();
  z.avail_out = uInt(out.size());
  EXPECT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

PtcHeader AllTypesHeader() {
  PtcHeader h;
  EXPECT_TRUE(h.AddVariable(PtcType::Float, "area").ok());
  EXPECT_TRUE(h.AddVariable(PtcType::Color, "Cs").ok());
  EXPECT_TRUE(h.AddVariable(PtcType::Point, "Pref").ok());
  EXPECT_TRUE(h.AddVariable(PtcType::Vector, "dPdu").ok());
  EXPECT_TRUE(h.AddVariable(PtcType::Normal, "normal").ok());  // clashes with the fixed field by name only
  EXPECT_TRUE(h.AddVariable(PtcType::Matrix, "xform").ok());
  for (int i = 0; i < 16; ++i) {
    h.world2eye[i] = 0.25f * i - 1;
    h.world2ndc[i] = 1.0f / (i + 1);
  }
  h.format = {640, 480, 1.5f};
  h.unknownV1 = {1, 2, 3, 4};
  h.unknownAfterSpecs = {5, 6};
  return h;
}

TEST(PtcTypes, SizesAndNames) {
  EXPECT_EQ(PtcTypeSize(PtcType::Float), 1);
  EXPECT_EQ(PtcTypeSize(PtcType::Color), 3);
  EXPECT_EQ(PtcTypeSize(PtcType::Point), 3);
  EXPECT_EQ(PtcTypeSize(PtcType::Vector), 3);
  EXPECT_EQ(PtcTypeSize(PtcType::Normal), 3);
  EXPECT_EQ(PtcTypeSize(PtcType::Matrix), 16);
  EXPECT_EQ(ParsePtcType("matrix"), PtcType::Matrix);
  EXPECT_FALSE(ParsePtcType("Float").has_value());
  PtcHeader h = AllTypesHeader();
  EXPECT_EQ(h.datasize, 1 + 3 + 3 + 3 + 3 + 16);
  EXPECT_EQ(h.FindVariable("xform")->offset, 13);
  EXPECT_FALSE(h.AddVariable(PtcType::Float, "area").ok());
  EXPECT_FALSE(h.AddVariable(PtcType::Float, "two words").ok());
  EXPECT_FALSE(h.AddVariable(PtcType::Float, "").ok());
}

TEST(PtcNormals, KnownCodes) {
  auto pack = [](float x, float y, float z) {
    const float n[3] = {x, y, z};
    PackedNormal p = PackNormal(n);
    return std::pair<int, int>(p.phi, p.z);
  };
  EXPECT_EQ(pack(0, 0, 1), std::make_pair(32768, 65535));
  EXPECT_EQ(pack(0, 1, 0), std::make_pair(32768, 32768));
  EXPECT_EQ(pack(1, 0, 0), std::make_pair(49151, 32768));  // atan2(1,0) = pi/2: (0.75*65535 + 0.5) = 49151.75
  EXPECT_EQ(pack(0, 0, -1), std::make_pair(32768, 0));
  EXPECT_EQ(pack(0, 0, 0), std::make_pair(65535, 65535));       // zero-normal sentinel
  EXPECT_EQ(pack(0, 0, 5), std::make_pair(32768, 65535));       // normalised first
  // atan2(+0, -1) = +pi gives phi 65535; with z at 65535 that is the sentinel,
  // so the format writes phi = 0 (the same angle, -pi).
  EXPECT_EQ(pack(0, -0.001f, 1), std::make_pair(0, 65535));
  EXPECT_EQ(pack(0, -1, 0), std::make_pair(65535, 32768));       // not the sentinel: kept

  float n[3];
  UnpackNormal({65535, 65535}, n);
  EXPECT_EQ(n[0], 0.f);
  EXPECT_EQ(n[1], 0.f);
  EXPECT_EQ(n[2], 0.f);
  UnpackNormal({49151, 32768}, n);
  EXPECT_NEAR(n[0], 1, 1e-4);
  EXPECT_NEAR(n[1], 0, 1e-4);
  EXPECT_NEAR(n[2], 1.0 / 65535, 1e-6);  // z code 32768 is just above the equator
  UnpackNormal({0, 65535}, n);
  EXPECT_FLOAT_EQ(n[2], 1);
}

// The packing is lossy: z is quantised to 2/65535 and the azimuth to
// 2pi/65535, so after rounding the decoded nz is within 1/65535 and the
// decoded azimuth within pi/65535 of the input.
TEST(PtcNormals, ErrorWithinQuantisation) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int i = 0; i < 20000; ++i) {
    double v[3] = {g(rng), g(rng), g(rng)};
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const float n[3] = {float(v[0] / len), float(v[1] / len), float(v[2] / len)};
    float m[3];
    UnpackNormal(PackNormal(n), m);
    EXPECT_NEAR(m[0] * m[0] + m[1] * m[1] + m[2] * m[2], 1.0, 1e-5);
    EXPECT_LE(std::abs(m[2] - n[2]), 1.0 / 65535 + 1e-6) << i;
    const double s = std::sqrt(1.0 - double(n[2]) * n[2]);
    if (s > 1e-2) {
      double d = std::atan2(m[0], m[1]) - std::atan2(n[0], n[1]);
      d = std::remainder(d, 2 * kPi);
      EXPECT_LE(std::abs(d), kPi / 65535 + 2e-6 / s) << i;
    }
  }
}

struct RoundTripCase {
  int version;
  bool gzip;
};
class PtcRoundTrip : public testing::TestWithParam<RoundTripCase> {};

TEST_P(PtcRoundTrip, EveryTypeSurvives) {
  const auto [version, gzip] = GetParam();
  const std::string path = Scratch("rt_v" + std::to_string(version) + (gzip ? "_gz" : "") + ".ptc");
  PtcHeader h = AllTypesHeader();
  std::mt19937 rng(version * 2 + gzip);
  std::uniform_real_distribution<float> u(-10, 10);
  const int n = 1000;
  std::vector<float> pos(3 * n), nrm(3 * n), rad(n), data(size_t(n) * h.datasize);
  for (auto& x : pos) x = u(rng);
  for (auto& x : nrm) x = u(rng);
  for (auto& x : rad) x = std::abs(u(rng)) * 0.01f;
  for (auto& x : data) x = u(rng);
  nrm[0] = nrm[1] = nrm[2] = 0;  // one zero normal
  {
    auto w = PtcWriter::Create(path, h, {version, gzip});
    ASSERT_TRUE(w) << w.message();
    for (int i = 0; i < n; ++i)
      ASSERT_TRUE(w->WritePoint(&pos[3 * i], &nrm[3 * i], rad[i], &data[size_t(i) * h.datasize]).ok());
    ASSERT_TRUE(w->Finish().ok());
  }
  const auto bytes = test::ReadFile(path);
  ASSERT_GE(bytes.size(), 2u);
  EXPECT_EQ(bytes[0] == 0x1f && bytes[1] == 0x8b, gzip);

  auto r = PtcReader::Open(path);
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->compressed(), gzip);
  const PtcHeader& g = r->header();
  EXPECT_EQ(g.version, version);
  EXPECT_EQ(g.numPoints, uint64_t(n));
  EXPECT_TRUE(g.SameVariables(h));
  EXPECT_EQ(g.datasize, h.datasize);
  EXPECT_EQ(g.world2eye, h.world2eye);
  EXPECT_EQ(g.world2ndc, h.world2ndc);
  EXPECT_EQ(g.format, h.format);
  if (version >= 1) {
    EXPECT_EQ(g.unknownV1, h.unknownV1);
    EXPECT_EQ(g.unknownAfterSpecs, h.unknownAfterSpecs);
  }
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f}, maxR = 0;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], pos[3 * i + k]);
      hi[k] = std::max(hi[k], pos[3 * i + k]);
    }
    maxR = std::max(maxR, rad[i]);
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(g.bbox[k], lo[k]);
    EXPECT_EQ(g.bbox[3 + k], hi[k]);
  }
  if (version == 2) {
    EXPECT_EQ(g.maxRadius, maxR);
  }

  std::vector<float> d(size_t(h.datasize));
  for (int i = 0; i < n; ++i) {
    float p[3], nn[3], r0;
    auto more = r->ReadPoint(p, nn, &r0, d.data());
    ASSERT_TRUE(more) << more.message();
    ASSERT_TRUE(*more);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(p[k], pos[3 * i + k]);
    float expect[3];
    UnpackNormal(PackNormal(&nrm[3 * i]), expect);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(nn[k], expect[k]);
    EXPECT_EQ(r0, rad[i]);
    for (int k = 0; k < h.datasize; ++k) ASSERT_EQ(d[k], data[size_t(i) * h.datasize + k]);
  }
  auto end = r->ReadPoint(nullptr, nullptr, nullptr, nullptr);
  ASSERT_TRUE(end) << end.message();
  EXPECT_FALSE(*end);

  // And through the structure-of-arrays loader.
  auto cloud = LoadPtc(path);
  ASSERT_TRUE(cloud) << cloud.message();
  ASSERT_EQ(cloud->size(), size_t(n));
  const int xf = cloud->ChannelIndex("xform");
  ASSERT_GE(xf, 0);
  EXPECT_EQ(cloud->channels[xf][16 * 7 + 3], data[size_t(7) * h.datasize + 13 + 3]);
  EXPECT_EQ(cloud->channels[cloud->ChannelIndex("Cs")][3 * 9 + 2], data[size_t(9) * h.datasize + 1 + 2]);
}

INSTANTIATE_TEST_SUITE_P(AllVersions, PtcRoundTrip,
                         testing::Values(RoundTripCase{0, false}, RoundTripCase{1, false}, RoundTripCase{2, false},
                                         RoundTripCase{0, true}, RoundTripCase{1, true}, RoundTripCase{2, true}),
                         [](const auto& info) {
                           return "v" + std::to_string(info.param.version) + (info.param.gzip ? "_gzip" : "_plain");
                         });

// ------------------------------------------------------------------ golden files
//
// Built field by field from the table in docs/ptc.md, never by our writer.
// Two points, variables "float area" and "color Cs".
struct GoldenPoint {
  float p[3];
  uint16_t phi, z;
  float r;
  float data[4];
};
const GoldenPoint kGolden[2] = {
    {{1, 2, 3}, 32768, 65535, 0.5f, {0.25f, 1, 0, 0}},   // normal (0, 0, 1)
    {{-1, 0, 4}, 49151, 32768, 0.125f, {2, 0, 1, 0.5f}},  // normal ~(1, 0, 0)
};

std::vector<uint8_t> GoldenFile(int version) {
  Bytes b;
  b.Str("pptc").I32(version).F64(2.0);
  EXPECT_EQ(b.size(), 0x10u);
  for (float v : {-1.f, 0.f, 3.f, 1.f, 2.f, 4.f}) b.F32(v);  // bbox
  if (version >= 1) {
    EXPECT_EQ(b.size(), 0x28u);
    for (float v : {1.f, 2.f, 3.f, 4.f}) b.F32(v);
  }
  if (version >= 2) {
    EXPECT_EQ(b.size(), 0x38u);
    b.F32(0.5f);  // max radius
    for (int i = 0; i < 32; ++i) b.Raw("\xEF\xBE\xAD\xDE", 4);
  }
  EXPECT_EQ(b.size(), version == 0 ? 0x28u : version == 1 ? 0x38u : 0xBCu);
  for (int i = 0; i < 16; ++i) b.F32(i % 5 == 0 ? 1.f : 0.f);  // world2eye: identity
  for (int i = 0; i < 16; ++i) b.F32(float(i));                 // world2ndc
  EXPECT_EQ(b.size(), version == 0 ? 0xA8u : version == 1 ? 0xB8u : 0x13Cu);
  b.F32(320).F32(240).F32(1);
  b.I32(2).I32(4);
  EXPECT_EQ(b.size(), version == 0 ? 0xBCu : version == 1 ? 0xCCu : 0x150u);
  b.Str("float area\ncolor Cs\n");
  if (version >= 1) b.F32(5).F32(6);
  for (const GoldenPoint& g : kGolden) {
    b.F32(g.p[0]).F32(g.p[1]).F32(g.p[2]).U16(g.phi).U16(g.z).F32(g.r);
    for (float v : g.data) b.F32(v);
  }
  return b.b;
}

class PtcGolden : public testing::TestWithParam<int> {};

TEST_P(PtcGolden, ReaderParsesHandBuiltFile) {
  const int version = GetParam();
  const auto bytes = GoldenFile(version);
  auto r = PtcReader::OpenMemory(bytes.data(), bytes.size(), "golden.ptc");
  ASSERT_TRUE(r) << r.message();
  const PtcHeader& h = r->header();
  EXPECT_EQ(h.version, version);
  EXPECT_EQ(h.numPoints, 2u);
  EXPECT_EQ(h.bbox, (std::array<float, 6>{-1, 0, 3, 1, 2, 4}));
  EXPECT_EQ(h.world2eye, PtcHeader::Identity());
  EXPECT_EQ(h.world2ndc[7], 7.f);
  EXPECT_EQ(h.format, (std::array<float, 3>{320, 240, 1}));
  ASSERT_EQ(h.variables.size(), 2u);
  EXPECT_EQ(h.variables[1].name, "Cs");
  EXPECT_EQ(h.variables[1].type, PtcType::Color);
  EXPECT_EQ(h.variables[1].offset, 1);
  EXPECT_EQ(h.datasize, 4);
  if (version >= 1) {
    EXPECT_EQ(h.unknownV1, (std::array<float, 4>{1, 2, 3, 4}));
    EXPECT_EQ(h.unknownAfterSpecs, (std::array<float, 2>{5, 6}));
  }
  if (version == 2) {
    EXPECT_EQ(h.maxRadius, 0.5f);
  }
  for (const GoldenPoint& g : kGolden) {
    float p[3], n[3], rad, d[4];
    auto more = r->ReadPoint(p, n, &rad, d);
    ASSERT_TRUE(more && *more) << (more ? "" : more.message());
    EXPECT_EQ(p[0], g.p[0]);
    EXPECT_EQ(p[2], g.p[2]);
    EXPECT_EQ(rad, g.r);
    EXPECT_EQ(d[3], g.data[3]);
    EXPECT_NEAR(std::abs(n[0]) + std::abs(n[2]), 1, 1e-4);
  }
  auto end = r->ReadPoint(nullptr, nullptr, nullptr, nullptr);
  ASSERT_TRUE(end);
  EXPECT_FALSE(*end);
}

TEST_P(PtcGolden, WriterProducesTheSameBytes) {
  const int version = GetParam();
  PtcHeader h;
  ASSERT_TRUE(h.AddVariable(PtcType::Float, "area").ok());
  ASSERT_TRUE(h.AddVariable(PtcType::Color, "Cs").ok());
  for (int i = 0; i < 16; ++i) h.world2ndc[i] = float(i);
  h.format = {320, 240, 1};
  h.unknownV1 = {1, 2, 3, 4};
  h.unknownAfterSpecs = {5, 6};
  const std::string path = Scratch("golden_v" + std::to_string(version) + ".ptc");
  auto w = PtcWriter::Create(path, h, {version, false});
  ASSERT_TRUE(w) << w.message();
  const float normals[2][3] = {{0, 0, 1}, {1, 0, 0}};
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(w->WritePoint(kGolden[i].p, normals[i], kGolden[i].r, kGolden[i].data).ok());
  ASSERT_TRUE(w->Finish().ok());
  EXPECT_EQ(test::ReadFile(path), GoldenFile(version));
}

TEST_P(PtcGolden, GzipOfGoldenReadsTheSame) {
  const auto gz = Gzip(GoldenFile(GetParam()));
  const std::string path = Scratch("golden_gz_v" + std::to_string(GetParam()) + ".bin");  // name says nothing
  test::WriteFile(path, gz);
  auto cloud = LoadPtc(path);
  ASSERT_TRUE(cloud) << cloud.message();
  ASSERT_EQ(cloud->size(), 2u);
  EXPECT_EQ(cloud->positions[1], Vec3(-1, 0, 4));
  EXPECT_EQ(cloud->channels[1][3 + 2], 0.5f);
}

INSTANTIATE_TEST_SUITE_P(Versions, PtcGolden, testing::Values(0, 1, 2));

// ------------------------------------------------------------------ bad input

std::string OpenError(const std::vector<uint8_t>& bytes) {
  auto r = PtcReader::OpenMemory(bytes.data(), bytes.size(), "bad.ptc");
  if (!r) return r.message();
  for (;;) {
    auto more = r->ReadPoint(nullptr, nullptr, nullptr, nullptr);
    if (!more) return more.message();
    if (!*more) return "ok";
  }
}

template <typename T>
void Poke(std::vector<uint8_t>& b, size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
}

TEST(PtcBadInput, WrongMagic) {
  auto b = GoldenFile(0);
  b[0] = 'X';
  EXPECT_EQ(OpenError(b), "bad.ptc: byte 0: not a point cloud: magic is 'Xptc', expected 'pptc'");
  EXPECT_EQ(OpenError({}), "bad.ptc: byte 0: not a point cloud: magic is '', expected 'pptc'");
}

TEST(PtcBadInput, UnknownVersion) {
  auto b = GoldenFile(0);
  Poke<int32_t>(b, 4, 3);
  EXPECT_EQ(OpenError(b), "bad.ptc: byte 4: unsupported version 3 (versions 0, 1 and 2 of unorganized point "
                          "clouds are supported; organized clouds are not)");
}

TEST(PtcBadInput, UnknownType) {
  auto b = GoldenFile(1);
  const size_t at = 0xCC + std::string("float area\n").size();
  std::memcpy(b.data() + at, "colr", 4);  // "colrr Cs"
  EXPECT_EQ(OpenError(b), "bad.ptc: byte " + std::to_string(at) + ": unknown variable type 'colrr'");
}

TEST(PtcBadInput, DatasizeDisagrees) {
  auto b = GoldenFile(2);
  Poke<int32_t>(b, 0x14C, 5);
  EXPECT_EQ(OpenError(b), "bad.ptc: byte 332: datasize 5 disagrees with the variable types, which add up to 4 floats");
}

TEST(PtcBadInput, TruncatedPointData) {
  auto b = GoldenFile(0);
  b.resize(b.size() - 3);
  const size_t header = 0xBC + 20;
  EXPECT_EQ(OpenError(b), "bad.ptc: byte " + std::to_string(header + 36) +
                              ": truncated point data: the header claims 2 points but only 1 are readable "
                              "(69 bytes of point data, 36 per point)");
  // The same file compressed: found while streaming, at the same offset.
  EXPECT_EQ(OpenError(Gzip(b)), "bad.ptc: byte " + std::to_string(header + 36) +
                                    ": truncated point data: the header claims 2 points but only 1 are readable");
}

TEST(PtcBadInput, TrailingGarbage) {
  auto b = GoldenFile(0);
  const size_t end = b.size();
  b.insert(b.end(), {1, 2, 3, 4, 5});
  EXPECT_EQ(OpenError(b), "bad.ptc: byte " + std::to_string(end) + ": 5 bytes of trailing data after the last of 2 points");
  EXPECT_EQ(OpenError(Gzip(b)),
            "bad.ptc: byte " + std::to_string(end) + ": 5 bytes of trailing data after the last of 2 points");
}

TEST(PtcBadInput, CountFarLargerThanFile) {
  auto b = GoldenFile(0);
  Poke<double>(b, 8, 1e15);
  EXPECT_EQ(OpenError(b), "bad.ptc: byte 280: truncated point data: the header claims 1000000000000000 points but "
                          "only 2 are readable (72 bytes of point data, 36 per point)");
  // gzip: the claim cannot be checked up front; loading must not allocate for it.
  const auto gz = Gzip(b);
  auto r = PtcReader::OpenMemory(gz.data(), gz.size(), "bad.ptc");
  ASSERT_TRUE(r) << r.message();
  auto cloud = LoadPtc(*r);
  ASSERT_FALSE(cloud);
  EXPECT_EQ(cloud.message(), "bad.ptc: byte 280: truncated point data: the header claims 1000000000000000 points "
                             "but only 2 are readable");
}

TEST(PtcBadInput, InvalidCount) {
  for (double c : {-1.0, 2.5, std::nan(""), 1e300}) {
    auto b = GoldenFile(0);
    Poke<double>(b, 8, c);
    EXPECT_NE(OpenError(b).find("bad.ptc: byte 8: invalid point count"), std::string::npos) << c;
  }
}

TEST(PtcBadInput, NaNPosition) {
  auto b = GoldenFile(0);
  const size_t second = 0xBC + 20 + 36;
  Poke<float>(b, second + 4, std::nanf(""));
  EXPECT_EQ(OpenError(b), "bad.ptc: byte " + std::to_string(second) + ": point 1 has a non-finite position (-1 nan 4)");
  auto c = GoldenFile(0);
  Poke<float>(c, 0xBC + 20 + 16, INFINITY);
  EXPECT_EQ(OpenError(c), "bad.ptc: byte " + std::to_string(0xBC + 20 + 16) + ": point 0 has a non-finite radius");
}

TEST(PtcBadInput, TruncatedHeaderAndSpecs) {
  auto b = GoldenFile(0);
  b.resize(100);
  EXPECT_EQ(OpenError(b), "bad.ptc: byte 100: file ends inside the header (version 0 needs 188 bytes before the "
                          "variable specs)");
  auto c = GoldenFile(0);
  c.resize(0xBC + 13);
  EXPECT_EQ(OpenError(c), "bad.ptc: byte 201: file ends inside variable spec 2 of 2");
  auto d = GoldenFile(1);
  d.resize(0xCC + 20 + 3);
  EXPECT_EQ(OpenError(d), "bad.ptc: byte 224: file ends inside the header (8 bytes after the variable specs)");
}

TEST(PtcBadInput, HostileVariableCounts) {
  auto b = GoldenFile(0);
  Poke<int32_t>(b, 0xB4, 1 << 30);
  EXPECT_EQ(OpenError(b), "bad.ptc: byte 180: invalid number of variables 1073741824 (0 to 4096 allowed)");
  auto c = GoldenFile(0);
  Poke<int32_t>(c, 0xB8, -4);
  EXPECT_EQ(OpenError(c), "bad.ptc: byte 184: negative datasize -4");
  auto d = GoldenFile(0);
  d[0xBC + 5] = '\n';  // "float\narea..." : a spec without a name
  EXPECT_EQ(OpenError(d), "bad.ptc: byte 188: variable spec 'float' is not '<type> <name>'");
  auto e = GoldenFile(0);
  std::memcpy(e.data() + 0xBC + 11, "float ar", 8);  // "float area\nfloat area..." duplicate name
  EXPECT_NE(OpenError(e).find("bad.ptc: byte"), std::string::npos);
}

TEST(PtcBadInput, CorruptGzip) {
  auto gz = Gzip(GoldenFile(0));
  gz[gz.size() / 2] ^= 0xFF;
  gz[gz.size() / 2 + 1] ^= 0x55;
  const std::string m = OpenError(gz);
  EXPECT_EQ(m.rfind("bad.ptc: byte ", 0), 0u) << m;
  auto cut = Gzip(GoldenFile(0));
  cut.resize(cut.size() - 12);
  EXPECT_NE(OpenError(cut), "ok");
}

TEST(PtcBadInput, FileErrors) {
  auto r = PtcReader::Open(Scratch("does_not_exist.ptc"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.message(), Scratch("does_not_exist.ptc") + ": cannot open: No such file or directory");
  auto d = PtcReader::Open(test::ScratchDir());
  ASSERT_FALSE(d);
  EXPECT_EQ(d.message(), test::ScratchDir() + ": is a directory");
}

// ------------------------------------------------------------------ writer

TEST(PtcWriter, InterruptedWriterLeavesPreviousFile) {
  const std::string path = Scratch("atomic.ptc");
  test::WriteFile(path, GoldenFile(0));
  for (bool gzip : {false, true}) {
    PtcHeader h;
    ASSERT_TRUE(h.AddVariable(PtcType::Float, "x").ok());
    auto w = PtcWriter::Create(path, h, {0, gzip});
    ASSERT_TRUE(w);
    const float p[3] = {1, 2, 3}, x = 1;
    ASSERT_TRUE(w->WritePoint(p, nullptr, 1, &x).ok());
    // destroyed without Finish
  }
  EXPECT_EQ(test::ReadFile(path), GoldenFile(0));
  for (const auto& e : std::filesystem::directory_iterator(test::ScratchDir()))
    EXPECT_EQ(e.path().filename().string().find(".atomic.ptc"), std::string::npos) << e.path();
}

TEST(PtcWriter, RejectsBadPoints) {
  PtcHeader h;
  auto w = PtcWriter::Create(Scratch("reject.ptc"), h);
  ASSERT_TRUE(w);
  const float nanp[3] = {0, std::nanf(""), 0}, ok[3] = {0, 0, 0};
  EXPECT_FALSE(w->WritePoint(nanp, nullptr, 1, nullptr).ok());
  EXPECT_FALSE(w->WritePoint(ok, nullptr, INFINITY, nullptr).ok());
  EXPECT_TRUE(w->WritePoint(ok, nullptr, 1, nullptr).ok());
  EXPECT_TRUE(w->Finish().ok());
  EXPECT_FALSE(w->Finish().ok());
  EXPECT_FALSE(PtcWriter::Create(Scratch("v3.ptc"), h, {3, false}));
  auto cloud = LoadPtc(Scratch("reject.ptc"));
  ASSERT_TRUE(cloud);
  EXPECT_EQ(cloud->size(), 1u);
}

TEST(PtcWriter, EmptyCloud) {
  PtcHeader h;
  ASSERT_TRUE(h.AddVariable(PtcType::Color, "Ci").ok());
  const std::string path = Scratch("empty.ptc");
  auto w = PtcWriter::Create(path, h, {0, true});
  ASSERT_TRUE(w);
  ASSERT_TRUE(w->Finish().ok());
  auto cloud = LoadPtc(path);
  ASSERT_TRUE(cloud) << cloud.message();
  EXPECT_EQ(cloud->size(), 0u);
  EXPECT_EQ(cloud->header.datasize, 3);
}

TEST(PtcCloud, SaveAndLoad) {
  PtcCloud c;
  ASSERT_TRUE(c.header.AddVariable(PtcType::Float, "coeff_00").ok());
  ASSERT_TRUE(c.header.AddVariable(PtcType::Vector, "dir").ok());
  c.channels.resize(2);
  for (int i = 0; i < 50; ++i) {
    c.positions.emplace_back(i, 2 * i, -i);
    c.normals.emplace_back(0, 0, 1);
    c.radii.push_back(0.1f * i);
    c.channels[0].push_back(float(i));
    for (int k = 0; k < 3; ++k) c.channels[1].push_back(float(i * 3 + k));
  }
  const std::string path = Scratch("soa.ptc");
  ASSERT_TRUE(SavePtc(path, c, {1, false}).ok());
  auto d = LoadPtc(path);
  ASSERT_TRUE(d) << d.message();
  EXPECT_EQ(d->positions, c.positions);
  EXPECT_EQ(d->radii, c.radii);
  EXPECT_EQ(d->channels, c.channels);
  EXPECT_EQ(d->header.version, 1);
  c.channels[1].pop_back();
  EXPECT_FALSE(SavePtc(path, c).ok());
}

}  // namespace
}  // namespace shl
