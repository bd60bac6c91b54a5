#include "omniguide/calib/board_pose.h"

#include <Eigen/SVD>
#include <cmath>

namespace omniguide::calib {
namespace {

// Points on one line (or fewer than 4 points) fix no plane: the second singular value of the
// centred points' scatter must be at least this fraction of the first.
constexpr double kMinSpread = 1e-6;
// The DLT's second-smallest singular value against its largest below this: no unique pose.
constexpr double kMinNullGap = 1e-9;

Eigen::Matrix3d Cross(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace

std::optional<Eigen::Isometry3d> BoardPoseFromRays(const std::vector<Eigen::Vector3d>& board,
                                                   const std::vector<Eigen::Vector3d>& rays) {
  const std::size_t n = board.size();
  if (n < 4 || rays.size() != n) return std::nullopt;
  // Condition the board coordinates: centred on their mean, unit RMS distance (Hartley).
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector3d& p : board) {
    if (!p.allFinite()) return std::nullopt;
    mean += p.head<2>();
  }
  mean /= static_cast<double>(n);
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector3d& p : board) {
    const Eigen::Vector2d q = p.head<2>() - mean;
    scatter += q * q.transpose();
  }
  const Eigen::Vector2d spread = Eigen::JacobiSVD<Eigen::Matrix2d>(scatter).singularValues();
  if (!(spread(0) > 0.0) || spread(1) < kMinSpread * spread(0)) return std::nullopt;
  const double scale = std::sqrt(2.0 * n / scatter.trace());  // RMS distance √2
  // N maps board (X, Y, 1) to conditioned coordinates.
  Eigen::Matrix3d N = Eigen::Matrix3d::Identity();
  N(0, 0) = N(1, 1) = scale;
  N(0, 2) = -scale * mean.x();
  N(1, 2) = -scale * mean.y();

  // d × (H' q) = 0 for each point, H' = H N⁻¹: three rows (rank 2) in the 9 entries of H'.
  Eigen::MatrixXd A(3 * n, 9);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& d = rays[i];
    if (!d.allFinite() || !(d.norm() > 0.0)) return std::nullopt;
    const Eigen::Vector3d q = N * Eigen::Vector3d(board[i].x(), board[i].y(), 1.0);
    const Eigen::Matrix3d D = Cross(d.normalized());
    // (D H' q)_r = Σ_jk D(r, j) H'(j, k) q(k), H' stored row-major as h(3j + k).
    for (int r = 0; r < 3; ++r) {
      for (int j = 0; j < 3; ++j) {
        for (int k = 0; k < 3; ++k) A(3 * i + r, 3 * j + k) = D(r, j) * q(k);
      }
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  // One solution up to scale: a second null direction means the rays do not fix the pose.
  const Eigen::VectorXd& singular = svd.singularValues();
  if (!(singular(7) > kMinNullGap * singular(0))) return std::nullopt;
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d H;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  H = H * N;  // back to board coordinates
  // H = λ [r1 r2 t]: the scale from the two rotation columns, the sign so that the points lie
  // ahead along their rays.
  const double lambda = 0.5 * (H.col(0).norm() + H.col(1).norm());
  if (!(lambda > 0.0)) return std::nullopt;
  H /= lambda;
  double ahead = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    ahead += rays[i].normalized().dot(H * Eigen::Vector3d(board[i].x(), board[i].y(), 1.0));
  }
  if (ahead < 0.0) H = -H;
  Eigen::Matrix3d R;
  R.col(0) = H.col(0);
  R.col(1) = H.col(1);
  R.col(2) = H.col(0).cross(H.col(1));
  // The nearest rotation (noise leaves the columns slightly off orthonormal).
  const Eigen::JacobiSVD<Eigen::Matrix3d> polar(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d rotation = polar.matrixU() * polar.matrixV().transpose();
  if (rotation.determinant() < 0.0) {
    Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
    flip(2, 2) = -1.0;
    rotation = polar.matrixU() * flip * polar.matrixV().transpose();
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation;
  T.translation() = H.col(2);
  if (!T.matrix().allFinite()) return std::nullopt;
  return T;
}

}  // namespace omniguide::calib
