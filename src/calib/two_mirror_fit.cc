#include "omniguide/calib/two_mirror_fit.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>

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

// A point's exact reprojection through `mirror` of the camera the blocks describe, minus its
// detection, in units of the detection sigma. False outside the valid misalignments (the
// solver then refuses the step) or where no reflection reaches the point.
bool ExactResidual(const optics::TwoMirrorCameraConfig& design, optics::MirrorId mirror,
                   const double* intrinsics, const double* alignment, const Eigen::Vector3d& point,
                   const Eigen::Vector2d& pixel, double sigma, double* residual) {
  optics::TwoMirrorCameraConfig config = design;
  config.as_built.focal_length_error = intrinsics[0] / design.focal_length_px - 1.0;
  config.as_built.principal_point_offset =
      Eigen::Vector2d(intrinsics[1], intrinsics[2]) - design.principal_point;
  (mirror == optics::MirrorId::kMirror1 ? config.as_built.mirror1 : config.as_built.mirror2) =
      AlignmentFrom(alignment);
  const Expected<optics::TwoMirrorCamera> camera = optics::TwoMirrorCamera::Create(config);
  if (!camera) return false;
  const std::optional<Eigen::Vector2d> q = camera->ProjectExact(point, mirror);
  if (!q) return false;
  residual[0] = (q->x() - pixel.x()) / sigma;
  residual[1] = (q->y() - pixel.y()) / sigma;
  return true;
}

// One landmark (known in the CCS) in one mirror.
class ReprojectionResidual {
 public:
  ReprojectionResidual(const optics::TwoMirrorCameraConfig& design, optics::MirrorId mirror,
                       const Eigen::Vector3d& position, const Eigen::Vector2d& pixel,
                       double sigma_px)
      : design_(design), mirror_(mirror), position_(position), pixel_(pixel), sigma_(sigma_px) {}

  bool operator()(const double* intrinsics, const double* alignment, double* residual) const {
    return ExactResidual(design_, mirror_, intrinsics, alignment, position_, pixel_, sigma_,
                         residual);
  }

 private:
  optics::TwoMirrorCameraConfig design_;
  optics::MirrorId mirror_;
  Eigen::Vector3d position_;
  Eigen::Vector2d pixel_;
  double sigma_;
};

// One board corner (known in the board frame) in one mirror; the board's pose is a block of
// six: a rotation vector (rad) and a translation (m), T_cam_board.
class BoardCornerResidual {
 public:
  BoardCornerResidual(const optics::TwoMirrorCameraConfig& design, optics::MirrorId mirror,
                      const Eigen::Vector3d& corner, const Eigen::Vector2d& pixel, double sigma_px)
      : design_(design), mirror_(mirror), corner_(corner), pixel_(pixel), sigma_(sigma_px) {}

  bool operator()(const double* intrinsics, const double* alignment, const double* pose,
                  double* residual) const {
    double rotated[3];
    ceres::AngleAxisRotatePoint(pose, corner_.data(), rotated);
    const Eigen::Vector3d point(rotated[0] + pose[3], rotated[1] + pose[4], rotated[2] + pose[5]);
    return ExactResidual(design_, mirror_, intrinsics, alignment, point, pixel_, sigma_, residual);
  }

 private:
  optics::TwoMirrorCameraConfig design_;
  optics::MirrorId mirror_;
  Eigen::Vector3d corner_;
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

const char* FitScopeName(FitScope scope) {
  switch (scope) {
    case FitScope::kIntrinsics:
      return "intrinsics";
    case FitScope::kIntrinsicsAndAxial:
      return "intrinsics+axial";
    case FitScope::kFull:
      break;
  }
  return "full";
}

bool TwoMirrorFitOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (max_iterations < 1 || max_iterations > 10000) return fail("max iterations in [1, 10000]");
  if (outlier_rounds < 0 || outlier_rounds > 10) return fail("outlier rounds in [0, 10]");
  if (min_landmarks_per_mirror < 7) return fail("at least 7 landmarks per mirror (5 unknowns)");
  if (!(detection_sigma_px > 0.0) || !std::isfinite(detection_sigma_px))
    return fail("the detection sigma must be > 0 px");
  for (const double prior : {prior_focal_length_share, prior_principal_point_px,
                             prior_lateral_offset, prior_axial_offset, prior_tilt}) {
    if (!(prior >= 0.0) || !std::isfinite(prior)) return fail("priors must be >= 0 (0: none)");
  }
  return true;
}

namespace {

int FreeParameterCount(FitScope scope) {
  switch (scope) {
    case FitScope::kIntrinsics:
      return kIntrinsicCount;
    case FitScope::kIntrinsicsAndAxial:
      return kIntrinsicCount + 2;
    case FitScope::kFull:
      break;
  }
  return kTwoMirrorParameterCount;
}

// The camera's parameter blocks and the residuals on them, per mirror; what the landmark and
// the checkerboard fits share. The blocks live in `parameters`: it must not move once residuals
// refer to it.
struct FitProblem {
  ceres::Problem problem;
  Vector13 parameters;
  std::array<std::vector<ceres::ResidualBlockId>, 2> blocks;
  std::array<std::vector<int>, 2> sources;  // the input each residual block came from
  int nuisance_parameters = 0;              // beyond the camera's 13 (the boards' poses)
  FitScope scope = FitScope::kFull;
  double* intrinsics() { return parameters.data(); }
  double* mirror_block(int index) {
    return parameters.data() + kIntrinsicCount + kMirrorCount * index;
  }
};

Status CheckCount(int index, int count, const TwoMirrorFitOptions& options, const char* what) {
  if (count >= options.min_landmarks_per_mirror) return {};
  return Error::InvalidInput(std::string(kMirrorKeys[index]) + ": " + std::to_string(count) + " " +
                             what + " seen, the model fit needs at least " +
                             std::to_string(options.min_landmarks_per_mirror));
}

// The priors on the intrinsics and each mirror's pose (around the design), and the scope's
// constant parameters.
void AddPriors(FitProblem& fp, const optics::TwoMirrorCameraConfig& design_config,
               const TwoMirrorFitOptions& options) {
  ceres::Problem& problem = fp.problem;
  const Vector13 design_vector = ToParameterVector(design_config);
  const Eigen::Vector3d intrinsic_sigma(
      options.prior_focal_length_share * design_config.focal_length_px,
      options.prior_principal_point_px, options.prior_principal_point_px);
  Eigen::Matrix<double, kMirrorCount, 1> mirror_sigma;
  mirror_sigma << options.prior_lateral_offset, options.prior_lateral_offset,
      options.prior_axial_offset, options.prior_tilt, options.prior_tilt;
  problem.AddResidualBlock(MakePrior<kIntrinsicCount>(design_vector.data(), intrinsic_sigma),
                           nullptr, fp.intrinsics());
  for (int index = 0; index < 2; ++index) {
    problem.AddResidualBlock(
        MakePrior<kMirrorCount>(design_vector.data() + kIntrinsicCount + kMirrorCount * index,
                                mirror_sigma),
        nullptr, fp.mirror_block(index));
  }
  // A narrower scope holds the mirrors' other entries at the design (0).
  if (fp.scope == FitScope::kIntrinsics) {
    for (int index = 0; index < 2; ++index) {
      problem.SetParameterBlockConstant(fp.mirror_block(index));
    }
  } else if (fp.scope == FitScope::kIntrinsicsAndAxial) {
    for (int index = 0; index < 2; ++index) {
      problem.SetManifold(fp.mirror_block(index),
                          new ceres::SubsetManifold(kMirrorCount, {0, 1, 3, 4}));
    }
  }
}

// One outlier round: a detection matched to the wrong landmark (or a blob half hidden by a
// rim) is far off the fitted model; those beyond kOutlierShare × the RMS (and beyond
// kOutlierFloor σ) are dropped. Returns whether any was.
bool DropOutliers(FitProblem& fp, const TwoMirrorFitOptions& options, TwoMirrorFit& fit) {
  constexpr double kOutlierShare = 4.0, kOutlierFloor = 4.0;
  ceres::Problem& problem = fp.problem;
  std::array<std::vector<ceres::ResidualBlockId>, 2>& blocks = fp.blocks;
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
  const double limit = std::max(kOutlierShare * std::sqrt(sum / std::max(1, count)), kOutlierFloor);
  for (int index = 0; index < 2; ++index) {
    std::vector<ceres::ResidualBlockId> kept;
    std::vector<int> kept_sources;
    // What remains, not what there was, is held against the minimum: many outliers at once
    // must not leave a mirror with fewer points than its parameters need.
    int remaining = static_cast<int>(blocks[index].size());
    for (std::size_t k = 0; k < blocks[index].size(); ++k) {
      if (norms[index][k] > limit && remaining - 1 >= options.min_landmarks_per_mirror) {
        --remaining;
        problem.RemoveResidualBlock(blocks[index][k]);
        ++fit.rejected[index];
      } else {
        kept.push_back(blocks[index][k]);
        if (k < fp.sources[index].size()) kept_sources.push_back(fp.sources[index][k]);
      }
    }
    dropped = dropped || kept.size() != blocks[index].size();
    blocks[index] = std::move(kept);
    if (!fp.sources[index].empty()) fp.sources[index] = std::move(kept_sources);
  }
  return dropped;
}

// The camera's 13 parameters' covariance with any board poses left free: the camera's block
// of the inverse of the whole problem's JᵀJ (priors included), the poses marginalised, scaled
// by the reduced χ² of the detections (`detection_cost` in units of the assumed σ², over
// `total` points). Computed here rather than by ceres::Covariance, whose pseudo-inverse drops
// the weakest directions — with boards' poses among the parameters, exactly the directions a
// camera parameter trades against a pose, which would make its σ look small.
Status CameraCovariance(FitProblem& fp, double detection_cost, int total, TwoMirrorFit& fit) {
  ceres::Problem& problem = fp.problem;
  std::vector<double*> ordered = {fp.intrinsics(), fp.mirror_block(0), fp.mirror_block(1)};
  std::vector<double*> all;
  problem.GetParameterBlocks(&all);
  for (double* block : all) {
    if (std::find(ordered.begin(), ordered.end(), block) == ordered.end()) {
      ordered.push_back(block);
    }
  }
  ceres::Problem::EvaluateOptions jacobian_options;
  jacobian_options.parameter_blocks = ordered;
  ceres::CRSMatrix crs;
  problem.Evaluate(jacobian_options, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) {
      jacobian(row, crs.cols[k]) = crs.values[k];
    }
  }
  // Scaled to a unit diagonal (the parameters mix px, m and rad) before the rank test and the
  // inverse, so that the test asks whether a direction is determined, not what its units are.
  const Eigen::MatrixXd information = jacobian.transpose() * jacobian;
  const Eigen::VectorXd scale = information.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = scale.asDiagonal() * information * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled);
  const Eigen::VectorXd& values = eigen.eigenvalues();
  constexpr double kMinReciprocalCondition = 1e-12;
  if (eigen.info() != Eigen::Success ||
      !(values(0) > kMinReciprocalCondition * values.maxCoeff())) {
    return Error::InvalidInput(
        "the views do not determine the camera (singular covariance): use landmarks or boards "
        "that surround the camera");
  }
  const Eigen::MatrixXd inverse = scale.asDiagonal() * eigen.eigenvectors() *
                                  values.cwiseInverse().asDiagonal() *
                                  eigen.eigenvectors().transpose() * scale.asDiagonal();
  fit.covariance = inverse.topLeftCorner<kTwoMirrorParameterCount, kTwoMirrorParameterCount>();
  // The detections' residuals are in units of the assumed sigma; scale by what they showed
  // (the reduced χ²), so that the σ follow the detections' real noise.
  const double dof = 2.0 * total - FreeParameterCount(fp.scope) - fp.nuisance_parameters;
  const double variance = dof > 0.0 ? 2.0 * detection_cost / dof : 0.0;
  fit.covariance *= variance;
  for (int k = 0; k < kTwoMirrorParameterCount; ++k) {
    fit.sigma(k) = std::sqrt(std::max(0.0, fit.covariance(k, k)));
  }
  return Status::Ok();
}

// Priors, the solve, outlier rounds, the RMS and the camera's covariance.
Expected<TwoMirrorFit> Solve(FitProblem& fp, const optics::TwoMirrorCameraConfig& design_config,
                             const TwoMirrorFitOptions& options, TwoMirrorFit fit,
                             std::chrono::steady_clock::time_point start) {
  ceres::Problem& problem = fp.problem;
  AddPriors(fp, design_config, options);
  ceres::Solver::Options solver;
  solver.linear_solver_type = fp.nuisance_parameters > 0 ? ceres::DENSE_SCHUR : ceres::DENSE_QR;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-12;
  solver.gradient_tolerance = 1e-12;
  solver.num_threads = 1;  // deterministic
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  const auto solve = [&] {
    ceres::Solve(solver, &problem, &summary);
    fit.iterations += static_cast<int>(summary.iterations.size());
  };
  fit.iterations = 0;
  solve();
  // Refit without the outliers, outlier_rounds times at most.
  for (int round = 0; round < options.outlier_rounds && summary.termination_type != ceres::FAILURE;
       ++round) {
    if (!DropOutliers(fp, options, fit)) break;
    solve();
  }
  const std::array<std::vector<ceres::ResidualBlockId>, 2>& blocks = fp.blocks;
  fit.points = {static_cast<int>(blocks[0].size()), static_cast<int>(blocks[1].size())};
  fit.converged = summary.termination_type == ceres::CONVERGENCE;
  if (summary.termination_type == ceres::FAILURE || !fp.parameters.allFinite()) {
    return Error::Runtime("the model fit failed: " + summary.message);
  }
  fit.parameters = fp.parameters;
  fit.config = FromParameterVector(design_config, fp.parameters);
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
  fit.chi2 = 2.0 * detection_cost;
  fit.scope = fp.scope;
  // The σ are the full model's at this solution, whatever the scope: a parameter held at the
  // design shows how little the data and its prior pin it.
  for (int index = 0; index < 2; ++index) {
    problem.SetManifold(fp.mirror_block(index), nullptr);
    problem.SetParameterBlockVariable(fp.mirror_block(index));
  }
  if (Status s = CameraCovariance(fp, detection_cost, total, fit); !s) return s.error();
  fit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return fit;
}

// A landmark's residual in one mirror (its pixel there present and finite), on fp's blocks.
void AddLandmarkResidual(FitProblem& fp, const optics::TwoMirrorCameraConfig& design_config,
                         optics::MirrorId id, const LandmarkDetection& d, double sigma_px) {
  const int index = MirrorIndex(id);
  auto* cost = new ceres::NumericDiffCostFunction<ReprojectionResidual, ceres::CENTRAL, 2,
                                                  kIntrinsicCount, kMirrorCount>(
      new ReprojectionResidual(design_config, id, d.position, *d.pixel[index], sigma_px));
  fp.blocks[index].push_back(
      fp.problem.AddResidualBlock(cost, nullptr, fp.intrinsics(), fp.mirror_block(index)));
}

optics::TwoMirrorCameraConfig DesignConfig(const optics::TwoMirrorCamera& design) {
  optics::TwoMirrorCameraConfig config = design.config();
  config.as_built = optics::AsBuilt();
  return config;
}

}  // namespace

Expected<TwoMirrorFit> FitTwoMirrorModel(const std::vector<LandmarkDetection>& detections,
                                         const optics::TwoMirrorCamera& design,
                                         const TwoMirrorFitOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  const optics::TwoMirrorCameraConfig design_config = DesignConfig(design);
  FitProblem fp;
  fp.parameters = ToParameterVector(design_config);
  for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
    const int index = MirrorIndex(id);
    for (std::size_t k = 0; k < detections.size(); ++k) {
      const LandmarkDetection& d = detections[k];
      if (!d.pixel[index] || !d.pixel[index]->allFinite() || !d.position.allFinite()) continue;
      AddLandmarkResidual(fp, design_config, id, d, options.detection_sigma_px);
      fp.sources[index].push_back(static_cast<int>(k));
    }
    const int seen = static_cast<int>(fp.blocks[index].size());
    // Landmarks, not detections: the same point seen again adds no geometry.
    std::vector<Eigen::Vector3d> distinct;
    for (const LandmarkDetection& d : detections) {
      if (!d.pixel[index] || !d.position.allFinite()) continue;
      const bool repeated = std::any_of(
          distinct.begin(), distinct.end(),
          [&](const Eigen::Vector3d& p) { return (p - d.position).norm() < kSameLandmark; });
      if (!repeated) distinct.push_back(d.position);
    }
    if (seen >= options.min_landmarks_per_mirror &&
        static_cast<int>(distinct.size()) < options.min_landmarks_per_mirror) {
      return Error::InvalidInput(std::string(kMirrorKeys[index]) + ": " + std::to_string(seen) +
                                 " detections of only " + std::to_string(distinct.size()) +
                                 " distinct landmarks (1 mm apart); the model fit needs " +
                                 std::to_string(options.min_landmarks_per_mirror));
    }
    if (Status st = CheckCount(index, seen, options, "landmarks"); !st) return st.error();
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(TwoMirrorFit full,
                             Solve(fp, design_config, options, TwoMirrorFit{}, start));
  if (!options.select_scope) return full;
  // The narrower scopes on the detections the full fit kept, each without outlier rounds; the
  // lowest BIC (χ² + free parameters × ln of the residual count) wins. On a rig that
  // surrounds a misaligned camera the full model wins by hundreds; on a one-sided grid of a
  // camera close to its design the extra ten parameters fit the noise (≈ 10 of χ²) and cost
  // 10 ln(104) ≈ 46, and they would cost the 3-D accuracy (docs/calibration.md).
  const double residual_count = 2.0 * (full.points[0] + full.points[1]);
  const auto bic = [&](const TwoMirrorFit& f) {
    return f.chi2 + FreeParameterCount(f.scope) * std::log(residual_count);
  };
  TwoMirrorFit best = full;
  for (const FitScope scope : {FitScope::kIntrinsicsAndAxial, FitScope::kIntrinsics}) {
    FitProblem narrow;
    narrow.parameters = ToParameterVector(design_config);
    narrow.scope = scope;
    for (int index = 0; index < 2; ++index) {
      const optics::MirrorId id =
          index == 0 ? optics::MirrorId::kMirror1 : optics::MirrorId::kMirror2;
      for (const int k : fp.sources[index]) {
        AddLandmarkResidual(narrow, design_config, id, detections[k], options.detection_sigma_px);
      }
    }
    TwoMirrorFitOptions no_outliers = options;
    no_outliers.outlier_rounds = 0;
    Expected<TwoMirrorFit> f = Solve(narrow, design_config, no_outliers, TwoMirrorFit{}, start);
    if (!f) continue;  // a narrower model that cannot be fitted is no candidate
    f->rejected = full.rejected;
    if (bic(*f) < bic(best)) best = *f;
  }
  best.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return best;
}

namespace {

// Whether `estimate` images `point` in mirror `id` with `margin` (rad) of elevation either way
// about the mirror's focus to spare.
bool ImagesWithMargin(const optics::TwoMirrorCamera& c, optics::MirrorId id,
                      const Eigen::Vector3d& point, double margin) {
  const Eigen::Vector3d focus = c.focus(id), q = point - focus;
  const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(q);
  if (!(across.norm() > 0.0)) return false;
  for (const double turn : {0.0, -margin, margin}) {
    const Eigen::Vector3d moved =
        focus + Eigen::AngleAxisd(turn, across.normalized()).toRotationMatrix() * q;
    if (!c.ProjectExact(moved, id)) return false;
  }
  return true;
}

// A board pose from its 6 parameters (rotation vector, translation).
Eigen::Isometry3d PoseOf(const std::array<double, 6>& p) {
  const Eigen::Vector3d r(p[0], p[1], p[2]);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (r.norm() > 0.0) T.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p[3], p[4], p[5]);
  return T;
}

// The boards to fit and their poses, guessed from the design's rays (the first mirror that
// sees a board well enough); every sighting must hold the layout's corner count.
Status GuessBoardPoses(const std::vector<BoardSighting>& boards, const BoardLayout& layout,
                       const optics::TwoMirrorCamera& design,
                       const std::vector<Eigen::Vector3d>& corners,
                       std::vector<std::array<double, 6>>& poses,
                       std::vector<const BoardSighting*>& used, TwoMirrorFit& fit) {
  poses.reserve(boards.size());
  for (std::size_t index = 0; index < boards.size(); ++index) {
    const BoardSighting& board = boards[index];
    bool ok = false;
    for (int m = 0; m < 2; ++m) {
      if (static_cast<int>(board.pixel[m].size()) != layout.corner_count()) {
        return Error::InvalidInput("a sighting of frame " + std::to_string(board.frame) + " has " +
                                   std::to_string(board.pixel[m].size()) + " corners in " +
                                   kMirrorKeys[m] + ", the board " +
                                   std::to_string(layout.corner_count()));
      }
      if (ok) continue;  // the count of the other mirror is still checked
      const std::optional<Eigen::Isometry3d> pose = BoardPoseFromDesign(
          design, m == 0 ? optics::MirrorId::kMirror1 : optics::MirrorId::kMirror2, corners,
          board.pixel[m]);
      if (!pose) continue;
      const Eigen::AngleAxisd rotation(pose->linear());
      const Eigen::Vector3d r = rotation.angle() * rotation.axis();
      poses.push_back({r.x(), r.y(), r.z(), pose->translation().x(), pose->translation().y(),
                       pose->translation().z()});
      used.push_back(&board);
      fit.board_indices.push_back(static_cast<int>(index));
      ok = true;
    }
  }
  if (used.empty()) {
    return Error::InvalidInput("no checkerboard sighting has 4 corners in a mirror (" +
                               std::to_string(boards.size()) + " sightings)");
  }
  return Status::Ok();
}

// What the corner residuals of a board fit are made of.
struct BoardCorners {
  const std::vector<const BoardSighting*>& used;
  const BoardLayout& layout;
  const std::vector<Eigen::Vector3d>& corners;
  const optics::TwoMirrorCameraConfig& design_config;
  const TwoMirrorFitOptions& options;
};

// Adds the corners `estimate` images with `margin` to `problem`, its poses `stage_poses`
// (counting those left out per mirror).
Status AddBoardCorners(const BoardCorners& b, FitProblem& problem,
                       std::vector<std::array<double, 6>>& stage_poses,
                       const optics::TwoMirrorCamera& estimate, double margin,
                       std::array<int, 2>& left_out) {
  for (std::size_t k = 0; k < b.used.size(); ++k) {
    const Eigen::Isometry3d T = PoseOf(stage_poses[k]);
    for (int index = 0; index < 2; ++index) {
      const optics::MirrorId id =
          index == 0 ? optics::MirrorId::kMirror1 : optics::MirrorId::kMirror2;
      for (int i = 0; i < b.layout.corner_count(); ++i) {
        const std::optional<Eigen::Vector2d>& px = b.used[k]->pixel[index][i];
        if (!px || !px->allFinite()) continue;
        if (!ImagesWithMargin(estimate, id, T * b.corners[i], margin)) {
          ++left_out[index];
          continue;
        }
        auto* cost = new ceres::NumericDiffCostFunction<BoardCornerResidual, ceres::CENTRAL, 2,
                                                        kIntrinsicCount, kMirrorCount, 6>(
            new BoardCornerResidual(b.design_config, id, b.corners[i], *px,
                                    b.options.detection_sigma_px));
        problem.blocks[index].push_back(
            problem.problem.AddResidualBlock(cost, nullptr, problem.intrinsics(),
                                             problem.mirror_block(index), stage_poses[k].data()));
      }
    }
  }
  problem.nuisance_parameters = 6 * static_cast<int>(b.used.size());
  for (int index = 0; index < 2; ++index) {
    if (Status st = CheckCount(index, static_cast<int>(problem.blocks[index].size()), b.options,
                               "checkerboard corners");
        !st) {
      return st;
    }
  }
  return Status{};
}

}  // namespace

Expected<TwoMirrorFit> FitTwoMirrorModelToBoards(const std::vector<BoardSighting>& boards,
                                                 const BoardLayout& layout,
                                                 const optics::TwoMirrorCamera& camera,
                                                 const TwoMirrorFitOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  if (!layout.IsValid(&reason)) return Error::InvalidInput("board: " + reason);
  const optics::TwoMirrorCamera design = camera.Nominal();
  const optics::TwoMirrorCameraConfig design_config = DesignConfig(design);
  const std::vector<Eigen::Vector3d> corners = layout.InnerCorners();
  FitProblem fp;
  fp.parameters = ToParameterVector(design_config);
  TwoMirrorFit fit;
  // The poses, guessed from the design's rays; the blocks must not move once used.
  std::vector<std::array<double, 6>> poses;
  std::vector<const BoardSighting*> used;
  if (Status s = GuessBoardPoses(boards, layout, design, corners, poses, used, fit); !s) {
    return s.error();
  }
  // Two stages. A point imaged near a rim can cross it as the estimate moves (the design's
  // Mirror 2 image is ≈ 20 px from the built one's), and the solver stops at the first point
  // it cannot image. So the first fit takes the corners the first guess images with a wide
  // margin (kGuessMargin of elevation either way about the mirror's focus), the second starts
  // from the first and takes every corner the first's estimate images with a narrow one.
  constexpr double kGuessMargin = 0.06, kRefineMargin = 0.005;  // rad
  const BoardCorners board_corners{used, layout, corners, design_config, options};
  std::array<int, 2> guess_left_out{};
  if (Status st = AddBoardCorners(board_corners, fp, poses, design, kGuessMargin, guess_left_out);
      !st) {
    return st.error();
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(const TwoMirrorFit first,
                             Solve(fp, design_config, options, fit, start));
  OMNIGUIDE_ASSIGN_OR_RETURN(const optics::TwoMirrorCamera first_camera,
                             optics::TwoMirrorCamera::Create(first.config));
  FitProblem refine;
  refine.parameters = first.parameters;
  std::vector<std::array<double, 6>> refined_poses = poses;  // moved by the first solve
  std::array<int, 2> left_out{};
  if (Status st = AddBoardCorners(board_corners, refine, refined_poses, first_camera, kRefineMargin,
                                  left_out);
      !st) {
    return st.error();
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(TwoMirrorFit solved,
                             Solve(refine, design_config, options, fit, start));
  solved.iterations += first.iterations;
  for (int index = 0; index < 2; ++index) solved.rejected[index] += left_out[index];
  for (const std::array<double, 6>& p : refined_poses) solved.T_cam_board.push_back(PoseOf(p));
  return solved;
}

}  // namespace omniguide::calib
