#include "omniguide/calib/alignment_check.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "omniguide/core/pose.h"
#include "omniguide/core/units.h"

namespace omniguide::calib {
namespace {

using optics::MirrorId;

double Grey(const cv::Mat& image, double u, double v) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= image.cols || v0 + 1 >= image.rows) return std::nan("");
  const double fu = u - u0, fv = v - v0;
  const auto at = [&](int x, int y) {
    const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
    return (p[0] + p[1] + p[2]) / 3.0;
  };
  const double top = at(u0, v0) + fu * (at(u0 + 1, v0) - at(u0, v0));
  const double bottom = at(u0, v0 + 1) + fu * (at(u0 + 1, v0 + 1) - at(u0, v0 + 1));
  return top + fv * (bottom - top);
}

// Kåsa's algebraic circle fit, then two rounds dropping points beyond 3× the median residual.
std::optional<ImageCircle> FitCircle(std::vector<Eigen::Vector2d> points) {
  ImageCircle circle;
  for (int round = 0; round < 3; ++round) {
    if (points.size() < 8) return std::nullopt;
    Eigen::MatrixXd a(points.size(), 3);
    Eigen::VectorXd b(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      a.row(i) << points[i].x(), points[i].y(), 1.0;
      b(i) = -points[i].squaredNorm();
    }
    const Eigen::Vector3d x = a.colPivHouseholderQr().solve(b);
    circle.centre = -0.5 * x.head<2>();
    circle.radius = std::sqrt(std::max(0.0, circle.centre.squaredNorm() - x(2)));
    std::vector<double> residuals;
    for (const Eigen::Vector2d& p : points) {
      residuals.push_back(std::abs((p - circle.centre).norm() - circle.radius));
    }
    std::vector<double> sorted = residuals;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit = std::max(3.0 * sorted[sorted.size() / 2], 0.05);
    double sum = 0.0;
    for (const double r : residuals) sum += r * r;
    circle.rms_px = std::sqrt(sum / residuals.size());
    circle.points = static_cast<int>(points.size());
    if (round == 2) break;
    std::vector<Eigen::Vector2d> kept;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (residuals[i] <= limit) kept.push_back(points[i]);
    }
    if (kept.size() == points.size()) break;
    points = std::move(kept);
  }
  circle.centre_sigma_px = circle.rms_px / std::sqrt(0.5 * circle.points);
  return circle;
}

// Along radial lines about `centre`, the strongest intensity step within ±search of `radius`.
std::optional<ImageCircle> FindCircle(const cv::Mat& image, const Eigen::Vector2d& centre,
                                      double radius, double search,
                                      const AlignmentCheckOptions& options) {
  constexpr double kStep = 0.25;  // px along a line
  search = std::min(search, 0.9 * radius);
  std::vector<Eigen::Vector2d> edges;
  for (int k = 0; k < options.azimuths; ++k) {
    const double azimuth = 2.0 * kPi * k / options.azimuths;
    const Eigen::Vector2d direction(std::sin(azimuth), std::cos(azimuth));
    std::vector<double> values;
    for (double r = radius - search; r <= radius + search; r += kStep) {
      const Eigen::Vector2d p = centre + r * direction;
      values.push_back(Grey(image, p.x(), p.y()));
    }
    int best = -1;
    double best_step = 0.0;
    for (std::size_t i = 2; i + 2 < values.size(); ++i) {
      const double step = std::abs(values[i + 2] - values[i - 2]);
      if (std::isfinite(step) && step > best_step) best_step = step, best = static_cast<int>(i);
    }
    if (best < 0 || best_step < 8.0) continue;  // no edge worth the name on this line
    // Sub-sample peak of the step by a parabola through its neighbours.
    const auto step_at = [&](int i) { return std::abs(values[i + 2] - values[i - 2]); };
    double offset = 0.0;
    if (best > 2 && best + 3 < static_cast<int>(values.size())) {
      const double l = step_at(best - 1), c = step_at(best), r = step_at(best + 1);
      const double denominator = l - 2.0 * c + r;
      if (std::abs(denominator) > 1e-12)
        offset = std::clamp(0.5 * (l - r) / denominator, -0.5, 0.5);
    }
    edges.push_back(centre + (radius - search + (best + offset) * kStep) * direction);
  }
  return FitCircle(edges);
}

// The design's image radius of the camera body's disc at Mirror 2's centre: the largest radius
// whose back-projected ray runs into the body.
double LensDiscRadius(const optics::TwoMirrorCamera& design) {
  double lo = 0.0, hi = design.rim_image_radius_px(MirrorId::kMirror2);
  const auto sees_body = [&](double r) {
    const std::optional<optics::MirrorRay> ray =
        design.BackProject(design.principal_point() + Eigen::Vector2d(0.0, r), MirrorId::kMirror2);
    return ray && design.SegmentHitsCameraBody(ray->reflection_point,
                                               ray->reflection_point + 50.0 * ray->direction);
  };
  if (!sees_body(1.0)) return 0.0;
  for (int i = 0; i < 50; ++i) {
    const double mid = 0.5 * (lo + hi);
    (sees_body(mid) ? lo : hi) = mid;
  }
  return lo;
}

// Where a camera images the lens's own reflection in Mirror 2 (the centre of the camera body's
// disc): the pixel whose ray is reflected straight back through the lens centre, by Newton
// from the principal point.
Eigen::Vector2d LensReflectionPixel(const optics::TwoMirrorCamera& camera) {
  Eigen::Vector2d q = camera.principal_point();
  const Eigen::Vector3d lens = camera.lens_centre();
  const auto residual = [&](const Eigen::Vector2d& pixel) -> Eigen::Vector2d {
    const std::optional<optics::MirrorRay> ray = camera.BackProject(pixel, MirrorId::kMirror2);
    if (!ray) return Eigen::Vector2d::Constant(std::nan(""));
    const Eigen::Vector3d w = lens - ray->reflection_point;
    return (w - w.dot(ray->direction) * ray->direction).head<2>();  // miss distance (m)
  };
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d r = residual(q);
    Eigen::Matrix2d j;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d d = Eigen::Vector2d::Zero();
      d(k) = 1e-3;
      j.col(k) = (residual(q + d) - residual(q - d)) / 2e-3;
    }
    const Eigen::Vector2d update = j.partialPivLu().solve(-r);
    if (!update.allFinite()) break;
    q += update;
    if (update.norm() < 1e-9) break;
  }
  return q;
}

// The image circle of mirror k's rim for a camera (its rim points through the pinhole).
Eigen::Vector2d RimCentre(const optics::TwoMirrorCamera& camera, MirrorId id) {
  const optics::HyperbolicMirror& m = camera.mirror(id);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  constexpr int kPoints = 72;
  for (int k = 0; k < kPoints; ++k) {
    const double phi = 2.0 * kPi * k / kPoints;
    const Eigen::Vector3d rim =
        camera.T_cam_mirror(id) *
        Eigen::Vector3d(m.rim_radius() * std::cos(phi), m.rim_radius() * std::sin(phi), m.rim_z());
    sum += camera.principal_point() +
           camera.focal_length_px() * rim.head<2>() / (rim.z() - camera.lens_centre().z());
  }
  return sum / kPoints;
}

struct InvarianceFit {
  std::vector<RadialResidual> residuals;
  double rms = 0.0, amplitude = 0.0, amplitude_sigma = 0.0;
};

std::optional<InvarianceFit> FitInvariance(
    const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& pairs,
    const Eigen::Vector2d& centre) {
  InvarianceFit fit;
  for (const auto& [q1, q2] : pairs) {
    const Eigen::Vector2d a = q1 - centre, b = q2 - centre;
    fit.residuals.push_back(
        {std::atan2(a.x(), a.y()), std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b))});
  }
  const int n = static_cast<int>(fit.residuals.size());
  if (n < 8) return std::nullopt;
  Eigen::MatrixXd design(n, 3);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    design.row(i) << 1.0, std::cos(fit.residuals[i].azimuth), std::sin(fit.residuals[i].azimuth);
    y(i) = fit.residuals[i].residual;
  }
  const Eigen::Vector3d x = design.colPivHouseholderQr().solve(y);
  const Eigen::VectorXd e = y - design * x;
  fit.rms = std::sqrt(y.squaredNorm() / n);
  fit.amplitude = x.tail<2>().norm();
  const double variance = e.squaredNorm() / std::max(1, n - 3);
  const Eigen::Matrix3d covariance = variance * (design.transpose() * design).inverse();
  const Eigen::Vector2d u = fit.amplitude > 0.0 ? Eigen::Vector2d(x.tail<2>() / fit.amplitude)
                                                : Eigen::Vector2d(1.0, 0.0);
  fit.amplitude_sigma = std::sqrt(std::max(0.0, u.dot(covariance.bottomRightCorner<2, 2>() * u)));
  return fit;
}

// Pairs of a camera's exact pixels of landmarks both mirrors see.
std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> ExactPairs(
    const optics::TwoMirrorCamera& camera, const std::vector<LandmarkDetection>& detections) {
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> pairs;
  for (const LandmarkDetection& d : detections) {
    const std::optional<Eigen::Vector2d> q1 = camera.Project(d.position, MirrorId::kMirror1);
    const std::optional<Eigen::Vector2d> q2 = camera.Project(d.position, MirrorId::kMirror2);
    if (q1 && q2) pairs.emplace_back(*q1, *q2);
  }
  return pairs;
}

optics::TwoMirrorCamera Perturbed(const optics::TwoMirrorCamera& design, MirrorId id,
                                  double lateral, double tilt) {
  optics::TwoMirrorCameraConfig config = design.config();
  optics::MirrorAlignment& a =
      id == MirrorId::kMirror1 ? config.as_built.mirror1 : config.as_built.mirror2;
  a.lateral_offset = {lateral, 0.0};
  a.tilt = tilt;
  return *optics::TwoMirrorCamera::Create(config);
}

}  // namespace

bool AlignmentCheckOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (azimuths < 16 || azimuths > 10000) return fail("alignment azimuths must be in [16, 10000]");
  if (!(search_share > 0.0) || search_share > 0.3)
    return fail("alignment search share in (0, 0.3]");
  if (!(flag_sigmas > 0.0)) return fail("alignment flag sigmas must be > 0");
  return true;
}

Expected<AlignmentReport> CheckAlignment(const cv::Mat& image,
                                         const optics::TwoMirrorCamera& camera,
                                         const std::vector<LandmarkDetection>& detections,
                                         const AlignmentCheckOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  const optics::TwoMirrorCamera design = camera.Nominal();
  if (image.empty() || image.type() != CV_8UC3 || image.cols != design.config().width ||
      image.rows != design.config().height) {
    return Error::InvalidInput("the alignment check needs an 8-bit BGR frame of " +
                               std::to_string(design.config().width) + "x" +
                               std::to_string(design.config().height) + " px");
  }
  AlignmentReport report;
  const auto find = [&](const Eigen::Vector2d& centre, double radius, double search,
                        const char* what) -> Expected<ImageCircle> {
    const std::optional<ImageCircle> circle = FindCircle(image, centre, radius, search, options);
    if (!circle) {
      return Error::InvalidInput(std::string("alignment check: too few edge points on ") + what);
    }
    return *circle;
  };
  // Each rim is searched within a share of its radius about the design's circle (for Mirror 2
  // that is ≈ 1 mm of lateral offset: beyond it the scene's own edges compete); the lens's
  // small disc then about the Mirror 2 rim it sits in.
  const auto rim_search = [&](MirrorId id) {
    return options.search_share * design.rim_image_radius_px(id);
  };
  OMNIGUIDE_ASSIGN_OR_RETURN(
      report.rim1, find(design.principal_point(), design.rim_image_radius_px(MirrorId::kMirror1),
                        rim_search(MirrorId::kMirror1), "Mirror 1's rim"));
  OMNIGUIDE_ASSIGN_OR_RETURN(
      report.rim2, find(design.principal_point(), design.rim_image_radius_px(MirrorId::kMirror2),
                        rim_search(MirrorId::kMirror2), "Mirror 2's rim"));
  const double lens_radius = LensDiscRadius(design);
  if (!(lens_radius > 2.0)) {
    return Error::InvalidInput("alignment check: the camera body shows no disc in Mirror 2");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(
      report.lens, find(report.rim2.centre, lens_radius,
                        2.0 * options.search_share * lens_radius + 3.0, "the lens's reflection"));
  report.lens_to_rim1_px = report.rim1.centre - report.lens.centre;
  report.lens_to_rim2_px = report.rim2.centre - report.lens.centre;
  // px per mm of each mirror's lateral shift, from the design model.
  constexpr double kMillimetre = 1e-3;
  for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
    const optics::TwoMirrorCamera shifted = Perturbed(design, id, kMillimetre, 0.0);
    const Eigen::Vector2d moved = (RimCentre(shifted, id) - LensReflectionPixel(shifted)) -
                                  (RimCentre(design, id) - LensReflectionPixel(design));
    const double px_per_mm = moved.norm();
    const Eigen::Vector2d offset =
        id == MirrorId::kMirror1 ? report.lens_to_rim1_px : report.lens_to_rim2_px;
    const ImageCircle& rim = id == MirrorId::kMirror1 ? report.rim1 : report.rim2;
    const double sigma = std::hypot(rim.centre_sigma_px, report.lens.centre_sigma_px);
    const double mm = px_per_mm > 0.0 ? offset.norm() / px_per_mm : 0.0;
    const bool flagged = offset.norm() > options.flag_sigmas * sigma;
    if (id == MirrorId::kMirror1) {
      report.rim1_offset_mm = mm;
      report.rim1_flagged = flagged;
    } else {
      report.rim2_offset_mm = mm;
      report.rim2_flagged = flagged;
    }
  }
  // Purpose 2: the landmarks both mirrors saw, about the lens's reflection.
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> pairs;
  for (const LandmarkDetection& d : detections) {
    if (d.pixel[0] && d.pixel[1]) pairs.emplace_back(*d.pixel[0], *d.pixel[1]);
  }
  const std::optional<InvarianceFit> fit = FitInvariance(pairs, report.lens.centre);
  if (!fit) {
    return Error::InvalidInput("alignment check: fewer than 8 landmarks seen by both mirrors");
  }
  report.residuals = fit->residuals;
  report.residual_rms = fit->rms;
  report.once_per_turn_amplitude = fit->amplitude;
  report.amplitude_sigma = fit->amplitude_sigma;
  report.invariance_flagged = fit->amplitude > options.flag_sigmas * fit->amplitude_sigma;
  // What 1° of tilt, or 1 mm of shift, of Mirror 2 makes of the same landmarks.
  const auto amplitude_of = [&](const optics::TwoMirrorCamera& c) {
    const std::optional<InvarianceFit> f =
        FitInvariance(ExactPairs(c, detections), LensReflectionPixel(c));
    return f ? f->amplitude : 0.0;
  };
  const double per_degree = amplitude_of(Perturbed(design, MirrorId::kMirror2, 0.0, DegToRad(1.0)));
  const double per_mm = amplitude_of(Perturbed(design, MirrorId::kMirror2, kMillimetre, 0.0));
  report.implied_tilt_deg = per_degree > 0.0 ? fit->amplitude / per_degree : 0.0;
  report.implied_lateral_mm = per_mm > 0.0 ? fit->amplitude / per_mm : 0.0;
  return report;
}

}  // namespace omniguide::calib
