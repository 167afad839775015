// The Ptc* C API, used exactly as Kranzler 2011, ch. 4.1.1 uses it: the
// listing's statements are kept verbatim (including reading nvars/vartypes
// through PtcGetPointCloudInfo, closing the input before creating the output
// with its vartypes/varnames, and string-literal requests).
#include <pointcloud.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "ptc/ptcfile.h"
#include "tests/unit/ptc/testutil.h"

extern "C" int ShlPtcCApiFromC(const char* path, int* npoints, float* firstRadius);

namespace shl {
namespace {

// Writes a small cloud with 16 SH coefficients plus a colour.
void MakeInput(const std::string& path, int npoints) {
  PtcHeader h;
  for (int i = 0; i < 16; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "coeff_%02d", i);
    ASSERT_TRUE(h.AddVariable(PtcType::Float, name).ok());
  }
  ASSERT_TRUE(h.AddVariable(PtcType::Color, "Cs").ok());
  h.world2eye[12] = 5;
  h.world2ndc[0] = 0.5f;
  h.format = {512, 256, 1};
  auto w = PtcWriter::Create(path, h);
  ASSERT_TRUE(w);
  std::vector<float> d(19);
  for (int i = 0; i < npoints; ++i) {
    const float p[3] = {float(i), 1, 2}, n[3] = {0, 1, 0};
    for (int k = 0; k < 19; ++k) d[k] = float(i * 100 + k);
    ASSERT_TRUE(w->WritePoint(p, n, 0.5f + i, d.data()).ok());
  }
  ASSERT_TRUE(w->Finish().ok());
}

// The thesis' tool, step by step: read every point, change the data, write a
// new cloud with the same header.
int ThesisTool(char* inputName, const char* filename) {
  PtcPointCloud m_cloud = PtcSafeOpenPointCloudFile(inputName);
  if (!m_cloud) return -1;

  float world2eye[16], world2ndc[16], format[3];
  char** m_vartypes;
  char** m_varnames;
  int datasize, m_nvars, npoints;
  PtcGetPointCloudInfo(m_cloud, "world2eye", world2eye);
  PtcGetPointCloudInfo(m_cloud, "world2ndc", world2ndc);
  PtcGetPointCloudInfo(m_cloud, "format", format);
  PtcGetPointCloudInfo(m_cloud, "nvars", &m_nvars);
  PtcGetPointCloudInfo(m_cloud, "vartypes", &m_vartypes);
  PtcGetPointCloudInfo(m_cloud, "varnames", &m_varnames);
  PtcGetPointCloudInfo(m_cloud, "datasize", &datasize);
  PtcGetPointCloudInfo(m_cloud, "npoints", &npoints);

  float m_point[3], m_normal[3], radius;
  float* m_data = (float*)malloc(datasize * sizeof(float));
  std::vector<float> points, normals, radii, new_data_all;
  for (int i = 0; i < npoints; ++i) {
    PtcReadDataPoint(m_cloud, m_point, m_normal, &radius, m_data);
    // copy the data into buffers for use in other calculations
    points.insert(points.end(), m_point, m_point + 3);
    normals.insert(normals.end(), m_normal, m_normal + 3);
    radii.push_back(radius);
    for (int k = 0; k < datasize; ++k) new_data_all.push_back(2 * m_data[k]);
  }
  PtcClosePointCloudFile(m_cloud);

  PtcPointCloud outptc = PtcCreatePointCloudFile((char*)filename, m_nvars, m_vartypes, m_varnames, world2eye,
                                                 world2ndc, format);
  if (!outptc) return -2;
  int failures = 0;
  for (int p = 0; p < npoints; ++p) {
    float* point = &points[3 * p];
    float* normal = &normals[3 * p];
    float* new_data = &new_data_all[size_t(p) * datasize];
    radius = radii[p];
    if (!PtcWriteDataPoint(outptc, point, normal, radius, new_data)) {
      fprintf(stderr, "Unable to write into output file '%s'", filename);
      ++failures;
    }
  }
  PtcFinishPointCloudFile(outptc);
  free(m_data);
  return failures;
}

TEST(PtcCApi, ThesisListingRoundTrip) {
  std::string in = test::Scratch("capi_in.ptc");
  const std::string out = test::Scratch("capi_out.ptc");
  MakeInput(in, 40);
  ASSERT_EQ(ThesisTool(in.data(), out.c_str()), 0);

  auto cloud = LoadPtc(out);
  ASSERT_TRUE(cloud) << cloud.message();
  ASSERT_EQ(cloud->size(), 40u);
  EXPECT_EQ(cloud->header.world2eye[12], 5.f);
  EXPECT_EQ(cloud->header.world2ndc[0], 0.5f);
  EXPECT_EQ(cloud->header.format, (std::array<float, 3>{512, 256, 1}));
  ASSERT_EQ(cloud->header.variables.size(), 17u);
  EXPECT_EQ(cloud->header.variables[15].name, "coeff_15");
  EXPECT_EQ(cloud->header.variables[16].type, PtcType::Color);
  EXPECT_EQ(cloud->positions[7], Vec3(7, 1, 2));
  EXPECT_EQ(cloud->radii[7], 7.5f);
  EXPECT_EQ(cloud->channels[3][7], 2.f * (700 + 3));
  EXPECT_EQ(cloud->channels[16][3 * 7 + 2], 2.f * (700 + 18));
  EXPECT_NEAR(cloud->normals[7].y, 1, 1e-6);
}

TEST(PtcCApi, EveryInfoRequest) {
  const std::string in = test::Scratch("capi_info.ptc");
  MakeInput(in, 3);
  int nvars = 0;
  char* types[64];
  char* names[64];
  PtcPointCloud c = PtcOpenPointCloudFile(in.c_str(), &nvars, types, names);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(nvars, 17);
  EXPECT_STREQ(types[16], "color");
  EXPECT_STREQ(names[0], "coeff_00");
  int npoints = 0, datasize = 0, n2 = 0;
  float bbox[6], w2e[16], w2n[16], format[3];
  char **vt = nullptr, **vn = nullptr;
  EXPECT_EQ(PtcGetPointCloudInfo(c, "npoints", &npoints), 1);
  EXPECT_EQ(PtcGetPointCloudInfo(c, "bbox", bbox), 1);
  EXPECT_EQ(PtcGetPointCloudInfo(c, "datasize", &datasize), 1);
  EXPECT_EQ(PtcGetPointCloudInfo(c, "world2eye", w2e), 1);
  EXPECT_EQ(PtcGetPointCloudInfo(c, "world2ndc", w2n), 1);
  EXPECT_EQ(PtcGetPointCloudInfo(c, "format", format), 1);
  EXPECT_EQ(PtcGetPointCloudInfo(c, "nvars", &n2), 1);
  EXPECT_EQ(PtcGetPointCloudInfo(c, "vartypes", &vt), 1);
  EXPECT_EQ(PtcGetPointCloudInfo(c, "varnames", &vn), 1);
  EXPECT_EQ(PtcGetPointCloudInfo(c, "nonsense", &n2), 0);
  EXPECT_EQ(PtcGetPointCloudInfo(c, "npoints", nullptr), 0);
  EXPECT_EQ(npoints, 3);
  EXPECT_EQ(datasize, 19);
  EXPECT_EQ(n2, 17);
  EXPECT_EQ(bbox[0], 0.f);
  EXPECT_EQ(bbox[3], 2.f);
  EXPECT_EQ(bbox[5], 2.f);
  EXPECT_EQ(w2e[12], 5.f);
  EXPECT_EQ(w2n[0], 0.5f);
  EXPECT_EQ(format[0], 512.f);
  EXPECT_STREQ(vt[3], "float");
  EXPECT_STREQ(vn[16], "Cs");
  float p[3], n[3], r, d[19];
  int read = 0;
  while (PtcReadDataPoint(c, p, n, &r, d)) ++read;
  EXPECT_EQ(read, 3);
  EXPECT_EQ(d[18], 218.f);
  PtcClosePointCloudFile(c);
}

TEST(PtcCApi, FailuresAreCodesNotCrashes) {
  struct Quiet : ErrorHandler {
    std::vector<std::string> seen;
    void Report(const Diagnostic& d) override { seen.push_back(d.ToString()); }
  } quiet;
  ScopedErrorHandler scope(&quiet);
  EXPECT_EQ(PtcSafeOpenPointCloudFile(test::Scratch("nope.ptc").c_str()), nullptr);
  EXPECT_EQ(PtcSafeOpenPointCloudFile((char*)nullptr), nullptr);
  ASSERT_FALSE(quiet.seen.empty());
  EXPECT_NE(quiet.seen[0].find("nope.ptc: cannot open"), std::string::npos);
  float p[3] = {0, 0, 0};
  EXPECT_EQ(PtcReadDataPoint(nullptr, p, p, p, p), 0);
  EXPECT_EQ(PtcWriteDataPoint(nullptr, p, p, 1, p), 0);
  EXPECT_EQ(PtcGetPointCloudInfo(nullptr, "npoints", p), 0);
  PtcFinishPointCloudFile(nullptr);
  PtcClosePointCloudFile(nullptr);
  const char* types[] = {"float", "banana"};
  const char* names[] = {"a", "b"};
  EXPECT_EQ(PtcCreatePointCloudFile(test::Scratch("bad_type.ptc").c_str(), 2, (char**)types, (char**)names, nullptr,
                                    nullptr, nullptr),
            nullptr);
  EXPECT_NE(quiet.seen.back().find("unknown variable type 'banana'"), std::string::npos);

  // A reader handle is not a writer handle, and vice versa.
  const std::string in = test::Scratch("capi_kinds.ptc");
  MakeInput(in, 2);
  PtcPointCloud r = PtcSafeOpenPointCloudFile(in.c_str());
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(PtcWriteDataPoint(r, p, p, 1, p), 0);
  PtcClosePointCloudFile(r);

  // A NaN point is refused with 0, the file still finishes.
  const char* t1[] = {"float"};
  const char* n1[] = {"x"};
  PtcPointCloud w = PtcCreatePointCloudFile(test::Scratch("capi_nan.ptc").c_str(), 1, (char**)t1, (char**)n1,
                                            nullptr, nullptr, nullptr);
  ASSERT_NE(w, nullptr);
  float bad[3] = {0, NAN, 0}, x = 1;
  EXPECT_EQ(PtcWriteDataPoint(w, bad, nullptr, 1, &x), 0);
  EXPECT_EQ(PtcWriteDataPoint(w, p, nullptr, 1, &x), 1);
  PtcFinishPointCloudFile(w);
  auto cloud = LoadPtc(test::Scratch("capi_nan.ptc"));
  ASSERT_TRUE(cloud);
  EXPECT_EQ(cloud->size(), 1u);
}

TEST(PtcCApi, HeaderCompilesAsC) {
  const std::string in = test::Scratch("capi_c.ptc");
  MakeInput(in, 5);
  int npoints = 0;
  float r = 0;
  EXPECT_EQ(ShlPtcCApiFromC(in.c_str(), &npoints, &r), 5);
  EXPECT_EQ(npoints, 5);
  EXPECT_EQ(r, 0.5f);
}

}  // namespace
}  // namespace shl
