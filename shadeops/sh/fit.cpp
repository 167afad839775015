#include "shadeops/sh/fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>

#include "shadeops/sh/basis.h"
#include "shadeops/sh/irradiance.h"
#include "shadeops/sh/rotation.h"
#include "shadeops/sh/sampling.h"

namespace shl {

namespace {

// residual = scale * (sum_i row_i * L_i) - target. Linear in the parameter
// block, so the Jacobian is the row itself (no autodiff needed).
class LinearResidual final : public ceres::CostFunction {
 public:
  LinearResidual(std::vector<double> row, double target) : row_(std::move(row)), target_(target) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(int(row_.size()));
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    double sum = 0;
    for (size_t i = 0; i < row_.size(); ++i) sum += row_[i] * params[0][i];
    residuals[0] = sum - target_;
    if (jacobians && jacobians[0]) std::copy(row_.begin(), row_.end(), jacobians[0]);
    return true;
  }

 private:
  std::vector<double> row_;
  double target_;
};

// residual = weight * min(0, L(w)): only negative reconstructed radiance costs.
class NonNegativeResidual final : public ceres::CostFunction {
 public:
  NonNegativeResidual(std::vector<double> basis, double weight)
      : basis_(std::move(basis)), weight_(weight) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(int(basis_.size()));
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    double value = 0;
    for (size_t i = 0; i < basis_.size(); ++i) value += basis_[i] * params[0][i];
    const bool active = value < 0;
    residuals[0] = active ? weight_ * value : 0.0;
    if (jacobians && jacobians[0])
      for (size_t i = 0; i < basis_.size(); ++i) jacobians[0][i] = active ? weight_ * basis_[i] : 0.0;
    return true;
  }

 private:
  std::vector<double> basis_;
  double weight_;
};

// residual = sqrt(w) * L_i for one coefficient (the prior on high bands).
class PriorResidual final : public ceres::CostFunction {
 public:
  PriorResidual(int size, int index, double weight) : index_(index), weight_(weight) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(size);
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    residuals[0] = weight_ * params[0][index_];
    if (jacobians && jacobians[0]) {
      std::fill(jacobians[0], jacobians[0] + parameter_block_sizes()[0], 0.0);
      jacobians[0][index_] = weight_;
    }
    return true;
  }

 private:
  int index_;
  double weight_;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

Vec3 ShFitPredict(int bands, std::span<const Vec3> lighting, double albedo, const Vec3& n) {
  std::vector<double> y(ShCoefficientCount(bands));
  ShEvalGeneric(bands, DVec3(glm::normalize(n)), y.data());
  DVec3 e(0);
  for (int l = 0; l < bands; ++l) {
    const double a = ShIrradianceFactor(l);
    for (int m = -l; m <= l; ++m) e += a * y[ShIndex(l, m)] * DVec3(lighting[ShIndex(l, m)]);
  }
  return Vec3(albedo / kPi * e);
}

Expected<ShFitResult> ShFitLighting(std::span<const ShFitObservation> observations,
                                    const ShFitOptions& options) {
  // No "shfit: " in these messages: the tool puts its own name in front.
  if (Status s = ShCheckBands(options.bands); !s) return s;
  if (!(options.albedo > 0) || !std::isfinite(options.albedo))
    return Error{"albedo must be positive, got " + std::to_string(options.albedo)};
  for (const double weight : {options.robustScale, options.priorWeight, options.nonNegativeWeight})
    if (!(weight >= 0) || !std::isfinite(weight))
      return Error{"robust scale, prior and non-negativity weights must be finite and >= 0"};
  if (options.maxObservations < 0) return Error{"maxObservations must not be negative"};
  const int bands = options.bands;
  const int count = ShCoefficientCount(bands);

  // Deterministic subsampling keeps the problem size bounded for big images.
  std::vector<const ShFitObservation*> used;
  const size_t stride =
      options.maxObservations > 0
          ? std::max<size_t>(1, (observations.size() + options.maxObservations - 1) / options.maxObservations)
          : 1;
  for (size_t i = 0; i < observations.size(); i += stride) {
    const ShFitObservation& o = observations[i];
    if (!IsFinite(o.normal) || !IsFinite(o.radiance) || !(o.weight > 0)) continue;
    if (!IsUnit(o.normal, 1e-2)) continue;
    used.push_back(&o);
  }
  if (int(used.size()) < count)
    return Error{std::to_string(used.size()) + " usable observations, need at least " +
                 std::to_string(count) + " for " + std::to_string(bands) + " bands"};

  // Scale of the robust loss from the data, so it is independent of exposure.
  std::vector<double> levels;
  levels.reserve(used.size());
  for (const auto* o : used) levels.push_back((double(o->radiance.r) + o->radiance.g + o->radiance.b) / 3.0);
  const double median = std::max(Median(levels), 1e-12);

  std::vector<std::vector<double>> params(3, std::vector<double>(count, 0.0));
  // Start from a constant light that explains the median radiance.
  const double y00 = 0.5 / std::sqrt(kPi);
  for (auto& p : params) p[0] = median * kPi / options.albedo / (kPi * y00);

  ceres::Problem::Options problemOptions;
  problemOptions.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problemOptions);
  std::vector<double> y(count);
  for (const auto* o : used) {
    ShEvalGeneric(bands, DVec3(o->normal), y.data());
    std::vector<double> row(count);
    const double w = std::sqrt(double(o->weight));
    for (int l = 0; l < bands; ++l)
      for (int m = -l; m <= l; ++m)
        row[ShIndex(l, m)] = w * options.albedo / kPi * ShIrradianceFactor(l) * y[ShIndex(l, m)];
    for (int c = 0; c < 3; ++c) {
      ceres::LossFunction* loss =
          options.robustScale > 0 ? new ceres::CauchyLoss(options.robustScale * median) : nullptr;
      problem.AddResidualBlock(new LinearResidual(row, w * o->radiance[c]), loss, params[c].data());
    }
  }
  if (options.nonNegativeWeight > 0 && options.nonNegativeDirections > 0) {
    SampleOptions so;
    so.distribution = SampleDistribution::Hammersley;
    const int side = std::max(1, int(std::sqrt(double(options.nonNegativeDirections))));
    auto dirs = GenerateSamples(side, side, so);
    if (!dirs) return Error{dirs.message()};
    // Weighted so the penalty is comparable to the data term per observation.
    const double weight = options.nonNegativeWeight * std::sqrt(double(used.size()) / dirs->size());
    for (const Vec3& d : *dirs) {
      std::vector<double> basis(count);
      ShEvalGeneric(bands, DVec3(d), basis.data());
      for (int c = 0; c < 3; ++c)
        problem.AddResidualBlock(new NonNegativeResidual(basis, weight), nullptr, params[c].data());
    }
  }
  if (options.priorWeight > 0) {
    for (int l = 3; l < bands; ++l) {
      const double w = std::sqrt(options.priorWeight * double(used.size())) * l * (l + 1);
      for (int m = -l; m <= l; ++m)
        for (int c = 0; c < 3; ++c)
          problem.AddResidualBlock(new PriorResidual(count, ShIndex(l, m), w), nullptr,
                                   params[c].data());
    }
  }

  ceres::Solver::Options solverOptions;
  solverOptions.linear_solver_type = ceres::DENSE_QR;
  solverOptions.max_num_iterations = options.maxIterations;
  solverOptions.num_threads = 1;
  solverOptions.logging_type = ceres::SILENT;
  solverOptions.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(solverOptions, &problem, &summary);
  if (!summary.IsSolutionUsable())
    return Error{"the solver found no usable solution: " + OneLine(summary.message)};

  ShFitResult result;
  result.bands = bands;
  result.lighting.resize(count);
  for (int i = 0; i < count; ++i) {
    result.lighting[i] = Vec3(float(params[0][i]), float(params[1][i]), float(params[2][i]));
    if (!IsFinite(result.lighting[i]))
      return Error{"the fitted SH coefficient " + std::to_string(i) +
                   " is beyond the float range (are the image's values near the float maximum?)"};
  }
  result.observations = int(used.size());
  result.iterations = int(summary.iterations.size());
  result.summary = summary.BriefReport();
  double sq = 0;
  for (const auto* o : used) {
    const Vec3 d = ShFitPredict(bands, result.lighting, options.albedo, o->normal) - o->radiance;
    sq += glm::dot(d, d) / 3.0;
  }
  result.rmsResidual = std::sqrt(sq / used.size());
  return result;
}

Expected<std::vector<ShFitObservation>> ObservationsFromBall(const Image& image, double cx,
                                                             double cy, double radius) {
  if (image.channels < 3) return Error{"ball image needs 3 colour channels, has " + std::to_string(image.channels)};
  if (!(radius >= 2)) return Error{"ball radius must be at least 2 pixels"};
  if (cx - radius < -0.5 || cy - radius < -0.5 || cx + radius > image.width + 0.5 ||
      cy + radius > image.height + 0.5)
    return Error{"ball (centre " + std::to_string(cx) + "," + std::to_string(cy) + ", radius " +
                 std::to_string(radius) + ") does not fit in the " + std::to_string(image.width) +
                 "x" + std::to_string(image.height) + " image"};
  std::vector<ShFitObservation> out;
  const int x0 = std::max(0, int(cx - radius)), x1 = std::min(image.width - 1, int(cx + radius));
  const int y0 = std::max(0, int(cy - radius)), y1 = std::min(image.height - 1, int(cy + radius));
  for (int py = y0; py <= y1; ++py) {
    for (int px = x0; px <= x1; ++px) {
      const double nx = (px + 0.5 - cx) / radius;
      const double ny = -(py + 0.5 - cy) / radius;
      const double r2 = nx * nx + ny * ny;
      if (r2 > 0.98 * 0.98) continue;
      const float* p = image.At(px, py);
      out.push_back({Vec3(float(nx), float(ny), float(std::sqrt(1 - r2))), Vec3(p[0], p[1], p[2]), 1.f});
    }
  }
  return out;
}

Expected<std::vector<ShFitObservation>> ObservationsFromNormalMap(const Image& beauty,
                                                                  const Image& normals,
                                                                  bool unsignedEncoding) {
  if (beauty.width != normals.width || beauty.height != normals.height)
    return Error{"beauty image is " + std::to_string(beauty.width) + "x" + std::to_string(beauty.height) +
                 " but the normal image is " + std::to_string(normals.width) + "x" +
                 std::to_string(normals.height)};
  if (beauty.channels < 3 || normals.channels < 3)
    return Error{"beauty and normal images need at least 3 channels"};
  std::vector<ShFitObservation> out;
  for (int py = 0; py < beauty.height; ++py) {
    for (int px = 0; px < beauty.width; ++px) {
      const float* q = normals.At(px, py);
      Vec3 n(q[0], q[1], q[2]);
      if (unsignedEncoding) n = n * 2.f - 1.f;
      const float len = glm::length(n);
      if (!std::isfinite(len) || len < 0.5f) continue;
      const float* p = beauty.At(px, py);
      out.push_back({n / len, Vec3(p[0], p[1], p[2]), 1.f});
    }
  }
  return out;
}

DMat3 ShFitFrameToMap(ShUpAxis up, double rotateDegrees) {
  // glm matrices are built from columns: the images of +x, +y, +z.
  const DMat3 upToMap = up == ShUpAxis::Y ? DMat3(1, 0, 0, 0, 0, 1, 0, -1, 0) : DMat3(1.0);
  const double a = rotateDegrees * kPi / 180, c = std::cos(a), s = std::sin(a);
  const DMat3 turn(c, s, 0, -s, c, 0, 0, 0, 1);
  return turn * upToMap;
}

static_assert(sizeof(Vec3) == 3 * sizeof(float), "RGB lighting is applied as 3 interleaved channels");

Status ShFitRotateLighting(ShFitResult& result, const DMat3& frameToTarget) {
  auto rot = ShRotation::Make(result.bands, frameToTarget);
  if (!rot) return rot.status();
  if (result.lighting.size() != size_t(ShCoefficientCount(result.bands)))
    return MakeError("SH fit: lighting has " + std::to_string(result.lighting.size()) +
                     " coefficients for " + std::to_string(result.bands) + " bands");
  rot->Apply(&result.lighting[0].x, &result.lighting[0].x, 3);  // Vec3 is 3 packed floats
  for (size_t i = 0; i < result.lighting.size(); ++i)
    if (!IsFinite(result.lighting[i]))
      return MakeError("SH fit: coefficient " + std::to_string(i) + " is beyond the float range once turned into the map frame");
  return Status::Ok();
}

}  // namespace shl
