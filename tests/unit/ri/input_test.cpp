// Hostile and unusual input to the RIB front end (issue 11): input streamed
// in chunks (positions and binary tokens across chunk boundaries), numbers
// outside float range, the error limit, the archive expansion cap, and
// catrib reading standard input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "renderer/ri/parser.h"
#include "renderer/ri/writer.h"
#include "tests/unit/ri/testutil.h"

namespace shl::ri {
namespace {

namespace fs = std::filesystem;

using namespace test;  // Recorder, Diagnostics, files and running catrib

// What a parse delivered and reported, for comparing two ways of reading.
struct Outcome {
  std::vector<RiRequest> requests;
  std::vector<std::string> where, errors;
};

Outcome Collect(Lexer& lexer, FrontendOptions o = {}) {
  Diagnostics diag;
  Recorder rec;
  Frontend fe(rec, o);
  ParseRib(lexer, fe);
  fe.Finish();
  Outcome out{rec.requests, {}, diag.messages};
  for (const SourceLocation& w : rec.where) out.where.push_back(w.ToString());
  return out;
}

Outcome FromMemory(const std::string& rib) {
  Lexer lexer(rib, "test.rib");
  return Collect(lexer);
}

Outcome Chunked(const std::string& rib, size_t chunk, size_t maxBytes = size_t(1) << 30) {
  Lexer lexer(BufferSource(rib), "test.rib", maxBytes, chunk);
  return Collect(lexer);
}

std::string BigEndianFloat(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return {char(u >> 24), char(u >> 16), char(u >> 8), char(u)};
}

// Every kind of token, comments, escapes, errors and binary RIB: read in
// chunks of 1..13 bytes it must give what reading it whole gives.
std::string MixedRib() {
  std::string rib =
      "##RenderMan RIB\n# a comment\nversion 3.04\n"
      "Declare \"foo\" \"uniform float\"\n"
      "WorldBegin\n  AttributeBegin\n"
      "    Attribute \"identifier\" \"name\" [\"a \\\"quoted\\\" \\\\ name\\twith\\nescapes \\101 and\\\n"
      "continued\"]\n"
      "    Color [0.5 .25 1e-2]\n    Translate 1 -2.5 +3\n"
      "    Polygon \"P\" [0 0 0  1 0 0  1 1 0] \"Cs\" [1 0 0 0 1 0 0 0 1] # after\n"
      "    PointsPolygons [3 3] [0 1 2 2 1 3] \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]\n"
      "  AttributeEnd\n";
  // Binary: Sphere defined as request code 1, called with IEEE floats; "P"
  // as defined string 0; a float array.
  rib += std::string("\xcc\x01\x96Sphere", 9) + "\xa6\x01\xa4" + BigEndianFloat(1) + "\xa4" + BigEndianFloat(-1) +
         " 1 360\n";
  rib += std::string("\xcd\x00\x91P", 4) + "Polygon " + std::string("\xcf\x00\xc8\x09", 4);
  for (int k = 0; k < 9; ++k) rib += BigEndianFloat(float(k % 3));
  rib += "\n  Sphere 1 -1 \"x\" 360\n  Translate 1e39 0 0\n  Bogus 1\nWorldEnd\n";
  return rib;
}

TEST(RiStream, ChunkBoundariesInsideEveryTokenChangeNothing) {
  std::string rib = MixedRib();
  Outcome whole = FromMemory(rib);
  ASSERT_EQ(whole.errors.size(), 3u);
  EXPECT_NE(whole.errors[0].find("test.rib:16:15: error: Sphere: expected a number"), std::string::npos)
      << whole.errors[0];
  EXPECT_NE(whole.errors[1].find("test.rib:17:13: error: Translate: number 1e39"), std::string::npos);
  EXPECT_NE(whole.errors[2].find("test.rib:18:3: error: unknown request 'Bogus'"), std::string::npos);
  EXPECT_GE(whole.requests.size(), 14u);
  for (size_t chunk = 1; chunk <= 13; ++chunk) {
    Outcome part = Chunked(rib, chunk);
    EXPECT_TRUE(part.requests == whole.requests) << "chunk " << chunk;
    EXPECT_EQ(part.where, whole.where) << "chunk " << chunk;
    EXPECT_EQ(part.errors, whole.errors) << "chunk " << chunk;
  }
}

TEST(RiStream, GzipIsInflatedAsRead) {
  std::string rib = MixedRib();
  std::string plain = rib.substr(0, rib.find("\n  Sphere 1 -1 \"x\"")) + "\nWorldEnd\n";
  Outcome whole = FromMemory(plain);
  ASSERT_TRUE(whole.errors.empty());
  std::string gz;
  {
    WriterOptions wo;
    wo.gzip = true;
    RibWriter w(&gz, wo);
    ASSERT_TRUE(ParseRibString(plain, w).ok());
    ASSERT_TRUE(w.Close().ok());
  }
  ASSERT_TRUE(IsGzip(gz));
  for (size_t chunk : {1, 5, 64}) {
    Outcome part = Chunked(gz, chunk);
    EXPECT_TRUE(part.errors.empty()) << part.errors[0];
    EXPECT_TRUE(part.requests == whole.requests) << "chunk " << chunk;
  }
  // Truncated gzip: what came before is read, then one error where it stops.
  Outcome cut = Chunked(gz.substr(0, gz.size() - 12), 7);
  EXPECT_EQ(std::count_if(cut.errors.begin(), cut.errors.end(),
                          [](const std::string& e) { return e.find(": error: truncated gzip stream") != std::string::npos; }),
            1);
}

TEST(RiStream, HostileBinaryLengthCostsOnlyTheBytesThere) {
  // A string claiming 3 GB (0243: 4-byte length) in a 20-byte input: the
  // window grows with the input, not with the claim (the fuzzer found the
  // window resized to 3 GB).
  Outcome out = Chunked("Option \"a\" \xa3\xbd\x9b\x6c\x57 abc", 7);
  ASSERT_FALSE(out.errors.empty());
  EXPECT_EQ(out.errors[0], "test.rib: byte 11: error: Option: truncated binary token");
}

TEST(RiStream, InputBeyondMaxBytesStopsWithPosition) {
  Outcome out = Chunked("Translate 1 2 3\nTranslate 4 5 6\n", 4, 20);
  ASSERT_EQ(out.requests.size(), 1u);
  ASSERT_EQ(out.errors.size(), 2u) << out.errors[0];
  EXPECT_EQ(out.errors[0], "test.rib:2:1: error: unknown request 'Tran'");
  EXPECT_EQ(out.errors[1], "test.rib:2:5: error: input exceeds 20 bytes");
}

TEST(RiNumbers, OutsideFloatRangeIsAnErrorAtItsPosition) {
  Diagnostics diag;
  struct Case {
    std::string rib, where;
  } cases[] = {
      {"Polygon \"P\" [1e39 0 0 1 0 0 1 1 0]\n", "test.rib:1:14: Polygon: number 1e39 is outside the range of a float"},
      {"Translate 0 1e400 0\n", "test.rib:1:13: Translate: number 1e400 is outside the range of a float"},
      {"Sphere 1e39 -1 1 360\n", "test.rib:1:8: Sphere: number 1e39 is outside the range of a float"},
      {"Scale 1 1 -3.5e38\n", "test.rib:1:11: Scale: number -3.5e38 is outside the range of a float"},
      {"Color [1 0 1000000000000000000000000000000000000000]\n", "test.rib:1:12: Color: number 1"},
      {"Polygon \"P\" [0 0 0 1 0 0 1 1 0] \"uniform float foo\" 1e39\n", "test.rib:1:53: Polygon: number 1e39"},
      // Binary: IEEE float inf / nan, a double beyond float range, inf in a float array.
      {"Translate \xa4" + BigEndianFloat(INFINITY) + " 0 0\n", "test.rib: byte 10: Translate: binary float is infinite"},
      {"Translate \xa4" + BigEndianFloat(NAN) + " 0 0\n", "test.rib: byte 10: Translate: binary float is nan"},
      {std::string("Translate \xa5\x48\x07\x82\x87\xf4\x9c\x4a\x1d 0 0\n", 20),  // 1e39 as a double
       "test.rib: byte 10: Translate: binary double is outside the range of a float"},
      {"Polygon \"P\" \xc8\x03" + BigEndianFloat(0) + BigEndianFloat(INFINITY) + BigEndianFloat(0) + "\n",
       "test.rib: byte 18: Polygon: binary float array: value 1 is infinite"},
  };
  for (const Case& c : cases) {
    Recorder rec;
    Status s = ParseRibString(c.rib, rec, {}, "test.rib");
    EXPECT_FALSE(s.ok()) << c.rib;
    EXPECT_EQ(s.message().substr(0, c.where.size()), c.where) << c.rib;
    EXPECT_TRUE(rec.requests.empty()) << c.rib;
  }
  // In range: FLT_MAX written out, and numbers too small for a float (0).
  Recorder ok;
  ASSERT_TRUE(ParseRibString("Translate 3.4028235e38 1e-50 -1e-400\nScale [1e-40 1 1]\n", ok).ok());
  EXPECT_EQ(ok.requests[0].args[0].f, FLT_MAX);
  EXPECT_EQ(ok.requests[0].args[1].f, 0.0f);
  EXPECT_EQ(ok.requests[0].args[2].f, 0.0f);
  EXPECT_NEAR(ok.requests[1].args[0].f, 1e-40f, 1e-44f);
}

TEST(RiErrors, FloodStopsAtTheLimitWithACount) {
  Diagnostics diag;
  std::string rib;
  for (int k = 0; k < 30000; ++k) rib += "AttributeBegin\n";
  FrontendOptions o;
  o.maxBlockDepth = 10000;
  Recorder rec;
  Status s = ParseRibString(rib, rec, o, "test.rib");
  ASSERT_FALSE(s.ok());
  // 20000 blocks too deep and 9 lines of unclosed blocks: 20 shown, one count.
  ASSERT_EQ(diag.messages.size(), 21u);
  EXPECT_EQ(diag.messages[0], "test.rib:10001:1: error: AttributeBegin: blocks nested deeper than 10000");
  EXPECT_EQ(diag.messages[20],
            "test.rib:10021:1: error: and 19989 more error(s) from here on, not shown (only the first 20 are)");
  // The limit can be raised or lifted.
  Diagnostics all;
  o.maxReportedErrors = 0;
  Recorder again;
  EXPECT_FALSE(ParseRibString(rib, again, o, "test.rib").ok());
  EXPECT_EQ(all.messages.size(), 20009u);
}

// Inline archives a0..a<levels-1>, each reading the previous one twice,
// and a world that reads the last: 2^(levels-1) spheres.
std::string DoublingArchives(int levels) {
  std::string rib = "ArchiveBegin \"a0\"\nSphere 1 -1 1 360\nArchiveEnd\n";
  for (int k = 1; k < levels; ++k)
    rib += "ArchiveBegin \"a" + std::to_string(k) + "\"\nReadArchive \"a" + std::to_string(k - 1) +
           "\"\nReadArchive \"a" + std::to_string(k - 1) + "\"\nArchiveEnd\n";
  return rib + "WorldBegin\nReadArchive \"a" + std::to_string(levels - 1) + "\"\nWorldEnd\n";
}

TEST(RiArchives, ExpansionStopsAtTheCapWithOneError) {
  Diagnostics diag;
  FrontendOptions o;
  o.keepComments = false;
  o.maxExpandedValues = 1000;
  Recorder rec;
  // 2^19 spheres of 5 each: stops after 1000 requests plus values.
  Status s = ParseRibString(DoublingArchives(20), rec, o, "test.rib");
  ASSERT_FALSE(s.ok());
  ASSERT_EQ(diag.messages.size(), 1u) << diag.messages[1];
  // Line 9: the ReadArchive "a1" inside a2 that was being expanded; line 81
  // is the outermost call.
  EXPECT_EQ(diag.messages[0],
            "test.rib:9:1: error: ReadArchive: archive expansion exceeds 1000 requests plus values (--max-expanded "
            "raises the limit); expanding the ReadArchive at test.rib:81:1");
  size_t spheres = 0;
  for (auto& r : rec.requests) spheres += r.id == RequestId::Sphere;
  EXPECT_GT(spheres, 100u);
  EXPECT_LT(spheres, 200u);

  // 40 levels go deeper than the archive depth cap: one error, at once.
  Diagnostics deep;
  Recorder rec40;
  o.maxExpandedValues = FrontendOptions{}.maxExpandedValues;
  EXPECT_FALSE(ParseRibString(DoublingArchives(40), rec40, o, "test.rib").ok());
  ASSERT_EQ(deep.messages.size(), 1u);
  EXPECT_NE(deep.messages[0].find("ReadArchive: archives nested deeper than 32"), std::string::npos);
}

TEST(RiCatrib, ReadsStandardInput) {
  fs::path dir = TempDir("stdin");
  fs::path in = dir / "in.rib", out = dir / "out.rib";
  WriteText(in, "WorldBegin\nSphere 1 -1 1 360\nWorldEnd\n");
  std::string expect = "WorldBegin\n  Sphere 1 -1 1 360\nWorldEnd\n", err;
  for (std::string args : {"- -o OUT < IN", "-o OUT < IN", "/dev/stdin -o OUT < IN", "IN - -o OUT < IN"}) {
    for (auto [from, to] : {std::pair<std::string, std::string>{"IN", in.string()}, {"OUT", out.string()}})
      for (size_t at; (at = args.find(from)) != std::string::npos;) args.replace(at, from.size(), to);
    fs::remove(out);
    ASSERT_EQ(RunCatrib(args, &err), 0) << args << ": " << err;
    std::string got = ReadFile(out.string());
    if (args.find(in.string() + " -") == 0) {
      EXPECT_EQ(got, "WorldBegin\n  Sphere 1 -1 1 360\nWorldEnd\n" + expect) << args;
    } else {
      EXPECT_EQ(got, expect) << args;
    }
  }
  // A gzip pipe, and errors named <stdin>.
  ASSERT_EQ(RunShell("gzip -c " + in.string() + " | $CATRIB -o " + out.string(), &err), 0) << err;
  EXPECT_EQ(ReadFile(out.string()), expect);
  EXPECT_EQ(RunShell("printf 'Sphere 1 -1 \"x\" 360\\n' | $CATRIB", &err), 1);
  EXPECT_NE(err.find("the first: <stdin>:1:13: Sphere: expected a number"), std::string::npos) << err;
  EXPECT_EQ(RunCatrib(dir.string(), &err), 1);
  EXPECT_NE(err.find(dir.string() + ": is a directory"), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(RiCatrib, ExpansionCapOptionAndOneLineOfError) {
  fs::path dir = TempDir("cap");
  WriteText(dir / "n.rib", DoublingArchives(30));
  fs::path out = dir / "out.rib";
  std::string err;
  EXPECT_EQ(RunCatrib("--expand-archives --max-expanded 5000 " + (dir / "n.rib").string() + " -o " + out.string(), &err),
            1);
  EXPECT_NE(err.find(": error: ReadArchive: archive expansion exceeds 5000"), std::string::npos) << err;
  EXPECT_NE(err.find("expanding the ReadArchive at " + (dir / "n.rib").string() + ":121:1\n"), std::string::npos);
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 2) << err;  // the error and the summary
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(RunCatrib("--max-expanded 0 " + (dir / "n.rib").string(), &err), 2) << err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shl::ri
