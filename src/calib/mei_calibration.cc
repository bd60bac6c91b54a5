#include "omniguide/calib/mei_calibration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "omniguide/calib/board_pose.h"

namespace omniguide::calib {
namespace {

// Three views are the fewest that fix all ten intrinsics with some redundancy (Zhang's method
// needs three for a pinhole's five).
constexpr std::size_t kMinViews = 3;

// x_out = T · x for a pose stored as angle-axis then translation.
template <typename T>
void Transform(const T* pose, const T* x, T* x_out) {
  ceres::AngleAxisRotatePoint(pose, x, x_out);
  for (int k = 0; k < 3; ++k) x_out[k] += pose[3 + k];
}

// The pixel error of a camera-frame point against its detection.
template <typename T>
bool Reprojection(const T* intrinsics, const T* x, const Eigen::Vector2d& observed, T* residual) {
  T pixel[2];
  if (!ProjectMeiGeneric(intrinsics, x, pixel)) return false;
  residual[0] = pixel[0] - T(observed.x());
  residual[1] = pixel[1] - T(observed.y());
  return true;
}

// One corner's reprojection error (px) for the intrinsics and its view's pose (angle-axis,
// translation: T_camera_board).
struct CornerResidual {
  Eigen::Vector3d board;
  Eigen::Vector2d observed;
  template <typename T>
  bool operator()(const T* intrinsics, const T* pose, T* residual) const {
    const T p[3] = {T(board.x()), T(board.y()), T(board.z())};
    T x[3];
    Transform(pose, p, x);
    return Reprojection(intrinsics, x, observed, residual);
  }
};

// The same corner seen by the second camera: T_camera2_board = T_camera2_camera1 ·
// T_camera1_board.
struct SecondCameraResidual {
  Eigen::Vector3d board;
  Eigen::Vector2d observed;
  template <typename T>
  bool operator()(const T* intrinsics, const T* relative, const T* pose, T* residual) const {
    const T p[3] = {T(board.x()), T(board.y()), T(board.z())};
    T x1[3], x2[3];
    Transform(pose, p, x1);
    Transform(relative, x1, x2);
    return Reprojection(intrinsics, x2, observed, residual);
  }
};

std::array<double, 6> ToPoseArray(const Eigen::Isometry3d& T) {
  const Eigen::AngleAxisd r(T.linear());
  const Eigen::Vector3d aa = r.angle() * r.axis(), t = T.translation();
  return {aa.x(), aa.y(), aa.z(), t.x(), t.y(), t.z()};
}

Eigen::Isometry3d FromPoseArray(const std::array<double, 6>& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d aa(p[0], p[1], p[2]);
  if (aa.norm() > 0.0) T.linear() = Eigen::AngleAxisd(aa.norm(), aa.normalized()).matrix();
  T.translation() = Eigen::Vector3d(p[3], p[4], p[5]);
  return T;
}

ceres::Solver::Options SolverOptions(const MeiCalibrationOptions& options) {
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_SCHUR;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = 1e-14;
  solver.parameter_tolerance = 1e-14;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  return solver;
}

// RMS reprojection (px) of one view under a camera and pose; infinite if a corner is not imaged.
double ViewRms(const MeiIntrinsics& camera, const Eigen::Isometry3d& T,
               const std::vector<Eigen::Vector3d>& board,
               const std::vector<Eigen::Vector2d>& image) {
  double sum = 0.0;
  for (std::size_t i = 0; i < board.size(); ++i) {
    const std::optional<Eigen::Vector2d> px = ProjectMei(camera, T, board[i]);
    if (!px) return std::numeric_limits<double>::infinity();
    sum += (*px - image[i]).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(board.size()));
}

// A view's pose under a camera: its corners' rays, then the board's pose from them; nothing if
// a corner has no ray or the rays fix no pose.
std::optional<Eigen::Isometry3d> PlaceView(const MeiIntrinsics& camera,
                                           const std::vector<Eigen::Vector3d>& board,
                                           const std::vector<Eigen::Vector2d>& image) {
  std::vector<Eigen::Vector3d> rays;
  for (const Eigen::Vector2d& px : image) {
    const std::optional<Eigen::Vector3d> ray = UnprojectMei(camera, px);
    if (!ray) return std::nullopt;
    rays.push_back(*ray);
  }
  return BoardPoseFromRays(board, rays);
}

struct FirstGuess {
  MeiIntrinsics camera;
  std::vector<std::optional<Eigen::Isometry3d>> poses;  // per view
  std::vector<double> rms;                              // per view
};

FirstGuess Guess(const CheckerboardViews& views, double focal) {
  FirstGuess g;
  g.camera.xi = 1.0;
  g.camera.fx = g.camera.fy = focal;
  g.camera.cx = 0.5 * (views.image_size.width - 1);
  g.camera.cy = 0.5 * (views.image_size.height - 1);
  for (std::size_t v = 0; v < views.image_points.size(); ++v) {
    const std::optional<Eigen::Isometry3d> pose =
        PlaceView(g.camera, views.object_points[v], views.image_points[v]);
    g.poses.push_back(pose);
    g.rms.push_back(pose ? ViewRms(g.camera, *pose, views.object_points[v], views.image_points[v])
                         : std::numeric_limits<double>::infinity());
  }
  return g;
}

}  // namespace

bool MeiCalibrationOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(focal_min_fraction > 0.0 && focal_max_fraction > focal_min_fraction &&
        focal_candidates >= 2)) {
    return fail("mei calibration: focal search needs 0 < min < max and at least 2 candidates");
  }
  if (!(max_initial_rms_px > 0.0 && max_iterations >= 1 && function_tolerance > 0.0)) {
    return fail("mei calibration: initial RMS limit, iterations and tolerance must be > 0");
  }
  return true;
}

namespace {

// The first guess: the focal length whose parabolic camera gives the views the best poses
// (the median view RMS, so a few hopeless views do not decide). `best_score`: that median.
std::optional<FirstGuess> BestGuess(const CheckerboardViews& views,
                                    const MeiCalibrationOptions& options, double& best_score) {
  std::optional<FirstGuess> best;
  const double width = views.image_size.width;
  for (int k = 0; k < options.focal_candidates; ++k) {
    const double f = width * options.focal_min_fraction *
                     std::pow(options.focal_max_fraction / options.focal_min_fraction,
                              static_cast<double>(k) / (options.focal_candidates - 1));
    FirstGuess g = Guess(views, f);
    std::vector<double> sorted = g.rms;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double score = sorted[sorted.size() / 2];
    if (score < best_score) {
      best_score = score;
      best = std::move(g);
    }
  }
  return best;
}

// The used views and their poses, reported in input order.
void InInputOrder(const std::vector<std::array<double, 6>>& poses, MeiCalibrationSummary& summary) {
  std::vector<std::size_t> order(summary.used_views.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return summary.used_views[a] < summary.used_views[b];
  });
  std::vector<int> used_in_order;
  for (const std::size_t k : order) {
    summary.T_camera_board.push_back(FromPoseArray(poses[k]));
    used_in_order.push_back(summary.used_views[k]);
  }
  summary.used_views = used_in_order;
}

// The intrinsics' covariance (unit-variance residuals), scaled by the residuals' variance.
void IntrinsicsSigma(ceres::Problem& problem, double* intrinsics, std::size_t corners,
                     std::size_t views, double final_cost, MeiCalibrationSummary& summary) {
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(covariance_options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{intrinsics, intrinsics}};
  summary.sigma.fill(std::numeric_limits<double>::quiet_NaN());
  if (!covariance.Compute(blocks, &problem)) return;
  double c[kMeiParameterCount * kMeiParameterCount];
  covariance.GetCovarianceBlock(intrinsics, intrinsics, c);
  const double dof = 2.0 * corners - static_cast<double>(kMeiParameterCount) - 6.0 * views;
  const double variance = dof > 0.0 ? 2.0 * final_cost / dof : 0.0;
  for (int k = 0; k < kMeiParameterCount; ++k) {
    summary.sigma[k] = std::sqrt(std::max(0.0, c[k * kMeiParameterCount + k]) * variance);
  }
}

}  // namespace

Expected<MeiCalibrationSummary> CalibrateMei(const CheckerboardViews& views,
                                             const MeiCalibrationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  if (views.object_points.size() < kMinViews ||
      views.object_points.size() != views.image_points.size()) {
    return Error::InvalidInput(fmt::format("mei calibration: {} views, at least {} needed",
                                           views.object_points.size(), kMinViews));
  }

  double best_score = std::numeric_limits<double>::infinity();
  const std::optional<FirstGuess> best = BestGuess(views, options, best_score);
  MeiCalibrationSummary summary;
  // Ceres holds pointers into `poses`, which grows before the second solve: room for every
  // view up front, so the blocks never move.
  std::vector<std::array<double, 6>> poses;
  poses.reserve(views.object_points.size());
  const auto add_view = [&](int v, const Eigen::Isometry3d& T) {
    summary.used_views.push_back(v);
    poses.push_back(ToPoseArray(T));
  };
  for (std::size_t v = 0; best && v < best->poses.size(); ++v) {
    if (best->poses[v] && best->rms[v] <= options.max_initial_rms_px) {
      add_view(static_cast<int>(v), *best->poses[v]);
    }
  }
  if (summary.used_views.size() < kMinViews) {
    return Error::InvalidInput(fmt::format(
        "mei calibration: only {} of {} views could be given a first pose (best guess RMS "
        "{:.1f} px); at least {} needed",
        summary.used_views.size(), views.object_points.size(), best_score, kMinViews));
  }
  double initial_sum = 0.0;
  std::size_t initial_corners = 0;
  for (const int v : summary.used_views) {
    initial_sum += best->rms[v] * best->rms[v] * views.object_points[v].size();
    initial_corners += views.object_points[v].size();
  }
  summary.initial_rms_px = std::sqrt(initial_sum / initial_corners);

  // Refine everything together: the intrinsics and every used view's pose.
  double intrinsics[kMeiParameterCount];
  ToArray(best->camera, intrinsics);
  ceres::Problem problem;
  std::size_t corners = 0;
  const auto add_residuals = [&](std::size_t u) {
    const int v = summary.used_views[u];
    for (std::size_t i = 0; i < views.object_points[v].size(); ++i) {
      auto* cost = new ceres::AutoDiffCostFunction<CornerResidual, 2, kMeiParameterCount, 6>(
          new CornerResidual{views.object_points[v][i], views.image_points[v][i]});
      problem.AddResidualBlock(cost, nullptr, intrinsics, poses[u].data());
      ++corners;
    }
  };
  for (std::size_t u = 0; u < summary.used_views.size(); ++u) add_residuals(u);
  problem.SetParameterLowerBound(intrinsics, kXi, 0.0);
  const ceres::Solver::Options solver = SolverOptions(options);
  ceres::Solver::Summary result;
  ceres::Solve(solver, &problem, &result);
  summary.iterations = static_cast<int>(result.iterations.size());
  // Views the parabolic guess could not place (wide views, where distortion and ξ matter
  // most) get a second chance under the refined camera, then everything is refined again.
  const std::size_t first_pass = summary.used_views.size();
  const MeiIntrinsics refined = FromArray(intrinsics);
  for (std::size_t v = 0; v < views.object_points.size(); ++v) {
    if (std::find(summary.used_views.begin(), summary.used_views.end(), static_cast<int>(v)) !=
        summary.used_views.end()) {
      continue;
    }
    const std::optional<Eigen::Isometry3d> T =
        PlaceView(refined, views.object_points[v], views.image_points[v]);
    if (!T || !(ViewRms(refined, *T, views.object_points[v], views.image_points[v]) <=
                options.max_initial_rms_px)) {
      continue;
    }
    add_view(static_cast<int>(v), *T);
    add_residuals(summary.used_views.size() - 1);
  }
  if (summary.used_views.size() > first_pass) {
    ceres::Solve(solver, &problem, &result);
    summary.iterations += static_cast<int>(result.iterations.size());
  }
  summary.intrinsics = FromArray(intrinsics);
  summary.rms_px = std::sqrt(2.0 * result.final_cost / corners);
  summary.converged = result.termination_type == ceres::CONVERGENCE;
  InInputOrder(poses, summary);
  IntrinsicsSigma(problem, intrinsics, corners, poses.size(), result.final_cost, summary);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

Expected<MeiStereoCalibrationSummary> CalibrateMeiStereo(const StereoCheckerboardViews& views,
                                                         const MeiCalibrationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  CheckerboardViews one{views.image_size1, views.object_points, views.image_points1};
  CheckerboardViews two{views.image_size2, views.object_points, views.image_points2};
  OMNIGUIDE_ASSIGN_OR_RETURN(const MeiCalibrationSummary first, CalibrateMei(one, options));
  OMNIGUIDE_ASSIGN_OR_RETURN(const MeiCalibrationSummary second, CalibrateMei(two, options));
  // The views both placed, and the relative pose each of them implies.
  MeiStereoCalibrationSummary summary;
  std::vector<std::array<double, 6>> poses;
  std::vector<Eigen::Isometry3d> relatives;
  for (std::size_t a = 0; a < first.used_views.size(); ++a) {
    const auto it =
        std::find(second.used_views.begin(), second.used_views.end(), first.used_views[a]);
    if (it == second.used_views.end()) continue;
    const Eigen::Isometry3d& T1 = first.T_camera_board[a];
    const Eigen::Isometry3d& T2 = second.T_camera_board[it - second.used_views.begin()];
    summary.used_views.push_back(first.used_views[a]);
    poses.push_back(ToPoseArray(T1));
    relatives.push_back(T2 * T1.inverse());
  }
  if (summary.used_views.size() < kMinViews) {
    return Error::InvalidInput(fmt::format(
        "mei stereo calibration: only {} views placed by both cameras; at least {} needed",
        summary.used_views.size(), kMinViews));
  }
  // Their mean: quaternions on one hemisphere averaged (close rotations), translations averaged.
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  const Eigen::Quaterniond q0(relatives.front().linear());
  for (const Eigen::Isometry3d& T : relatives) {
    Eigen::Quaterniond q(T.linear());
    if (q.dot(q0) < 0.0) q.coeffs() = -q.coeffs();
    q_sum += q.coeffs();
    t_sum += T.translation();
  }
  Eigen::Isometry3d relative = Eigen::Isometry3d::Identity();
  relative.linear() = Eigen::Quaterniond(q_sum.normalized()).toRotationMatrix();
  relative.translation() = t_sum / static_cast<double>(relatives.size());
  std::array<double, 6> relative_pose = ToPoseArray(relative);

  double intrinsics1[kMeiParameterCount], intrinsics2[kMeiParameterCount];
  ToArray(first.intrinsics, intrinsics1);
  ToArray(second.intrinsics, intrinsics2);
  ceres::Problem problem;
  std::size_t corners = 0;  // per camera: both see every corner of a used view
  std::vector<ceres::ResidualBlockId> blocks1, blocks2;
  for (std::size_t u = 0; u < summary.used_views.size(); ++u) {
    const int v = summary.used_views[u];
    for (std::size_t i = 0; i < views.object_points[v].size(); ++i) {
      blocks1.push_back(problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<CornerResidual, 2, kMeiParameterCount, 6>(
              new CornerResidual{views.object_points[v][i], views.image_points1[v][i]}),
          nullptr, intrinsics1, poses[u].data()));
      blocks2.push_back(problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<SecondCameraResidual, 2, kMeiParameterCount, 6, 6>(
              new SecondCameraResidual{views.object_points[v][i], views.image_points2[v][i]}),
          nullptr, intrinsics2, relative_pose.data(), poses[u].data()));
      ++corners;
    }
  }
  problem.SetParameterLowerBound(intrinsics1, kXi, 0.0);
  problem.SetParameterLowerBound(intrinsics2, kXi, 0.0);
  ceres::Solver::Summary result;
  ceres::Solve(SolverOptions(options), &problem, &result);

  summary.camera1 = FromArray(intrinsics1);
  summary.camera2 = FromArray(intrinsics2);
  summary.T_camera2_camera1 = FromPoseArray(relative_pose);
  for (const auto& p : poses) summary.T_camera1_board.push_back(FromPoseArray(p));
  const auto cost_of = [&](const std::vector<ceres::ResidualBlockId>& blocks) {
    ceres::Problem::EvaluateOptions evaluate;
    evaluate.residual_blocks = blocks;
    double cost = 0.0;
    problem.Evaluate(evaluate, &cost, nullptr, nullptr, nullptr);
    return cost;
  };
  summary.rms1_px = std::sqrt(2.0 * cost_of(blocks1) / corners);
  summary.rms2_px = std::sqrt(2.0 * cost_of(blocks2) / corners);
  summary.rms_px = std::sqrt(2.0 * result.final_cost / (2.0 * corners));
  summary.iterations = static_cast<int>(result.iterations.size());
  summary.converged = result.termination_type == ceres::CONVERGENCE;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace omniguide::calib
