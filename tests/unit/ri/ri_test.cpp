// Tests of the RIB front end: lexer, parser, parameter checks, archives,
// writer round trips, binary and gzip RIB.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "renderer/ri/parser.h"
#include "renderer/ri/requests.h"
#include "renderer/ri/writer.h"
#include "tests/unit/ri/testutil.h"

namespace shl::ri {
namespace {

namespace fs = std::filesystem;

using test::Diagnostics;
using test::ReadFile;
using test::Recorder;
using test::RunCatrib;
using test::TempDir;
using test::WriteText;

FrontendOptions NoComments() {
  FrontendOptions o;
  o.keepComments = false;
  return o;
}

Status Parse(std::string_view rib, Recorder& rec, FrontendOptions o = NoComments()) {
  return ParseRibString(rib, rec, o, "test.rib");
}

std::string Write(const std::vector<RiRequest>& requests, WriterOptions wo = {}) {
  std::string out;
  RibWriter w(&out, wo);
  for (auto& r : requests) w.Request(r);
  EXPECT_TRUE(w.Close().ok());
  return out;
}

TEST(RiLexer, NumberNotations) {
  Recorder rec;
  ASSERT_TRUE(Parse("Translate 1. .5 -2e-1\nScale +3 1E2 -0.25e+1\nRotate 45 0 0 1\n", rec).ok());
  ASSERT_EQ(rec.requests.size(), 3u);
  EXPECT_FLOAT_EQ(rec.requests[0].args[0].f, 1.0f);
  EXPECT_FLOAT_EQ(rec.requests[0].args[1].f, 0.5f);
  EXPECT_FLOAT_EQ(rec.requests[0].args[2].f, -0.2f);
  EXPECT_FLOAT_EQ(rec.requests[1].args[0].f, 3.0f);
  EXPECT_FLOAT_EQ(rec.requests[1].args[1].f, 100.0f);
  EXPECT_FLOAT_EQ(rec.requests[1].args[2].f, -2.5f);
  EXPECT_FLOAT_EQ(rec.requests[2].args[0].f, 45.0f);
}

TEST(RiLexer, StringEscapesAndContinuations) {
  Recorder rec;
  ASSERT_TRUE(Parse("Surface \"a\\\"b\\\\c\\nd\\101\\tx\"\nSurface \"long\\\nname\"\nSurface \"\"\n", rec).ok());
  ASSERT_EQ(rec.requests.size(), 3u);
  EXPECT_EQ(rec.requests[0].args[0].s, "a\"b\\c\ndA\tx");
  EXPECT_EQ(rec.requests[1].args[0].s, "longname");
  EXPECT_EQ(rec.requests[2].args[0].s, "");
}

TEST(RiLexer, CommentsAndStructureComments) {
  Recorder rec;
  FrontendOptions o;
  ASSERT_TRUE(Parse("##RenderMan RIB\n# plain\nWorldBegin # trailing\nWorldEnd\n", rec, o).ok());
  ASSERT_EQ(rec.requests.size(), 5u);
  EXPECT_EQ(rec.requests[0].args[0].s, "structure");
  EXPECT_EQ(rec.requests[0].args[1].s, "RenderMan RIB");
  EXPECT_EQ(rec.requests[1].args[1].s, " plain");
  EXPECT_EQ(rec.requests[2].id, RequestId::WorldBegin);
  EXPECT_EQ(rec.requests[3].args[1].s, " trailing");
  EXPECT_EQ(rec.requests[4].id, RequestId::WorldEnd);
}

TEST(RiParser, ThesisListing2_1) {
  Diagnostics diag;
  Recorder rec;
  std::string rib = ReadFile(SHL_SOURCE_DIR "/tests/unit/ri/data/sphere.rib");
  ASSERT_FALSE(rib.empty());
  ASSERT_TRUE(Parse(rib, rec).ok());
  EXPECT_TRUE(diag.messages.empty());
  using R = RequestId;
  std::vector<RequestId> want = {R::Display, R::Format, R::Projection, R::WorldBegin, R::LightSource,
                                 R::TransformBegin, R::Translate, R::AttributeBegin, R::Surface, R::Sphere,
                                 R::AttributeEnd, R::TransformEnd, R::WorldEnd};
  EXPECT_EQ(rec.Ids(), want);
  auto& display = rec.requests[0];
  EXPECT_EQ(display.args[0].s, "sphere.tif");
  EXPECT_EQ(display.args[1].s, "file");
  EXPECT_EQ(display.args[2].s, "rgba");
  EXPECT_EQ(rec.requests[1].args[0].i, 512);
  EXPECT_FLOAT_EQ(rec.requests[1].args[2].f, 1.0f);
  const Param* fov = rec.requests[2].params.Find("fov");
  ASSERT_NE(fov, nullptr);
  EXPECT_EQ(fov->floats, std::vector<float>{30});
  auto& light = rec.requests[4];
  EXPECT_EQ(light.args[0].s, "basicLight1");
  EXPECT_EQ(light.args[1].s, "1");
  EXPECT_EQ(light.args[1].i, 1);  // numeric handle
  EXPECT_FLOAT_EQ(light.params.GetFloat("intensity", 0), 0.8f);
  EXPECT_FLOAT_EQ(rec.requests[6].args[2].f, 5.0f);
  auto& sphere = rec.requests[9];
  EXPECT_FLOAT_EQ(sphere.args[0].f, 1);
  EXPECT_FLOAT_EQ(sphere.args[1].f, -1);
  EXPECT_FLOAT_EQ(sphere.args[2].f, 1);
  EXPECT_FLOAT_EQ(sphere.args[3].f, 360);
  // Line numbers of the requests.
  EXPECT_EQ(rec.where[9].line, 11);
  EXPECT_EQ(rec.where[9].column, 1);
  EXPECT_EQ(rec.where[9].file, "test.rib");
}

// One of every RIB request (ArchiveRecord comes from comments).
const char* kEveryRequest = R"RIB(version 3.04
Declare "Kq" "uniform float"
ErrorHandler "print"
Option "searchpath" "archive" ["/tmp"]
Option "user" "uniform integer[2] res" [3 4]
Format 640 480 1
FrameAspectRatio 1.3333
ScreenWindow -1.3333 1.3333 -1 1
CropWindow 0 1 0 0.5
Projection "perspective" "fov" [45]
Clipping 0.1 1000
ClippingPlane 0 0 1 0 0 -1
DepthOfField 22 45 1200
Shutter 0 1
PixelVariance 0.01
PixelSamples 4 4
PixelFilter "gaussian" 2 2
Exposure 1 2.2
Imager "background" "background" [0.1 0.2 0.3]
Quantize "rgba" 255 0 255 0.5
Display "out.exr" "openexr" "rgba"
Display "+aov.exr" "openexr" "color diffuse" "string compression" ["zip"]
DisplayChannel "color diffuse"
Hider "hidden" "jitter" [1]
ColorSamples [1 0 0 0 1 0 0 0 1] [1 0 0 0 1 0 0 0 1]
RelativeDetail 0.8
Camera "main"
FrameBegin 1
Resource "r1" "attributes" "string operation" ["save"]
ResourceBegin
ResourceEnd
IfBegin "$a == 1"
ElseIf "$a == 2"
Else
IfEnd
WorldBegin
AttributeBegin
Attribute "identifier" "name" ["obj1"]
Attribute "visibility" "camera" [1] "int trace" [0]
Attribute "cull" "hidden" [0]
Color [0.5 0.25 1]
Opacity 1 1 1
TextureCoordinates 0 0 1 0 0 1 1 1
LightSource "pointlight" 1 "from" [0 1 2] "intensity" [3]
AreaLightSource "arealight" "key"
Illuminate 1 0
Surface "plastic" "Kd" [0.5] "Kq" [2]
Displacement "bumpy"
Atmosphere "fog"
Interior "water"
Exterior "air"
Deformation "twist"
ShaderGroupBegin
ShaderLayer "surface" "texmap" "layer1" "string texturename" ["grid.tex"]
ShaderLayer "surface" "matte" "layer2" "Kd" [0.5]
ConnectShaderLayers "surface" "layer1" "Cout" "layer2" "Cs"
ShaderGroupEnd
ShadingRate 0.5
ShadingInterpolation "smooth"
Matte 0
Bound -1 1 -1 1 -1 1
Detail [-1 1 -1 1 -1 1]
DetailRange 0 0 10 20
GeometricApproximation "flatness" 0.5
Orientation "lh"
ReverseOrientation
Sides 2
Basis "b-spline" 1 "catmull-rom" 1
TrimCurve [1] [3] [0 0 0 1 1 1] [0] [1] [3] [0 1 0] [0 0 1] [1 1 1]
Identity
Transform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1]
ConcatTransform [2 0 0 0 0 2 0 0 0 0 2 0 1 2 3 1]
Perspective 90
Translate 1 2 3
Rotate 30 0 1 0
Scale 1 2 3
Skew 45 0 1 0 1 0 0
CoordinateSystem "cam"
ScopedCoordinateSystem "scoped"
CoordSysTransform "cam"
TransformBegin
Polygon "P" [0 0 0 1 0 0 1 1 0] "Cs" [1 0 0 0 1 0 0 0 1]
GeneralPolygon [4 3] "P" [0 0 0 1 0 0 1 1 0 0 1 0 0.1 0.1 0 0.2 0.1 0 0.2 0.2 0]
PointsPolygons [3 3] [0 1 2 0 2 3] "P" [0 0 0 1 0 0 1 1 0 0 1 0] "uniform float u" [1 2] "facevarying float f" [1 2 3 4 5 6]
PointsGeneralPolygons [2 1] [4 3 3] [0 1 2 3 4 5 6 0 1 2] "P" [0 0 0 1 0 0 1 1 0 0 1 0 0 0 0 0 0 0 0 0 0]
Patch "bilinear" "P" [0 0 0 1 0 0 0 1 0 1 1 0]
PatchMesh "bilinear" 3 "nonperiodic" 2 "nonperiodic" "P" [0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0] "uniform float u" [1 2]
NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 "P" [0 0 0 1 0 0 0 1 0 1 1 0]
SubdivisionMesh "catmull-clark" [4] [0 1 2 3] ["crease" "interpolateboundary"] [2 1 0 0] [0 1] [2.5] "P" [0 0 0 1 0 0 1 1 0 0 1 0]
Sphere 1 -1 1 360
Cone 2 1 360
Cylinder 1 -1 1 360
Hyperboloid 1 0 0 1 1 1 360
Paraboloid 1 0 1 360
Disk 0 1 360
Torus 1 0.25 0 360 360 "varying float v" [1 2 3 4]
Points "P" [0 0 0 1 1 1] "width" [0.1 0.2] "constantwidth" [0.5]
Curves "linear" [3] "nonperiodic" "P" [0 0 0 1 0 0 2 0 0] "width" [1 2 3]
Blobby 2 [1001 0 1001 16 0 2 0 1] [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] [] "varying float q" [1 2]
Procedural "DelayedReadArchive" ["sub.rib"] [-1 1 -1 1 -1 1]
Geometry "teapot"
ReadArchive "archive.rib"
TransformEnd
SolidBegin "union"
SolidEnd
ObjectBegin 7
ObjectEnd
ObjectInstance 7
MotionBegin [0 1]
Translate 0 0 0
Translate 0 0 1
MotionEnd
ArchiveBegin "inline"
Sphere 1 -1 1 360
ArchiveEnd
AttributeEnd
WorldEnd
FrameEnd
MakeTexture "a.tif" "a.tex" "periodic" "clamp" "gaussian" 2 2
MakeBump "b.tif" "b.tex" "black" "black" "box" 1 1
MakeLatLongEnvironment "e.tif" "e.env" "gaussian" 2 2
MakeCubeFaceEnvironment "px" "nx" "py" "ny" "pz" "nz" "c.env" 95 "gaussian" 2 2
MakeShadow "z.zfile" "z.shd"
MakeBrickMap ["a.ptc" "b.ptc"] "a.bkm" "maxerror" [0.002]
System "echo hi"
)RIB";

FrontendOptions PassThrough() {
  FrontendOptions o = NoComments();
  o.expandArchives = false;
  return o;
}

TEST(RiParser, EveryRequest) {
  Diagnostics diag;
  Recorder rec;
  Dictionary d;
  // "maxerror" is not predeclared: declare it for this test.
  std::string rib = std::string("Declare \"maxerror\" \"float\"\n") + kEveryRequest;
  Status s = Parse(rib, rec, PassThrough());
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_TRUE(diag.messages.empty()) << diag.messages[0];
  // Every request of the table except ArchiveRecord appears.
  std::vector<RequestId> ids = rec.Ids();
  std::set<RequestId> seen(ids.begin(), ids.end());
  for (int i = 0; i < int(RequestId::Count); ++i) {
    if (RequestId(i) == RequestId::ArchiveRecord) continue;
    EXPECT_TRUE(seen.count(RequestId(i))) << "missing " << RequestName(RequestId(i));
  }

  auto find = [&](RequestId id, int nth = 0) -> const RiRequest& {
    for (auto& r : rec.requests)
      if (r.id == id && nth-- == 0) return r;
    static RiRequest none;
    ADD_FAILURE() << "no " << RequestName(id);
    return none;
  };
  EXPECT_FLOAT_EQ(find(RequestId::Version).args[0].f, 3.04f);
  const Param* res = find(RequestId::Option, 1).params.Find("res");
  ASSERT_NE(res, nullptr);
  EXPECT_EQ(res->ints, (std::vector<int>{3, 4}));
  EXPECT_EQ(res->decl.arraySize, 2);
  EXPECT_TRUE(res->inlineDecl);
  EXPECT_EQ(find(RequestId::Display, 1).args[0].s, "+aov.exr");
  EXPECT_EQ(find(RequestId::Display, 1).params.GetString("compression", ""), "zip");
  EXPECT_EQ(find(RequestId::Quantize).args[2].i, 0);
  EXPECT_FLOAT_EQ(find(RequestId::Quantize).args[4].f, 0.5f);
  EXPECT_EQ(find(RequestId::Attribute, 1).params.GetInt("camera", -1), 1);
  EXPECT_EQ(find(RequestId::Attribute, 1).params.GetInt("trace", -1), 0);
  EXPECT_EQ(find(RequestId::Color).args[0].floats, (std::vector<float>{0.5f, 0.25f, 1}));
  EXPECT_EQ(find(RequestId::Opacity).args[0].floats, (std::vector<float>{1, 1, 1}));
  EXPECT_EQ(find(RequestId::AreaLightSource).args[1].s, "key");
  EXPECT_EQ(find(RequestId::AreaLightSource).args[1].i, 0);  // string handle
  EXPECT_EQ(find(RequestId::Surface).params.Find("Kq")->floats, std::vector<float>{2});
  EXPECT_EQ(find(RequestId::Bound).args[0].floats, (std::vector<float>{-1, 1, -1, 1, -1, 1}));
  EXPECT_EQ(find(RequestId::Detail).args[0].floats, (std::vector<float>{-1, 1, -1, 1, -1, 1}));
  auto& basis = find(RequestId::Basis);
  EXPECT_EQ(basis.args[0].s, "b-spline");
  EXPECT_FLOAT_EQ(basis.args[0].floats[0], -1.f / 6);
  EXPECT_EQ(basis.args[3].i, 1);
  EXPECT_FLOAT_EQ(find(RequestId::ConcatTransform).args[0].floats[12], 1);
  EXPECT_FLOAT_EQ(find(RequestId::ConcatTransform).args[0].floats[14], 3);
  EXPECT_EQ(find(RequestId::Skew).args.size(), 7u);
  auto& pp = find(RequestId::PointsPolygons);
  EXPECT_EQ(pp.args[0].ints, (std::vector<int>{3, 3}));
  EXPECT_EQ(pp.args[1].ints, (std::vector<int>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(pp.params.Find("f")->decl.storage, StorageClass::FaceVarying);
  auto& sd = find(RequestId::SubdivisionMesh);
  EXPECT_EQ(sd.args[3].strings, (std::vector<std::string>{"crease", "interpolateboundary"}));
  EXPECT_EQ(sd.args[6].floats, std::vector<float>{2.5f});
  auto& proc = find(RequestId::Procedural);
  EXPECT_EQ(proc.args[1].strings, std::vector<std::string>{"sub.rib"});
  EXPECT_EQ(proc.args[2].floats.size(), 6u);
  EXPECT_EQ(find(RequestId::ObjectInstance).args[0].s, "7");
  EXPECT_EQ(find(RequestId::MotionBegin).args[0].floats, (std::vector<float>{0, 1}));
  EXPECT_EQ(find(RequestId::ReadArchive).args[0].s, "archive.rib");
  EXPECT_EQ(find(RequestId::MakeBrickMap).args[0].strings, (std::vector<std::string>{"a.ptc", "b.ptc"}));
  EXPECT_FLOAT_EQ(find(RequestId::MakeCubeFaceEnvironment).args[7].f, 95);
  EXPECT_EQ(find(RequestId::Blobby).args[0].i, 2);
  EXPECT_EQ(find(RequestId::Blobby).args[3].strings.size(), 0u);
}

// A typed target sees the same values through its virtuals.
class TypedTarget : public RiTarget {
 public:
  void PointsPolygons(Ints nVertices, Ints vertices, const ParamList& params) override {
    nv.assign(nVertices.begin(), nVertices.end());
    v.assign(vertices.begin(), vertices.end());
    p = params.Find("P")->floats;
  }
  void Sphere(float radius, float zMin, float zMax, float thetaMax, const ParamList& params) override {
    sphere = {radius, zMin, zMax, thetaMax};
    line = Where().line;
  }
  void ConcatTransform(const Matrix& m) override { matrix = m; }
  void LightSource(std::string_view name, const Handle& h, const ParamList& params) override { handle = h; }
  std::vector<int> nv, v;
  std::vector<float> p, sphere;
  Matrix matrix{};
  Handle handle;
  int line = 0;
};

TEST(RiParser, TypedTargetDispatch) {
  TypedTarget t;
  ASSERT_TRUE(ParseRibString("LightSource \"spot\" \"key\"\nPointsPolygons [3] [0 1 2] \"P\" [0 0 0 1 0 0 1 1 0]\n"
                             "ConcatTransform [1 0 0 0 0 1 0 0 0 0 1 0 4 5 6 1]\n\nSphere 2 -2 2 180\n",
                             t)
                  .ok());
  EXPECT_EQ(t.nv, std::vector<int>{3});
  EXPECT_EQ(t.v, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(t.p.size(), 9u);
  EXPECT_EQ(t.sphere, (std::vector<float>{2, -2, 2, 180}));
  EXPECT_EQ(t.line, 5);
  EXPECT_FLOAT_EQ(t.matrix[13], 5);
  EXPECT_EQ(t.handle, (Handle{"key", false}));
}

struct BadCase {
  const char* rib;
  const char* message;  // expected first diagnostic
};

TEST(RiParser, ErrorsCarryFileLineColumnAndRequest) {
  const BadCase cases[] = {
      {"WorldBegin\n  Foo 1 2\nWorldEnd\n", "test.rib:2:3: unknown request 'Foo'"},
      {"Sphere 1 -1 1\nWorldBegin\nWorldEnd\n", "test.rib:1:1: Sphere: expected a number, found request name 'WorldBegin'"},
      {"Sphere 1 \"a\" 1 360\n", "test.rib:1:10: Sphere: expected a number, found string \"a\""},
      {"Format 1.5 2 1\n", "test.rib:1:1: Format: expected an integer, found 1.500000"},
      // A bracketed name whose closing bracket is missing or broken (the
      // lexer's error text must outlive the next token: fuzz_ri found a
      // use-after-free here).
      {"Surface [\"s\" 1]\n", "test.rib:1:14: Surface: expected ']' after a string, found number 1"},
      {"Surface [\"unterminated 1]\n", "test.rib:1:10: Surface: unterminated string"},
      {"Surface [\"s\" \"unterminated]\n", "test.rib:1:14: Surface: unterminated string"},
      {"Surface \"s\" \"Kd\" [\"x\"]\n", "test.rib:1:19: Surface: expected a number or ']' in array, found string \"x\""},
      {"Polygon \"P\" [0 0 0 1 0 0 1 1 0] \"Cs\" [1 0 0]\n",
       "test.rib:1:1: Polygon: parameter \"Cs\" (varying color) has 3 values, expected 9"},
      {"PointsPolygons [3] [0 1 2] \"P\" [0 0 0 1 0 0]\n",
       "test.rib:1:1: PointsPolygons: parameter \"P\" (vertex point) has 6 values, expected 9"},
      {"PointsPolygons [3 3] [0 1 2 0 2] \"P\" [0 0 0 1 0 0 1 1 0]\n",
       "test.rib:1:1: PointsPolygons: the vertex counts sum to 6 but 5 vertex indices are given"},
      {"PointsPolygons [3] [0 1 2] \"Cs\" [1 0 0]\n", "test.rib:1:1: PointsPolygons: requires \"P\" or \"Pw\""},
      {"\n\nAttributeBegin\nTransformEnd\n", "test.rib:4:1: TransformEnd: closes the AttributeBegin at test.rib:3:1"},
      {"WorldEnd\n", "test.rib:1:1: WorldEnd: without WorldBegin"},
      {"Polygon \"P\" [0 0 0 1 0 0 1 1]\n", "test.rib:1:1: Polygon: parameter \"P\" has 8 values, not whole points"},
      {"MotionBegin [0 1]\nTranslate 0 0 0\nScale 1 1 1\nMotionEnd\n",
       "test.rib:3:1: Scale: differs from the Translate earlier in this motion block"},
      {"MotionBegin [0 1]\nTranslate 0 0 0\nMotionEnd\n", "test.rib:3:1: MotionEnd: 2 times but 1 requests"},
      {"WorldBegin\nAttributeBegin\n", "test.rib:2:1: AttributeBegin: block not closed at the end of the input"},
      {"Surface \"unterminated\n", "test.rib:1:9: Surface: unterminated string"},
      {"Translate 1 2 3.4.5\n", "test.rib:1:15: Translate: malformed number '3.4.5'"},
      {"Color [1 0]\n", "test.rib:1:1: Color: expected 3 color components, found 2"},
      {"ReadArchive \"nowhere.rib\"\n", "test.rib:1:1: ReadArchive: archive \"nowhere.rib\" not found"},
      {"Declare \"x\" \"uniform flot\"\n", "test.rib:1:1: Declare: unknown type 'flot' in declaration \"uniform flot\""},
      {"Sphere 1 -1 1 360 7\n", "test.rib:1:19: Sphere: unexpected number 7 after the arguments"},
      {"Translate 1 2 3 { Scale 1 1 1\n", "test.rib:1:17: Translate: unexpected character '{'"},
      {"PatchMesh \"bicubic\" 5 \"nonperiodic\" 4 \"nonperiodic\" \"P\" [0 0 0]\n",
       "test.rib:1:1: PatchMesh: cubic: 5 vertices does not fit the basis step 3 (needs 4 + k*step)"},
      // Integral floats are integers ("[4.0]"); others are errors where they are.
      {"PointsPolygons [3] [0 1.5 2] \"P\" [0 0 0 1 0 0 1 1 0]\n",
       "test.rib:1:23: PointsPolygons: expected an integer in array, found number 1.5"},
      {"\nPointsPolygons [2.5] [0 1 2] \"P\" [0 0 0 1 0 0 1 1 0]\n",
       "test.rib:2:17: PointsPolygons: expected an integer in array, found number 2.5"},
      {"Option \"limits\" \"bucketsize\" [16 8.25]\n",
       "test.rib:1:34: Option: expected integers for parameter \"bucketsize\", found number 8.25"},
      {"Option \"limits\" \"gridsize\" 4.5\n",
       "test.rib:1:28: Option: parameter \"gridsize\" expects integers, found number 4.5"},
  };
  for (const BadCase& c : cases) {
    Diagnostics diag;
    Recorder rec;
    Status s = Parse(c.rib, rec);
    EXPECT_FALSE(s.ok()) << c.rib;
    ASSERT_FALSE(diag.messages.empty()) << c.rib;
    EXPECT_EQ(s.message(), c.message) << c.rib;
    EXPECT_EQ(diag.messages[0], std::string(c.message).insert(std::string(c.message).find(": ", 9) + 2, "error: "))
        << c.rib;
  }
}

TEST(RiParser, ResynchronisesAfterErrorsAndDropsBadRequests) {
  Diagnostics diag;
  Recorder rec;
  Status s = Parse("Sphere 1 -1 \"x\" 360\nSphere 1 -1 1 360\nFoo [1 2 3] \"a\"\nTranslate 1 2 3\n", rec);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(diag.messages.size(), 2u);
  EXPECT_EQ(rec.Ids(), (std::vector<RequestId>{RequestId::Sphere, RequestId::Translate}));
}

TEST(RiParser, ErrorPolicies) {
  {
    Diagnostics diag;
    Recorder rec;
    FrontendOptions o = NoComments();
    o.policy = ErrorPolicy::Abort;
    EXPECT_FALSE(Parse("Foo\nSphere 1 -1 1 360\n", rec, o).ok());
    EXPECT_TRUE(rec.requests.empty());
    EXPECT_EQ(diag.messages.size(), 1u);
  }
  {
    Diagnostics diag;
    Recorder rec;
    // The RIB ErrorHandler request switches the policy.
    EXPECT_FALSE(Parse("ErrorHandler \"ignore\"\nFoo\nSphere 1 -1 1 360\n", rec).ok());
    EXPECT_EQ(rec.Ids(), (std::vector<RequestId>{RequestId::ErrorHandler, RequestId::Sphere}));
    EXPECT_TRUE(diag.messages.empty());
  }
}

TEST(RiParser, ClassCountsPerPrimitive) {
  Diagnostics diag;
  Recorder rec;
  // Bicubic patch mesh with the default Bezier step 3: 7x4 vertices -> 2x1
  // patches, 3x2 varying; then a B-spline step 1 mesh 5x4 -> 2x1 patches.
  const char* rib = R"(PatchMesh "bicubic" 7 "nonperiodic" 4 "nonperiodic" "Pz" [0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0] "uniform float u" [1 2] "varying float v" [1 2 3 4 5 6]
AttributeBegin
Basis "b-spline" 1 "b-spline" 1
PatchMesh "bicubic" 5 "nonperiodic" 4 "periodic" "Pz" [0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0] "uniform float u" [1 2 3 4 5 6 7 8] "varying float v" [1 2 3 4 5 6 7 8 9 10 11 12]
Curves "cubic" [4 5] "nonperiodic" "P" [0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0] "varying float w" [1 2 3 4 5] "uniform float c" [1 2]
AttributeEnd
Curves "cubic" [7] "nonperiodic" "P" [0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0] "varying float w" [1 2 3]
NuPatch 3 2 [0 0 0.5 1 1] 0 1 2 2 [0 0 1 1] 0 1 "Pw" [0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1 0 0 0 1] "uniform float u" [1 2] "varying float v" [1 2 3 4 5 6]
SubdivisionMesh "catmull-clark" [4 4] [0 1 4 3 1 2 5 4] [] [] [] [] "P" [0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0] "facevarying float f" [1 2 3 4 5 6 7 8] "uniform float u" [1 2]
Sphere 1 -1 1 360 "varying float v" [1 2 3 4] "uniform float u" [1] "constant string n" ["x"]
PointsGeneralPolygons [1 2] [3 3 3] [0 1 2 0 1 2 3 4 5] "P" [0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0] "uniform float u" [1 2] "facevarying float f" [1 2 3 4 5 6 7 8 9]
)";
  Status s = Parse(rib, rec);
  EXPECT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(rec.requests.size(), 11u);
  // After AttributeEnd the Bezier step is back: 7 vertices = 2 segments, 3 varying.
  Recorder rec2;
  EXPECT_FALSE(Parse("Basis \"bezier\" 3 \"bezier\" 3\nCurves \"cubic\" [7] \"nonperiodic\" \"P\" [0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0] \"varying float w\" [1 2]\n", rec2).ok());
}

TEST(RiParser, DeclareAndInlineDeclarations) {
  Recorder rec;
  ASSERT_TRUE(Parse("Declare \"amp\" \"varying color\"\nDeclare \"arr\" \"float[3]\"\n"
                    "Surface \"s\" \"amp\" [1 2 3] \"arr\" [1 2 3] \"uniform point[2] two\" [1 2 3 4 5 6] "
                    "\"string tex\" \"a.tx\" \"float bare\" 4\n",
                    rec)
                  .ok());
  const auto& p = rec.requests[2].params;
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p.params[0].decl, (Declaration{StorageClass::Varying, ParamType::Color, 1}));
  EXPECT_EQ(p.params[1].decl.arraySize, 3);
  EXPECT_EQ(p.params[1].decl.storage, StorageClass::Uniform);
  EXPECT_EQ(p.params[2].decl, (Declaration{StorageClass::Uniform, ParamType::Point, 2}));
  EXPECT_EQ(p.params[2].name, "two");
  EXPECT_EQ(p.params[3].strings, std::vector<std::string>{"a.tx"});
  EXPECT_EQ(p.params[4].floats, std::vector<float>{4});
  EXPECT_EQ(p.params[2].Spelling(), "uniform point[2] two");
}

TEST(RiWriter, RoundTripIsStable) {
  Diagnostics diag;
  Recorder a;
  std::string rib = std::string("Declare \"maxerror\" \"float\"\n") + kEveryRequest;
  ASSERT_TRUE(Parse(rib, a, PassThrough()).ok());
  std::string once = Write(a.requests);
  Recorder b;
  Status s = Parse(once, b, PassThrough());
  ASSERT_TRUE(s.ok()) << s.message() << "\n" << once;
  EXPECT_EQ(a.requests.size(), b.requests.size());
  EXPECT_TRUE(a.requests == b.requests);
  std::string twice = Write(b.requests);
  EXPECT_EQ(once, twice);
  // Canonical forms.
  EXPECT_NE(once.find("\nFormat 640 480 1\n"), std::string::npos);
  EXPECT_NE(once.find("\n    AttributeBegin\n      Attribute \"identifier\" \"name\" [\"obj1\"]\n"), std::string::npos);
  EXPECT_NE(once.find("Option \"user\" \"uniform integer[2] res\" [3 4]\n"), std::string::npos);
  EXPECT_NE(once.find("FrameAspectRatio 1.3333\n"), std::string::npos);
}

TEST(RiWriter, CommentsAndStringsSurvive) {
  Recorder a;
  FrontendOptions o;
  ASSERT_TRUE(Parse("##RenderMan RIB-Structure 1.1\n# hi\nSurface \"q\\\"uote\\\\\\n\"\n", a, o).ok());
  std::string out = Write(a.requests);
  EXPECT_EQ(out, "##RenderMan RIB-Structure 1.1\n# hi\nSurface \"q\\\"uote\\\\\\n\"\n");
}

TEST(RiBinary, EqualsAsciiTwin) {
  Diagnostics diag;
  Recorder ascii;
  std::string rib = std::string("Declare \"maxerror\" \"float\"\n") + kEveryRequest;
  ASSERT_TRUE(Parse(rib, ascii, PassThrough()).ok());
  WriterOptions wo;
  wo.binary = true;
  std::string bin = Write(ascii.requests, wo);
  EXPECT_LT(bin.find('\x80'), bin.size());  // really binary
  Recorder fromBinary;
  Status s = Parse(bin, fromBinary, PassThrough());
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_TRUE(ascii.requests == fromBinary.requests);
  EXPECT_EQ(Write(fromBinary.requests), Write(ascii.requests));
}

TEST(RiBinary, HandEncodedTokens) {
  // Per RISpec 3.2 appendix C: 0314 defines request 0 as "Translate",
  // 0246 0 calls it; 0x83 is a 4-byte (two's complement) integer, 0x85 a
  // 2-byte fixed point with one fraction byte, 0xA4 an IEEE float; a
  // 1-3 byte integer is unsigned (0x80 0xC8 is 200, as Aqsis writes it). Then "Surface" with a
  // string defined as token 3 (0315) and interpolated (0317), a float
  // array parameter (0310), and ASCII mixed in.
  std::string b;
  auto add = [&](std::initializer_list<int> bytes) {
    for (int x : bytes) b += char(x);
  };
  add({0xcc, 0, 0x99});
  b += "Translate";
  add({0xa6, 0, 0x83, 0xff, 0xff, 0xff, 0xfe, 0x85, 0x01, 0x80, 0xa4, 0x40, 0x49, 0x0f, 0xdb});
  add({0xcd, 3, 0x95});
  b += "metal";
  b += "\nSurface ";
  add({0xcf, 3, 0x92});
  b += "Kd";
  add({0xc8, 1, 0x3f, 0x00, 0x00, 0x00});
  b += "\nColor ";
  add({0xc8, 3, 0x3f, 0x80, 0, 0, 0, 0, 0, 0, 0x40, 0, 0, 0});
  b += " Sphere [1 -1 1] ";
  add({0x80, 0xc8});
  Recorder rec;
  Status s = Parse(b, rec);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(rec.requests.size(), 4u);
  EXPECT_EQ(rec.requests[0].id, RequestId::Translate);
  EXPECT_FLOAT_EQ(rec.requests[0].args[0].f, -2);
  EXPECT_FLOAT_EQ(rec.requests[0].args[1].f, 1.5f);
  EXPECT_FLOAT_EQ(rec.requests[0].args[2].f, 3.14159274f);
  EXPECT_EQ(rec.requests[1].args[0].s, "metal");
  EXPECT_FLOAT_EQ(rec.requests[1].params.GetFloat("Kd", 0), 0.5f);
  EXPECT_EQ(rec.requests[2].args[0].floats, (std::vector<float>{1, 0, 2}));
  EXPECT_FLOAT_EQ(rec.requests[3].args[3].f, 200);
}

TEST(RiBinary, WriterEmitsIntegersEverySignednessReadingAgreesOn) {
  // Negative integers take four bytes; 1-3 byte forms keep the top bit clear.
  for (int v : {0, 127, 128, 200, 32767, 32768, 8388607, 8388608, -1, -128, -129, -2147483647}) {
    std::string rib = "Format " + std::to_string(v) + " 1 1\n";
    Recorder ascii;
    ASSERT_TRUE(Parse(rib, ascii).ok()) << rib;
    WriterOptions wo;
    wo.binary = true;
    std::string bin = Write(ascii.requests, wo);
    size_t at = bin.find('\xa6');
    ASSERT_NE(at, std::string::npos);
    unsigned char code = static_cast<unsigned char>(bin[at + 2]);
    int bytes = code - 0x80 + 1;
    if (v < 0) EXPECT_EQ(bytes, 4) << v;
    else EXPECT_EQ(static_cast<unsigned char>(bin[at + 3]) & 0x80, 0) << v;
    Recorder back;
    ASSERT_TRUE(Parse(bin, back).ok()) << v;
    ASSERT_EQ(back.requests.size(), 1u);
    EXPECT_EQ(back.requests[0].args[0].i, v);
  }
}

TEST(RiBinary, TruncatedAndReservedCodesAreErrors) {
  Diagnostics diag;
  for (std::string b : {std::string("\xa4\x40", 2), std::string("\xc8\x05\x00\x00", 4), std::string("\xa6\x07", 2),
                        std::string("\xfe", 1), std::string("\xcf\x09", 2)}) {
    Recorder rec;
    Status s = Parse(b, rec);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find("test.rib: byte 0"), std::string::npos) << s.message();
  }
}

TEST(RiGzip, DetectedByContent) {
  std::string plain = "WorldBegin\nSphere 1 -1 1 360\nWorldEnd\n";
  Recorder ascii;
  ASSERT_TRUE(Parse(plain, ascii).ok());
  WriterOptions wo;
  wo.gzip = true;
  std::string gz = Write(ascii.requests, wo);
  ASSERT_TRUE(IsGzip(gz));
  Recorder unzipped;
  ASSERT_TRUE(Parse(gz, unzipped).ok());
  EXPECT_TRUE(ascii.requests == unzipped.requests);
  Diagnostics diag;
  Recorder broken;
  EXPECT_FALSE(Parse(gz.substr(0, gz.size() / 2), broken).ok());
}

TEST(RiArchives, RelativeSearchPathInlineAndRecursion) {
  Diagnostics diag;
  fs::path dir = TempDir("arch");
  fs::create_directories(dir / "sub" / "lib");
  WriteText(dir / "main.rib", "WorldBegin\nReadArchive \"sub/a.rib\"\nWorldEnd\n");
  // a.rib reads b.rib relative to itself, then c.rib through the search path.
  WriteText(dir / "sub" / "a.rib",
            "Translate 1 0 0\nReadArchive \"b.rib\"\nOption \"searchpath\" \"archive\" [\"" + (dir / "sub" / "lib").string() +
                "\"]\nReadArchive \"c.rib\"\n");
  WriteText(dir / "sub" / "b.rib", "Translate 2 0 0\n");
  WriteText(dir / "sub" / "lib" / "c.rib", "Translate 3 0 0\n");
  Recorder rec;
  Status s = ParseRibFile((dir / "main.rib").string(), rec, NoComments());
  ASSERT_TRUE(s.ok()) << s.message();
  std::vector<float> xs;
  for (auto& r : rec.requests)
    if (r.id == RequestId::Translate) xs.push_back(r.args[0].f);
  EXPECT_EQ(xs, (std::vector<float>{1, 2, 3}));
  EXPECT_EQ(rec.where[2].file, (dir / "sub" / "b.rib").string());
  EXPECT_EQ(rec.where[2].line, 1);

  // Recursion through two files is caught.
  WriteText(dir / "x.rib", "ReadArchive \"y.rib\"\n");
  WriteText(dir / "y.rib", "Sphere 1 -1 1 360\nReadArchive \"x.rib\"\n");
  Recorder loop;
  Status l = ParseRibFile((dir / "x.rib").string(), loop, NoComments());
  EXPECT_FALSE(l.ok());
  EXPECT_NE(l.message().find((dir / "y.rib").string() + ":2:1: ReadArchive: recursion"), std::string::npos)
      << l.message();

  // Inline archives are replayed where read; a self-reading one is caught.
  Recorder inl;
  ASSERT_TRUE(Parse("ArchiveBegin \"a\"\nSphere 1 -1 1 360\nArchiveEnd\nReadArchive \"a\"\nReadArchive \"a\"\n", inl).ok());
  EXPECT_EQ(inl.Ids(), (std::vector<RequestId>{RequestId::Sphere, RequestId::Sphere}));
  Recorder self;
  EXPECT_FALSE(Parse("ArchiveBegin \"a\"\nReadArchive \"a\"\nArchiveEnd\nReadArchive \"a\"\n", self).ok());

  // Expansion is budgeted: an archive costing 11 (1 request + 1 parameter +
  // 9 values) fits 9 times in 100; the 10th ReadArchive (line 13) stops.
  Recorder budget;
  FrontendOptions small = NoComments();
  small.maxExpandedValues = 100;
  std::string many = "ArchiveBegin \"m\"\nPolygon \"P\" [0 0 0 1 0 0 1 1 0]\nArchiveEnd\n";
  for (int k = 0; k < 10; ++k) many += "ReadArchive \"m\"\n";
  Status b = Parse(many, budget, small);
  EXPECT_FALSE(b.ok());
  EXPECT_EQ(budget.requests.size(), 9u);
  EXPECT_NE(b.message().find("test.rib:13:1: ReadArchive: archive expansion exceeds 100"), std::string::npos)
      << b.message();

  // DelayedReadArchive expands on request.
  WriteText(dir / "d.rib", "Disk 0 1 360\n");
  WriteText(dir / "p.rib", "Procedural \"DelayedReadArchive\" [\"d.rib\"] [-1 1 -1 1 -1 1]\n");
  FrontendOptions o = NoComments();
  o.expandDelayedReadArchive = true;
  Recorder proc;
  ASSERT_TRUE(ParseRibFile((dir / "p.rib").string(), proc, o).ok());
  EXPECT_EQ(proc.Ids(), std::vector<RequestId>{RequestId::Disk});
  fs::remove_all(dir);
}

TEST(RiWriter, FileOutputIsAtomic) {
  fs::path dir = TempDir("w");
  std::string path = (dir / "out.rib").string();
  {
    auto w = RibWriter::Open(path);
    ASSERT_TRUE(w.has_value());
    ASSERT_TRUE(ParseRibString("WorldBegin\nWorldEnd\n", **w).ok());
    EXPECT_FALSE(fs::exists(path));  // not before Close
    ASSERT_TRUE((*w)->Close().ok());
  }
  EXPECT_EQ(ReadFile(path), "WorldBegin\nWorldEnd\n");
  {
    auto w = RibWriter::Open(path);
    ASSERT_TRUE(ParseRibString("Sphere 1 -1 1 360\n", **w).ok());
    // destroyed without Close: the old file stays
  }
  EXPECT_EQ(ReadFile(path), "WorldBegin\nWorldEnd\n");
  fs::remove_all(dir);
}

TEST(RiCatrib, RewritesAndFailsWithFirstErrorPosition) {
  fs::path dir = TempDir("cat");
  std::string err;
  fs::path out = dir / "out.rib.gz";
  WriteText(dir / "inc.rib", "Translate 1 2 3\n");
  WriteText(dir / "main.rib", "WorldBegin\nReadArchive \"inc.rib\"\nWorldEnd\n");
  ASSERT_EQ(RunCatrib((dir / "main.rib").string() + " --gzip --expand-archives -o " + out.string(), &err), 0) << err;
  Recorder rec;
  ASSERT_TRUE(ParseRibFile(out.string(), rec).ok());
  EXPECT_EQ(rec.Ids(), (std::vector<RequestId>{RequestId::WorldBegin, RequestId::Translate, RequestId::WorldEnd}));

  WriteText(dir / "bad.rib", "WorldBegin\n  Sphere 1 -1 \"x\" 360\nWorldEnd\n");
  fs::path badOut = dir / "bad_out.rib";
  EXPECT_EQ(RunCatrib((dir / "bad.rib").string() + " -o " + badOut.string(), &err), 1);
  EXPECT_NE(err.find("the first: " + (dir / "bad.rib").string() + ":2:15: Sphere: expected a number"), std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(badOut));  // no half-written output
  fs::remove_all(dir);
}

TEST(RiParams, DeclarationParsing) {
  std::string name, why;
  auto d = ParseDeclaration("facevarying normal[2] nn", true, &name, &why);
  ASSERT_TRUE(d);
  EXPECT_EQ(*d, (Declaration{StorageClass::FaceVarying, ParamType::Normal, 2}));
  EXPECT_EQ(name, "nn");
  EXPECT_TRUE(ParseDeclaration("color", false, nullptr, nullptr));
  EXPECT_EQ(ParseDeclaration("color", false, nullptr, nullptr)->storage, StorageClass::Uniform);
  EXPECT_FALSE(ParseDeclaration("uniform float[0] x", true, &name, &why));
  EXPECT_FALSE(ParseDeclaration("uniform float a b", true, &name, &why));
  EXPECT_FALSE(ParseDeclaration("varying", false, nullptr, &why));
  EXPECT_EQ(Components(ParamType::HPoint), 4);
  EXPECT_EQ(Components(ParamType::Color, 5), 5);
}

}  // namespace
}  // namespace shl::ri
