#include "omniguide/calib/two_mirror_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace omniguide::calib {
namespace {

constexpr int kIntrinsicCount = 3, kMirrorCount = 5;
constexpr double kSameLandmark = 1e-3;  // m: detections closer than this are one landmark
using Vector13 = Eigen::Matrix<double, kTwoMirrorParameterCount, 1>;

optics::MirrorAlignment AlignmentFrom(const double* p) {
  optics::MirrorAlignment a;
  a.lateral_offset = {p[0], p[1]};
  a.axial_offset = p[2];
  // Rotation vector τ(−cos φ, sin φ) (MirrorAlignment::TiltVector) back to τ and φ.
  a.tilt = std::hypot(p[3], p[4]);
  a.tilt_azimuth = a.tilt > 0.0 ? std::atan2(p[4], -p[3]) : 0.0;
  return a;
}

void AlignmentTo(const optics::MirrorAlignment& a, double* p) {
  const Eigen::Vector2d tilt = a.TiltVector();
  p[0] = a.lateral_offset.x();
  p[1] = a.lateral_offset.y();
  p[2] = a.axial_offset;
  p[3] = tilt.x();
  p[4] = tilt.y();
}

// One landmark in one mirror: the exact reprojection minus the detection (px).
class ReprojectionResidual {
 public:
  ReprojectionResidual(const optics::TwoMirrorCameraConfig& design, optics::MirrorId mirror,
                       const Eigen::Vector3d& position, const Eigen::Vector2d& pixel,
                       double sigma_px)
      : design_(design), mirror_(mirror), position_(position), pixel_(pixel), sigma_(sigma_px) {}

  bool operator()(const double* intrinsics, const double* alignment, double* residual) const {
    optics::TwoMirrorCameraConfig config = design_;
    config.as_built.focal_length_error = intrinsics[0] / design_.focal_length_px - 1.0;
    config.as_built.principal_point_offset =
        Eigen::Vector2d(intrinsics[1], intrinsics[2]) - design_.principal_point;
    (mirror_ == optics::MirrorId::kMirror1 ? config.as_built.mirror1 : config.as_built.mirror2) =
        AlignmentFrom(alignment);
    const Expected<optics::TwoMirrorCamera> camera = optics::TwoMirrorCamera::Create(config);
    if (!camera) return false;  // outside the valid misalignments: the step is refused
    const std::optional<Eigen::Vector2d> q = camera->ProjectExact(position_, mirror_);
    if (!q) return false;
    residual[0] = (q->x() - pixel_.x()) / sigma_;
    residual[1] = (q->y() - pixel_.y()) / sigma_;
    return true;
  }

 private:
  optics::TwoMirrorCameraConfig design_;
  optics::MirrorId mirror_;
  Eigen::Vector3d position_;
  Eigen::Vector2d pixel_;
  double sigma_;
};

// A Gaussian prior on a parameter block: (p − design) / σ per entry (σ = 0: no prior there).
template <int kSize>
struct PriorResidual {
  Eigen::Matrix<double, kSize, 1> design, inverse_sigma;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    for (int k = 0; k < kSize; ++k) residual[k] = (p[k] - design(k)) * inverse_sigma(k);
    return true;
  }
};

template <int kSize>
ceres::CostFunction* MakePrior(const double* design, const Eigen::Matrix<double, kSize, 1>& sigma) {
  auto* prior = new PriorResidual<kSize>;
  for (int k = 0; k < kSize; ++k) {
    prior->design(k) = design[k];
    prior->inverse_sigma(k) = sigma(k) > 0.0 ? 1.0 / sigma(k) : 0.0;
  }
  return new ceres::AutoDiffCostFunction<PriorResidual<kSize>, kSize, kSize>(prior);
}

}  // namespace

const std::array<TwoMirrorParameterInfo, kTwoMirrorParameterCount>& TwoMirrorParameters() {
  static const std::array<TwoMirrorParameterInfo, kTwoMirrorParameterCount> info = {{
      {"focal_length", "px"},
      {"principal_point_u", "px"},
      {"principal_point_v", "px"},
      {"mirror1_lateral_x", "m"},
      {"mirror1_lateral_y", "m"},
      {"mirror1_axial", "m"},
      {"mirror1_tilt_x", "rad"},
      {"mirror1_tilt_y", "rad"},
      {"mirror2_lateral_x", "m"},
      {"mirror2_lateral_y", "m"},
      {"mirror2_axial", "m"},
      {"mirror2_tilt_x", "rad"},
      {"mirror2_tilt_y", "rad"},
  }};
  return info;
}

Vector13 ToParameterVector(const optics::TwoMirrorCameraConfig& config) {
  Vector13 p;
  p(0) = config.focal_length_px * (1.0 + config.as_built.focal_length_error);
  p.segment<2>(1) = config.principal_point + config.as_built.principal_point_offset;
  AlignmentTo(config.as_built.mirror1, p.data() + kIntrinsicCount);
  AlignmentTo(config.as_built.mirror2, p.data() + kIntrinsicCount + kMirrorCount);
  return p;
}

optics::TwoMirrorCameraConfig FromParameterVector(const optics::TwoMirrorCameraConfig& design,
                                                  const Vector13& p) {
  optics::TwoMirrorCameraConfig config = design;
  config.as_built.focal_length_error = p(0) / design.focal_length_px - 1.0;
  config.as_built.principal_point_offset = p.segment<2>(1) - design.principal_point;
  config.as_built.mirror1 = AlignmentFrom(p.data() + kIntrinsicCount);
  config.as_built.mirror2 = AlignmentFrom(p.data() + kIntrinsicCount + kMirrorCount);
  return config;
}

bool TwoMirrorFitOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (max_iterations < 1 || max_iterations > 10000) return fail("max iterations in [1, 10000]");
  if (min_landmarks_per_mirror < 7) return fail("at least 7 landmarks per mirror (5 unknowns)");
  if (!(detection_sigma_px > 0.0) || !std::isfinite(detection_sigma_px))
    return fail("the detection sigma must be > 0 px");
  for (const double prior : {prior_focal_length_share, prior_principal_point_px,
                             prior_lateral_offset, prior_axial_offset, prior_tilt}) {
    if (!(prior >= 0.0) || !std::isfinite(prior)) return fail("priors must be >= 0 (0: none)");
  }
  return true;
}

Expected<TwoMirrorFit> FitTwoMirrorModel(const std::vector<LandmarkDetection>& detections,
                                         const optics::TwoMirrorCamera& design,
                                         const TwoMirrorFitOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  optics::TwoMirrorCameraConfig design_config = design.config();
  design_config.as_built = optics::AsBuilt();

  Vector13 parameters = ToParameterVector(design_config);
  double* intrinsics = parameters.data();
  double* mirror_blocks[2] = {parameters.data() + kIntrinsicCount,
                              parameters.data() + kIntrinsicCount + kMirrorCount};
  ceres::Problem problem;
  std::array<std::vector<ceres::ResidualBlockId>, 2> blocks;
  TwoMirrorFit fit;
  for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
    const int index = MirrorIndex(id);
    for (const LandmarkDetection& d : detections) {
      if (!d.pixel[index] || !d.pixel[index]->allFinite() || !d.position.allFinite()) continue;
      auto* cost = new ceres::NumericDiffCostFunction<ReprojectionResidual, ceres::CENTRAL, 2,
                                                      kIntrinsicCount, kMirrorCount>(
          new ReprojectionResidual(design_config, id, d.position, *d.pixel[index],
                                   options.detection_sigma_px));
      blocks[index].push_back(
          problem.AddResidualBlock(cost, nullptr, intrinsics, mirror_blocks[index]));
    }
    fit.points[index] = static_cast<int>(blocks[index].size());
    // Landmarks, not detections: the same point seen again adds no geometry.
    std::vector<Eigen::Vector3d> distinct;
    for (const LandmarkDetection& d : detections) {
      if (!d.pixel[index] || !d.position.allFinite()) continue;
      const bool seen = std::any_of(
          distinct.begin(), distinct.end(),
          [&](const Eigen::Vector3d& p) { return (p - d.position).norm() < kSameLandmark; });
      if (!seen) distinct.push_back(d.position);
    }
    if (fit.points[index] >= options.min_landmarks_per_mirror &&
        static_cast<int>(distinct.size()) < options.min_landmarks_per_mirror) {
      return Error::InvalidInput(std::string(kMirrorKeys[index]) + ": " +
                                 std::to_string(fit.points[index]) + " detections of only " +
                                 std::to_string(distinct.size()) +
                                 " distinct landmarks (1 mm apart); the model fit needs " +
                                 std::to_string(options.min_landmarks_per_mirror));
    }
    if (fit.points[index] < options.min_landmarks_per_mirror) {
      return Error::InvalidInput(std::string(kMirrorKeys[index]) + ": " +
                                 std::to_string(fit.points[index]) +
                                 " landmarks seen, the model fit needs at least " +
                                 std::to_string(options.min_landmarks_per_mirror));
    }
  }
  const Vector13 design_vector = parameters;
  const Eigen::Vector3d intrinsic_sigma(
      options.prior_focal_length_share * design_config.focal_length_px,
      options.prior_principal_point_px, options.prior_principal_point_px);
  Eigen::Matrix<double, kMirrorCount, 1> mirror_sigma;
  mirror_sigma << options.prior_lateral_offset, options.prior_lateral_offset,
      options.prior_axial_offset, options.prior_tilt, options.prior_tilt;
  problem.AddResidualBlock(MakePrior<kIntrinsicCount>(design_vector.data(), intrinsic_sigma),
                           nullptr, intrinsics);
  for (int index = 0; index < 2; ++index) {
    problem.AddResidualBlock(
        MakePrior<kMirrorCount>(design_vector.data() + kIntrinsicCount + kMirrorCount * index,
                                mirror_sigma),
        nullptr, mirror_blocks[index]);
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-12;
  solver.gradient_tolerance = 1e-12;
  solver.num_threads = 1;  // deterministic
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  fit.iterations = static_cast<int>(summary.iterations.size());
  // A detection matched to the wrong landmark (or a blob half hidden by a rim) is far off the
  // fitted model; drop those beyond kOutlierShare × the RMS (and beyond kOutlierFloor σ) and
  // fit again, twice at most.
  constexpr double kOutlierShare = 4.0, kOutlierFloor = 4.0;
  for (int round = 0; round < 2 && summary.termination_type != ceres::FAILURE; ++round) {
    bool dropped = false;
    double sum = 0.0;
    int count = 0;
    std::array<std::vector<double>, 2> norms;
    for (int index = 0; index < 2; ++index) {
      for (const ceres::ResidualBlockId id : blocks[index]) {
        double residual[2] = {0.0, 0.0}, cost = 0.0;
        problem.EvaluateResidualBlock(id, false, &cost, residual, nullptr);
        const double norm = std::hypot(residual[0], residual[1]);
        norms[index].push_back(norm);
        sum += norm * norm;
        ++count;
      }
    }
    const double limit =
        std::max(kOutlierShare * std::sqrt(sum / std::max(1, count)), kOutlierFloor);
    for (int index = 0; index < 2; ++index) {
      std::vector<ceres::ResidualBlockId> kept;
      for (std::size_t k = 0; k < blocks[index].size(); ++k) {
        if (norms[index][k] > limit &&
            static_cast<int>(blocks[index].size()) - 1 >= options.min_landmarks_per_mirror) {
          problem.RemoveResidualBlock(blocks[index][k]);
          ++fit.rejected[index];
        } else {
          kept.push_back(blocks[index][k]);
        }
      }
      dropped = dropped || kept.size() != blocks[index].size();
      blocks[index] = std::move(kept);
    }
    if (!dropped) break;
    ceres::Solve(solver, &problem, &summary);
    fit.iterations += static_cast<int>(summary.iterations.size());
  }
  fit.points = {static_cast<int>(blocks[0].size()), static_cast<int>(blocks[1].size())};
  fit.converged = summary.termination_type == ceres::CONVERGENCE;
  if (summary.termination_type == ceres::FAILURE || !parameters.allFinite()) {
    return Error::Runtime("the model fit failed: " + summary.message);
  }
  fit.parameters = parameters;
  fit.config = FromParameterVector(design_config, parameters);
  if (Expected<optics::TwoMirrorCamera> check = optics::TwoMirrorCamera::Create(fit.config);
      !check) {
    return Error::Runtime("the model fit left the valid camera: " + check.error().message);
  }
  const int total = fit.points[0] + fit.points[1];
  double detection_cost = 0.0;  // in units of detection_sigma_px²
  for (int index = 0; index < 2; ++index) {
    ceres::Problem::EvaluateOptions evaluate;
    evaluate.residual_blocks = blocks[index];
    double cost = 0.0;
    problem.Evaluate(evaluate, &cost, nullptr, nullptr, nullptr);
    detection_cost += cost;
    fit.rms_px[index] = options.detection_sigma_px * std::sqrt(2.0 * cost / fit.points[index]);
  }
  // Covariance of all 13 parameters, scaled by the residuals' variance.
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.null_space_rank = -1;
  ceres::Covariance covariance(covariance_options);
  const std::vector<const double*> parameter_blocks = {intrinsics, mirror_blocks[0],
                                                       mirror_blocks[1]};
  if (!covariance.Compute(parameter_blocks, &problem)) {
    return Error::InvalidInput(
        "the landmarks do not determine the camera (singular covariance): use a rig that "
        "surrounds the camera");
  }
  covariance.GetCovarianceMatrix(parameter_blocks, fit.covariance.data());
  // The detections' residuals are in units of the assumed sigma; scale by what they showed
  // (the reduced χ²), so that the σ follow the detections' real noise.
  const double dof = 2.0 * total - kTwoMirrorParameterCount;
  const double variance = dof > 0.0 ? 2.0 * detection_cost / dof : 0.0;
  fit.covariance *= variance;
  for (int k = 0; k < kTwoMirrorParameterCount; ++k) {
    fit.sigma(k) = std::sqrt(std::max(0.0, fit.covariance(k, k)));
  }
  fit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return fit;
}

}  // namespace omniguide::calib
