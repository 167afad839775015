// Inverse lighting (Ramamoorthi, section 0.4.3): estimate the SH lighting
// that produced an image of a diffuse object with known normals.
//
// Model: a Lambertian surface of albedo rho seen under distant lighting with
// SH radiance coefficients L_lm shows the radiance
//     B(n) = rho/pi * E(n),   E(n) = sum_lm Ahat_l L_lm Y_lm(n)      (eq. 24)
// Inverse lighting is the deconvolution L_lm = E_lm / Ahat_l. It is well
// conditioned for bands 0..2 only: Ahat_l decays as l^-5/2 and vanishes for
// odd l > 1, so higher bands need a prior. ShFitLighting solves the
// nonlinear problem with Ceres:
//   - one residual per observation and colour channel, under a robust
//     (Cauchy) loss so specular highlights and mislabelled pixels barely pull;
//   - a Tikhonov prior on bands l > 2 (weight priorWeight * l^2(l+1)^2);
//   - a penalty on negative reconstructed radiance at a set of directions
//     over the sphere (light cannot be negative).
// The result is the radiance (lighting) L_lm in the frame of the normals, in
// the basis of basis.h, ready for `shrelight --light sh:FILE`.
//
// The library reads no files itself; ObservationsFromBall and
// ObservationsFromNormalMap turn images (util/imageio.h) into observations.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "util/error.h"
#include "util/imageio.h"
#include "util/math.h"

namespace shl {

struct ShFitObservation {
  Vec3 normal;    // unit surface normal
  Vec3 radiance;  // observed RGB radiance
  float weight = 1.f;
};

struct ShFitOptions {
  int bands = 3;                 // 3 bands = 9 coefficients per colour
  double albedo = 1.0;           // rho in B = rho/pi * E
  // Scale of the Cauchy loss, relative to the median observed radiance;
  // <= 0 selects plain least squares.
  double robustScale = 0.1;
  double priorWeight = 1e-3;     // Tikhonov weight on bands > 2
  double nonNegativeWeight = 1.0;
  int nonNegativeDirections = 400;
  int maxObservations = 50000;   // deterministic subsampling above this
  int maxIterations = 100;
};

struct ShFitResult {
  int bands = 0;
  std::vector<Vec3> lighting;  // L_lm, ShCoefficientCount(bands) RGB values
  int observations = 0;        // observations actually used
  double rmsResidual = 0;      // RMS of (model - observed) over used observations
  int iterations = 0;
  std::string summary;         // Ceres' one-line report
};

Expected<ShFitResult> ShFitLighting(std::span<const ShFitObservation> observations,
                                    const ShFitOptions& options = {});

// Frames. The fit comes out in the frame of the normals (for a ball: its
// camera frame, +x right, +y up, +z towards the viewer). shenv and
// shrelight's sh: lights use the z-up lat-long map frame of the thesis
// (DirectionFromSpherical; shrelight --map-up places it in the world).
// ShFitFrameToMap is the rotation taking directions of the normals' frame to
// the map frame, with shrelight's conventions:
//   up = Y: the normals' +y is the map's zenith, as `shrelight --map-up y`
//           reads a world: (x, y, z) -> (x, -z, y). For a level photo of a
//           ball the camera then faces map +y (phi = 90 degrees).
//   up = Z: the normals' frame is already z-up (a ball photographed from
//           straight above, or world-space normals of a z-up world).
// followed by a turn of rotateDegrees about map +z, counter-clockwise seen
// from above, the same sense as shrelight's `env:MAP:DEGREES`.
enum class ShUpAxis { Y, Z };
DMat3 ShFitFrameToMap(ShUpAxis up, double rotateDegrees);

// Re-expresses fitted lighting in another frame: with R = frameToTarget the
// new lighting is L'(w) = L(R^T w) (ShRotation). Fails on a matrix that is
// not a rotation.
Status ShFitRotateLighting(ShFitResult& result, const DMat3& frameToTarget);

// The radiance the model predicts at normal n for lighting L (RGB, `bands`).
Vec3 ShFitPredict(int bands, std::span<const Vec3> lighting, double albedo, const Vec3& n);

// A photographed (or rendered) ball under orthographic view: centre (cx, cy)
// and radius r in pixels, image x to the right and y down. Normals are in
// camera space: +x right, +y up, +z towards the viewer. Pixels whose centre
// lies outside 0.98 r (the silhouette is unreliable) are skipped.
Expected<std::vector<ShFitObservation>> ObservationsFromBall(const Image& image, double cx,
                                                             double cy, double radius);

// A beauty image plus a normal image of the same size. Normals are signed
// ([-1,1], float images) or, with unsignedEncoding, stored as (n+1)/2 (8-bit
// normal maps). Pixels whose normal is shorter than 0.5 are background.
Expected<std::vector<ShFitObservation>> ObservationsFromNormalMap(const Image& beauty,
                                                                  const Image& normals,
                                                                  bool unsignedEncoding);

}  // namespace shl
