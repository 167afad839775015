// The renderer's textured, displaced path: a PPM texture (read natively,
// util/nativetexture.h) renders the same picture as the same pixels stored
// as an EXR (OpenImageIO's TextureSystem; a TIFF would be read natively
// too), for a surface's colour lookup and for a displacement shader's bump
// lookup.
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/unit/reyes/reyestest.h"
#include "util/texture.h"

namespace shl::reyes {
namespace {

// A 32x32 checker of 8x8 squares in two colours on the 8-bit grid, written
// as a PPM and as a float EXR of the same values.
void WriteCheckers(const std::string& ppm, const std::string& exr) {
  const int n = 32;
  const unsigned char a[3] = {230, 200, 40}, b[3] = {30, 60, 160};
  Image img(n, n, 3);
  std::ofstream out(ppm, std::ios::binary);
  out << "P6\n" << n << " " << n << "\n255\n";
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const unsigned char* c = ((x / 8 + y / 8) % 2) ? a : b;
      for (int k = 0; k < 3; ++k) {
        out.put(char(c[k]));
        img.At(x, y)[k] = c[k] / 255.f;
      }
    }
  out.close();
  WriteOptions full;
  full.fullFloat = true;
  ASSERT_TRUE(WriteImage(exr, img, full).ok());
}

// A sphere filling a 96x96 view, coloured by paintedplastic and bumped by
// the checker, from the texture named.
std::string Scene(const std::string& tex) {
  return "Format 96 96 1\nQuantize \"rgba\" 0 0 0 0\nPixelSamples 2 2\nProjection \"perspective\" \"fov\" 30\n"
         "WorldBegin\nLightSource \"distantlight\" 1 \"from\" [1 1 -1] \"to\" [0 0 0]\n"
         "LightSource \"ambientlight\" 2 \"intensity\" 0.1\nTranslate 0 0 5\nRotate 90 1 0 0\n"
         "Attribute \"displacementbound\" \"float sphere\" [0.1]\n"
         "Displacement \"bumpy\" \"float Km\" [0.05] \"string texturename\" [\"" + tex + "\"]\n"
         "Surface \"paintedplastic\" \"string texturename\" [\"" + tex + "\"]\n"
         "Sphere 1 -1 1 360\nWorldEnd\n";
}

TEST(RenderTexspeed, PpmTextureRendersAsTheSameExr) {
  const std::string ppm = TestDir() + "texspeed.ppm", exr = TestDir() + "texspeed.exr";
  WriteCheckers(ppm, exr);
  Rendered native = RenderRib(Scene(ppm), 1), oiio = RenderRib(Scene(exr), 1);
  ASSERT_TRUE(native.error.empty()) << native.error;
  ASSERT_TRUE(oiio.error.empty()) << oiio.error;
  ASSERT_EQ(native.image.width, oiio.image.width);
  // The texture covers the sphere's 3 x 96 visible pixels with 32 texels:
  // magnified everywhere but at the poles, where the MIP pyramid of the
  // native path blurs what OpenImageIO's one level aliases.
  double sq = 0, lit = 0;
  int far = 0;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 96; ++x)
      for (int k = 0; k < 3; ++k) {
        const float d = native.image.At(x, y)[k] - oiio.image.At(x, y)[k];
        sq += d * d;
        far += std::abs(d) > 0.05f;
        lit += oiio.image.At(x, y)[k] > 0.05f;
      }
  EXPECT_GT(lit, 0.5 * 3 * 96 * 96 * 0.5);  // the sphere is there, and lit
  EXPECT_LT(std::sqrt(sq / (3 * 96 * 96)), 2e-3);
  EXPECT_LT(far, 20);
}

}  // namespace
}  // namespace shl::reyes
