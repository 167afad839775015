// Visibility to rays (PRMan's defaults: camera-visible objects are not
// ray-visible unless told) and ObjectInstance as Embree instances in the
// ray scene (renderer/reyes/rayinstances.h, raytrace::Scene::AddInstance).
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "raytrace/scene.h"
#include "tests/unit/reyes/reyestest.h"

namespace shl::reyes {
namespace {

void WriteShader(const std::string& name, const std::string& source) {
  std::ofstream(TestDir() + name + ".sl") << source;
}

// Occlusion up the +z axis (the camera's, which is the world's here) at
// the centre pixel of a 9 x 9 orthographic view of a 2 x 2 ground at world
// z = 0, with `above` written after it in the world.
std::string GroundWith(const std::string& surface, const std::string& above, int size = 9) {
  const std::string n = std::to_string(size);
  return "Format " + n + " " + n + " 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\nPixelSamples 1 1\n"
         "PixelFilter \"box\" 1 1\nHider \"hidden\" \"jitter\" [0]\nShadingRate 1\nTranslate 0 0 1\nWorldBegin\n"
         "AttributeBegin\n" + surface + "\nPolygon \"P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0]\nAttributeEnd\n" + above +
         "\nWorldEnd\n";
}

// The cosine-weighted occlusion of a point by a coaxial parallel disk of
// radius r at height h: its form factor r^2 / (r^2 + h^2).
double CoaxialDisk(double r, double h) { return r * r / (r * r + h * h); }

// A unit disk 0.8 above the ground's centre, with `visibility` in its block.
float CentreOcclusion(const std::string& visibility) {
  WriteShader("visoccl", "surface visoccl() { Ci = occlusion(P, normal(0, 0, 1), 1024); Oi = 1; }\n");
  const Rendered r = RenderRib(GroundWith("Surface \"visoccl\"", "AttributeBegin\n" + visibility +
                                                                     "\nTranslate 0 0 0.8\nDisk 0 1 360\nAttributeEnd"));
  EXPECT_EQ(r.error, "") << visibility;
  return r.error.empty() ? r.image.At(4, 4)[0] : -1.0f;
}

TEST(Visibility, CameraVisibleObjectsAreNotRayVisibleUnlessTold) {
  // PRMan's defaults: "diffuse", "specular", "transmission" (and the older
  // "trace") are 0; the disk is seen by the camera only.
  EXPECT_EQ(CentreOcclusion(""), 0.0f);
  EXPECT_EQ(CentreOcclusion("Attribute \"visibility\" \"int camera\" [1]"), 0.0f);
  EXPECT_EQ(CentreOcclusion("Attribute \"visibility\" \"int diffuse\" [0] \"int transmission\" [0]"), 0.0f);
  EXPECT_EQ(CentreOcclusion("Attribute \"visibility\" \"string transmission\" [\"transparent\"]"), 0.0f);
  // occlusion() casts diffuse rays: "diffuse" (or "trace", every kind)
  // makes the object occlude; the other kinds do not (raykinds_test.cpp).
  const double expected = CoaxialDisk(1, 0.8);
  for (const char* kind : {"int trace", "int diffuse"})
    EXPECT_NEAR(CentreOcclusion(std::string("Attribute \"visibility\" \"") + kind + "\" [1]"), expected, 0.02) << kind;
  for (const char* kind : {"int specular", "int transmission"})
    EXPECT_EQ(CentreOcclusion(std::string("Attribute \"visibility\" \"") + kind + "\" [1]"), 0.0f) << kind;
  // PRMan 12's string form is a transmission kind.
  EXPECT_EQ(CentreOcclusion("Attribute \"visibility\" \"string transmission\" [\"opaque\"]"), 0.0f);
  // Inherited by nested blocks, and turned off again inside one.
  EXPECT_NEAR(CentreOcclusion("Attribute \"visibility\" \"int trace\" [1]\nAttributeBegin\nAttributeEnd"), expected, 0.02);
  EXPECT_EQ(CentreOcclusion("Attribute \"visibility\" \"int trace\" [1]\nAttribute \"visibility\" \"int trace\" [0]"),
            0.0f);
}

// Embree instances at the raytrace/ level: the same hits as copies, ids
// id + k for the prototype's mesh k, normals in the scene's space.
TEST(Instances, SceneInstancesHitAsCopiesWithTheirIdsAndNormals) {
  TriangleMesh a, b;  // two meshes: a unit triangle at z = 0 and one at z = 1
  a.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  a.indices = {0, 1, 2};
  b.positions = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  b.indices = {0, 1, 2};
  // Moved by 10 along x, mirrored in z, scaled by 2.
  Mat4 xform(1.0f);
  xform[0][0] = 2, xform[1][1] = 2, xform[2][2] = -2, xform[3][0] = 10;
  const auto place = [&](const TriangleMesh& m) {
    TriangleMesh c = m;
    for (Vec3& p : c.positions) p = Vec3(xform * glm::vec4(p, 1));
    return c;
  };
  Scene copies, instanced;
  ASSERT_TRUE(bool(copies.AddMesh(a)));
  ASSERT_EQ(*copies.AddMesh(place(a)), 1u);
  ASSERT_EQ(*copies.AddMesh(place(b)), 2u);
  ASSERT_TRUE(copies.Commit().ok());
  ASSERT_EQ(*instanced.AddMesh(a), 0u);
  const uint32_t proto = instanced.AddPrototype();
  ASSERT_EQ(*instanced.AddPrototypeMesh(proto, a), 0u);
  ASSERT_EQ(*instanced.AddPrototypeMesh(proto, b), 1u);
  auto id = instanced.AddInstance(proto, xform);
  ASSERT_TRUE(bool(id)) << id.message();
  EXPECT_EQ(*id, 1u);
  EXPECT_FALSE(bool(instanced.AddPrototypeMesh(proto, a)));  // placed: complete
  ASSERT_TRUE(instanced.Commit().ok());
  EXPECT_EQ(instanced.InstanceCount(), 1u);
  EXPECT_EQ(instanced.TriangleCount(), 3u);
  // Rays down -z (from +5) and up +z (from -5) over a lattice of x, y.
  int hits = 0;
  for (float dir : {-1.0f, 1.0f})
    for (float x = 9.9f; x < 12.2f; x += 0.13f)
      for (float y = -0.1f; y < 2.2f; y += 0.13f) {
        const Ray ray(Vec3(x, y, -5 * dir), Vec3(0, 0, dir), 0, 100);
        const Hit h = copies.Intersect(ray), g = instanced.Intersect(ray);
        ASSERT_EQ(h.Valid(), g.Valid()) << x << " " << y;
        if (!h.Valid()) continue;
        ++hits;
        EXPECT_EQ(h.geometry, g.geometry);
        EXPECT_EQ(h.primitive, g.primitive);
        EXPECT_NEAR(h.t, g.t, 1e-4f);
        const Vec3 hn = glm::normalize(h.ng), gn = glm::normalize(g.ng);
        EXPECT_NEAR(glm::dot(hn, gn), 1.0f, 1e-5f) << x << " " << y;
        Ray o1 = ray, o2 = ray;
        EXPECT_EQ(copies.Occluded(o1), instanced.Occluded(o2));
      }
  EXPECT_GT(hits, 100);
  // A singular transform is refused.
  Scene bad;
  const uint32_t p2 = bad.AddPrototype();
  ASSERT_TRUE(bool(bad.AddPrototypeMesh(p2, a)));
  EXPECT_FALSE(bool(bad.AddInstance(p2, Mat4(0.0f))));
}

// An object of a disk (facing +z) and a small square of another colour,
// placed on a 4 x 4 lattice above the ground, every other one turned over
// (Rotate 180 about x) and some mirrored (Scale 1 -1 1); written as
// ObjectInstance or as the same requests inline (the copies an instance
// stands for).
std::string Lattice(bool instanced, int side, float radius) {
  const std::string object = "Disk 0 " + std::to_string(radius) +
                             " 360\nAttributeBegin\nColor [1 0 0]\nTranslate 0 0 0.02\n"
                             "Polygon \"P\" [0 0 0  0.05 0 0  0.05 0.05 0  0 0.05 0]\nAttributeEnd\n";
  std::string rib = "Attribute \"visibility\" \"int diffuse\" [1]\n";
  if (instanced) rib += "ObjectBegin \"blocker\"\n" + object + "ObjectEnd\n";
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      const float x = -0.75f + 1.5f * float(i) / float(side - 1), y = -0.75f + 1.5f * float(j) / float(side - 1);
      rib += "AttributeBegin\nTranslate " + std::to_string(x) + " " + std::to_string(y) + " 0.3\n";
      if ((i + j) % 2) rib += "Rotate 180 1 0 0\n";
      if (i % 3 == 0) rib += "Scale 1 -1 1\n";
      rib += instanced ? "ObjectInstance \"blocker\"\n" : object;
      rib += "AttributeEnd\n";
    }
  return rib;
}

struct Compared {
  Rendered instanced, copies;
  FrameReport instancedReport, copiesReport;  // their statistics
};

Compared RenderBoth(const std::string& surface, int side, float radius, int size) {
  Compared c;
  c.instanced = RenderRib(GroundWith(surface, Lattice(true, side, radius), size), 0, nullptr, &c.instancedReport);
  c.copies = RenderRib(GroundWith(surface, Lattice(false, side, radius), size), 0, nullptr, &c.copiesReport);
  return c;
}

// The largest and the mean difference of channel 0 between two images.
void Difference(const Image& a, const Image& b, double& largest, double& mean) {
  largest = mean = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const double d = std::abs(double(a.At(x, y)[0]) - double(b.At(x, y)[0]));
      largest = std::max(largest, d), mean += d;
    }
  mean /= double(a.width) * double(a.height);
}

TEST(Instances, InstancesOccludeAsTheirCopiesDoFromEitherSide) {
  // Only hits on the front of a surface occlude: turned-over instances
  // block the ground's rays, the others do not, so the hits' normals must
  // be those of the copies.
  WriteShader("visfront",
              "surface visfront(string sides = \"front\") { Ci = occlusion(P, normal(0, 0, 1), 256, \"hitsides\", sides);"
              " Oi = 1; }\n");
  for (const char* sides : {"front", "back", "both"}) {
    const Compared c = RenderBoth(std::string("Surface \"visfront\" \"sides\" \"") + sides + "\"", 4, 0.2f, 24);
    ASSERT_EQ(c.instanced.error, "");
    ASSERT_EQ(c.copies.error, "");
    EXPECT_EQ(c.instancedReport.stats.rayInstances, 16);
    EXPECT_EQ(c.instancedReport.stats.rayPrototypes, 2);  // upright and mirrored
    EXPECT_EQ(c.copiesReport.stats.rayInstances, 0);
    double largest = 0, mean = 0;
    Difference(c.instanced.image, c.copies.image, largest, mean);
    EXPECT_LE(largest, 0.02) << sides;
    EXPECT_LE(mean, 0.001) << sides;
    // The blockers are seen by the rays (the test can fail).
    EXPECT_GT(Sum(c.copies.image, 0), 0.5) << sides;
  }
}

TEST(Instances, ManyInstancesOfAMeshCostOneMeshAndOccludeAsCopies) {
  WriteShader("visoccl", "surface visoccl() { Ci = occlusion(P, normal(0, 0, 1), 64); Oi = 1; }\n");
  // 12 x 12 instances of a disk (kTraceCells^2 cells, two triangles each).
  const Compared c = RenderBoth("Surface \"visoccl\"", 12, 0.05f, 16);
  ASSERT_EQ(c.instanced.error, "");
  ASSERT_EQ(c.copies.error, "");
  const FrameStats &i = c.instancedReport.stats, &k = c.copiesReport.stats;
  EXPECT_EQ(i.rayInstances, 144);
  const int64_t ground = 2;
  // Each prototype's triangles once, against 144 copies of them (to 0.2%:
  // a sliver at the disk's centre is of zero area in one space and a
  // rounding error of area in the other).
  const double ratio = double(k.rayTriangles - ground) / double(i.rayTriangles - ground);
  EXPECT_NEAR(ratio, 72, 0.15);
  EXPECT_LT(i.rayBytes * 4, k.rayBytes) << i.rayBytes << " vs " << k.rayBytes;
  double largest = 0, mean = 0;
  Difference(c.instanced.image, c.copies.image, largest, mean);
  EXPECT_LE(largest, 0.05);
  EXPECT_LE(mean, 0.002);
  EXPECT_GT(Sum(c.copies.image, 0), 1.0);
}

}  // namespace
}  // namespace shl::reyes
