// gather() outputs into array elements and components, not only variables.
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/sl/compiler.h"
#include "renderer/sl/vm.h"

namespace shl::sl {
namespace {

// Rays hit on even samples; "ray:length" is 10 + sample, "ray:direction"
// is (point index, sample, 1).
class Host : public ShadingHost {
 public:
  Status Gather(const GatherQuery& q, uint8_t* hit) override {
    for (const NamedArg& o : q.options)
      for (int i = 0; i < q.n; ++i) {
        if (!q.mask[i]) continue;
        if (o.name == "ray:length") o.out[i] = 10.f + float(q.sample);
        if (o.name == "ray:direction") o.out[i * 3] = float(i), o.out[i * 3 + 1] = float(q.sample), o.out[i * 3 + 2] = 1;
      }
    for (int i = 0; i < q.n; ++i) hit[i] = q.sample % 2 == 0;
    return {};
  }
};

TEST(Gather, OutputsToElementsAndComponents) {
  auto p = CompileShader("g.sl",
                         "surface g(output varying float hitlen = 0, misslen = 0, dx = 0, dy = 0) {"
                         " float len[2] = {0, 0}; vector dirs[3] = {0, 0, 0}; point q = 0;"
                         " gather(\"\", P, N, PI / 2, 4, \"ray:length\", len[1], \"ray:direction\", dirs[2]) {"
                         "   hitlen += len[1]; dx += xcomp(dirs[2]); dy += ycomp(dirs[2]);"
                         " } else { misslen += len[1]; }"
                         " gather(\"\", P, N, PI / 2, 2, \"ray:length\", q[1]) { hitlen += 1000 * ycomp(q); } }");
  ASSERT_TRUE(p) << p.message();
  Host host;
  Shader sh(std::make_shared<Program>(*p));
  sh.SetGrid(3);
  sh.SetHost(&host);
  Status st = sh.Run();
  ASSERT_TRUE(st.ok()) << st.message();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(sh.Value("hitlen")[i], 10 + 12 + 1000 * 10) << i;  // samples 0 and 2; then sample 0 of the second
    EXPECT_EQ(sh.Value("misslen")[i], 11 + 13) << i;             // outputs reach the miss branch too
    EXPECT_EQ(sh.Value("dx")[i], 2.f * i) << i;
    EXPECT_EQ(sh.Value("dy")[i], 0 + 2) << i;
  }
}

// The same rays as Host, answered a chunk of samples at a time
// (GatherBatch), recording the chunks and the directions each one saw.
class BatchHost : public Host {
 public:
  bool CanGatherBatch(const GatherQuery&) override { return true; }
  Status GatherBatch(const GatherQuery& q, int first, int count, GatherSamples& out) override {
    chunks.push_back({first, count});
    const size_t n = size_t(q.n);
    out.first = first, out.count = count;
    out.hit.assign(size_t(count) * n, 0);
    out.outputs.assign(q.options.size(), {});
    out.onMiss.assign(q.options.size(), 1);
    for (int i = 0; i < q.n; ++i)
      if (q.mask[i]) directionsSeen.push_back(q.dir[size_t(i) * size_t(q.dirStride)]);
    for (size_t j = 0; j < q.options.size(); ++j) {
      const NamedArg& o = q.options[j];
      if (o.name != "ray:length" && o.name != "ray:direction") continue;
      out.outputs[j].assign(size_t(count) * n * size_t(o.comps), 0.f);
      for (int k = 0; k < count; ++k)
        for (size_t i = 0; i < n; ++i) {
          if (!q.mask[i]) continue;
          float* v = &out.outputs[j][(size_t(k) * n + i) * size_t(o.comps)];
          const int sample = first + k;
          if (o.name == "ray:length") v[0] = 10.f + float(sample);
          else v[0] = float(i), v[1] = float(sample), v[2] = 1;
        }
    }
    for (int k = 0; k < count; ++k)
      for (size_t i = 0; i < n; ++i) out.hit[size_t(k) * n + i] = q.mask[i] && (first + k) % 2 == 0;
    return {};
  }
  std::vector<std::pair<int, int>> chunks;
  std::vector<float> directionsSeen;
};

TEST(Gather, BatchedLoopsSeeTheSameSamplesAsOneCallPerSample) {
  const char* source = "surface g(output varying float hitlen = 0, misslen = 0, dx = 0, dy = 0) {"
                       " float len = 0; vector dir = 0;"
                       " gather(\"\", P, N, PI / 2, 5, \"ray:length\", len, \"ray:direction\", dir) {"
                       "   hitlen += len; dx += xcomp(dir); dy += ycomp(dir);"
                       " } else { misslen += len; } }";
  auto p = CompileShader("g.sl", source);
  ASSERT_TRUE(p) << p.message();
  std::vector<float> results[2];
  for (int batched = 0; batched < 2; ++batched) {
    Host perSample;
    BatchHost batch;
    Shader sh(std::make_shared<Program>(*p));
    sh.SetGrid(3);
    sh.SetHost(batched ? &batch : &perSample);
    Status st = sh.Run();
    ASSERT_TRUE(st.ok()) << st.message();
    for (const char* name : {"hitlen", "misslen", "dx", "dy"})
      for (int i = 0; i < 3; ++i) results[batched].push_back(sh.Value(name)[i]);
    if (batched) EXPECT_EQ(batch.chunks, (std::vector<std::pair<int, int>>{{0, 5}}));  // one call for the loop
  }
  EXPECT_EQ(results[0], results[1]);
  EXPECT_EQ(results[1][0], 10 + 12 + 14);  // hits on samples 0, 2, 4
  EXPECT_EQ(results[1][3], 11 + 13);
}

TEST(Gather, BatchesComeInChunksFromTheDirectionTheLoopStartedWith) {
  // 3 points x 200,000 samples: more rays than one chunk holds. The body
  // clears the direction it was given; later chunks still trace from N.
  auto p = CompileShader("g.sl", "surface g(output varying float hits = 0) { vector d = vector(1, 0, 0);"
                                 " gather(\"\", P, d, PI / 2, 200000) { hits += 1; d = 0; } else { d = 0; } }");
  ASSERT_TRUE(p) << p.message();
  BatchHost host;
  Shader sh(std::make_shared<Program>(*p));
  sh.SetGrid(3);
  sh.SetHost(&host);
  Status st = sh.Run();
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_GT(host.chunks.size(), 1u);
  int next = 0;
  for (auto [first, count] : host.chunks) {
    EXPECT_EQ(first, next);
    EXPECT_GT(count, 0);
    next = first + count;
  }
  EXPECT_EQ(next, 200000);
  for (float x : host.directionsSeen) EXPECT_EQ(x, 1.f);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(sh.Value("hits")[i], 100000) << i;
}

TEST(Gather, OutputMustBeAnLvalue) {
  auto p = CompileShader("g.sl", "surface g() { float a = 0; gather(\"\", P, N, 1, 1, \"ray:length\", a + 1) { } }");
  ASSERT_FALSE(p);
  EXPECT_NE(p.message().find("must be a variable, array element or component"), std::string::npos) << p.message();
}

}  // namespace
}  // namespace shl::sl
