#include "omniguide/calib/pano_mapping.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "omniguide/core/pose.h"
#include "omniguide/fit/root.h"

namespace omniguide::calib {
namespace {

constexpr optics::MirrorId kMirrors[] = {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2};

struct Sample {
  double elevation = 0.0, azimuth = 0.0;  // rad, from the design's focus
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

// The radial and tangential residuals (px) of one centre, with f_r solved linearly for it.
struct CentreFit {
  fit::PolynomialFitSummary radial;
  Eigen::VectorXd residuals;  // [radial…, tangential…]
};

Expected<CentreFit> FitForCentre(const std::vector<Sample>& samples, const Eigen::Vector2d& centre,
                                 int degree) {
  std::vector<double> alpha, radius;
  for (const Sample& s : samples) {
    alpha.push_back(s.elevation);
    radius.push_back((s.pixel - centre).norm());
  }
  fit::PolynomialFitOptions options;
  options.degree = degree;
  Expected<fit::PolynomialFitSummary> radial = fit::FitPolynomial(alpha, radius, options);
  if (!radial) return radial.error();
  CentreFit result{*radial, Eigen::VectorXd(2 * samples.size())};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Eigen::Vector2d d = samples[i].pixel - centre;
    result.residuals(i) = radial->residuals[i];
    result.residuals(samples.size() + i) =
        radius[i] * WrapAngle(std::atan2(d.x(), d.y()) - samples[i].azimuth);
  }
  return result;
}

double Rms(const Eigen::VectorXd& v, int begin, int count) {
  return count > 0 ? std::sqrt(v.segment(begin, count).squaredNorm() / count) : 0.0;
}

Expected<MirrorPanoMapping> FitMirror(const std::vector<Sample>& samples, int index,
                                      const Eigen::Vector2d& first_centre,
                                      const PanoMappingOptions& options) {
  const int n = static_cast<int>(samples.size());
  if (n < options.min_landmarks_per_mirror) {
    return Error::InvalidInput(std::string(kMirrorKeys[index]) + ": " + std::to_string(n) +
                               " landmarks seen, pano-mapping needs at least " +
                               std::to_string(options.min_landmarks_per_mirror));
  }
  Eigen::Vector2d centre = first_centre;
  Expected<CentreFit> current = FitForCentre(samples, centre, options.degree);
  if (!current)
    return Error::InvalidInput(std::string(kMirrorKeys[index]) + ": " + current.error().message);
  if (options.fit_centre) {
    // Gauss–Newton (Levenberg-damped) over the centre; f_r is re-solved at every evaluation.
    constexpr double kStep = 1e-3;  // px, central differences
    double lambda = 1e-3;
    for (int iteration = 0; iteration < 50; ++iteration) {
      Eigen::MatrixXd jacobian(current->residuals.size(), 2);
      for (int k = 0; k < 2; ++k) {
        Eigen::Vector2d delta = Eigen::Vector2d::Zero();
        delta(k) = kStep;
        Expected<CentreFit> plus = FitForCentre(samples, centre + delta, options.degree);
        Expected<CentreFit> minus = FitForCentre(samples, centre - delta, options.degree);
        if (!plus || !minus) return Error::InvalidInput("pano-mapping centre fit failed");
        jacobian.col(k) = (plus->residuals - minus->residuals) / (2.0 * kStep);
      }
      const Eigen::Matrix2d normal = jacobian.transpose() * jacobian;
      const Eigen::Vector2d gradient = jacobian.transpose() * current->residuals;
      bool improved = false;
      for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
        const Eigen::Matrix2d damped =
            normal + lambda * Eigen::Matrix2d(normal.diagonal().asDiagonal());
        const Eigen::Vector2d update = damped.ldlt().solve(-gradient);
        Expected<CentreFit> trial = FitForCentre(samples, centre + update, options.degree);
        if (trial && trial->residuals.squaredNorm() < current->residuals.squaredNorm()) {
          centre += update;
          const bool small = update.norm() < 1e-9;
          current = std::move(trial);
          lambda = std::max(1e-9, lambda / 10.0);
          improved = true;
          if (small) iteration = 1000;
        } else {
          lambda *= 10.0;
        }
      }
      if (!improved) break;
    }
  }
  MirrorPanoMapping mapping;
  mapping.centre = centre;
  mapping.f_r = current->radial.polynomial;
  mapping.landmarks = n;
  mapping.rms_radial_px = Rms(current->residuals, 0, n);
  mapping.rms_tangential_px = Rms(current->residuals, n, n);
  mapping.condition_number = current->radial.condition_number;
  mapping.table_step_px = options.table_step_px;
  mapping.elevation_min = mapping.elevation_max = samples.front().elevation;
  for (const Sample& s : samples) {
    mapping.elevation_min = std::min(mapping.elevation_min, s.elevation);
    mapping.elevation_max = std::max(mapping.elevation_max, s.elevation);
  }
  // A little beyond the outermost landmarks, so that their own noisy detections stay inside.
  const double margin = options.range_margin * (mapping.elevation_max - mapping.elevation_min);
  mapping.elevation_min -= margin;
  mapping.elevation_max += margin;
  if (Status status = BuildElevationTable(mapping, kMirrorKeys[index]); !status) {
    return status.error();
  }
  return mapping;
}

}  // namespace

Status BuildElevationTable(MirrorPanoMapping& mapping, const std::string& mirror_name) {
  if (mapping.f_r.coefficients.empty() || !(mapping.elevation_max > mapping.elevation_min) ||
      !(mapping.table_step_px > 0.0)) {
    return Error::InvalidInput(mirror_name +
                               ": pano-mapping needs f_r, a rising elevation "
                               "range and a positive table step");
  }
  // f_r must rise over the calibrated range (a radius names one elevation) for the table to be
  // its inverse. A degree-5 fit to few or badly spread landmarks can turn over: refuse it.
  constexpr int kMonotonicChecks = 400;
  for (int k = 0; k <= kMonotonicChecks; ++k) {
    const double alpha = mapping.elevation_min +
                         (mapping.elevation_max - mapping.elevation_min) * k / kMonotonicChecks;
    if (!(mapping.f_r.Derivative(alpha) > 0.0)) {
      return Error::InvalidInput(mirror_name +
                                 ": the fitted f_r is not increasing over the landmarks' "
                                 "elevations (spread the landmarks or lower the degree)");
    }
  }
  mapping.radius_min = mapping.f_r(mapping.elevation_min);
  mapping.radius_max = mapping.f_r(mapping.elevation_max);
  // The radii are pixels of an image: a table past any sensor's size is a broken f_r, and its
  // entry count overflowed an int (fuzz_calibration: a coefficient of 1.2e13).
  constexpr double kMaxImageRadiusPx = 20000.0;
  if (!(mapping.radius_min >= 0.0 && mapping.radius_max <= kMaxImageRadiusPx)) {
    return Error::InvalidInput(
        mirror_name + ": f_r gives radii of " + std::to_string(mapping.radius_min) + " to " +
        std::to_string(mapping.radius_max) + " px over the elevation range (must lie in [0, " +
        std::to_string(static_cast<int>(kMaxImageRadiusPx)) + "] px)");
  }
  // ERRATA 10: one inversion of the monotonic f_r per table radius, instead of comparing
  // every pixel with N sampled radii (Alg. 4.2 Step 4, O(W·H·N)).
  const int entries = static_cast<int>(std::floor((mapping.radius_max - mapping.radius_min) /
                                                  mapping.table_step_px)) +
                      1;
  mapping.elevation_by_radius.clear();
  mapping.elevation_by_radius.reserve(entries);
  for (int k = 0; k < entries; ++k) {
    const double r = mapping.radius_min + k * mapping.table_step_px;
    const std::optional<double> alpha =
        fit::FindRootBrent([&](double a) { return mapping.f_r(a) - r; }, mapping.elevation_min,
                           mapping.elevation_max, fit::RootOptions{1e-13, 200});
    mapping.elevation_by_radius.push_back(
        alpha.value_or(k == 0 ? mapping.elevation_min : mapping.elevation_max));
  }
  return Status();
}

bool PanoMappingOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (degree < 1 || degree > 9) return fail("pano-mapping degree must be in [1, 9]");
  if (!(table_step_px > 0.0) || table_step_px > 10.0)
    return fail("pano-mapping table step must be in (0, 10] px");
  if (!(range_margin >= 0.0) || range_margin > 0.25)
    return fail("pano-mapping range margin must be in [0, 0.25]");
  if (min_landmarks_per_mirror < degree + 3)
    return fail("pano-mapping needs at least degree + 3 landmarks per mirror");
  return true;
}

std::optional<double> MirrorPanoMapping::ElevationAtRadius(double radius) const {
  if (!(radius >= radius_min) || !(radius <= radius_max) || elevation_by_radius.empty())
    return std::nullopt;
  const double position = (radius - radius_min) / table_step_px;
  const std::size_t k =
      std::min(static_cast<std::size_t>(position), elevation_by_radius.size() - 1);
  if (k + 1 >= elevation_by_radius.size()) return elevation_by_radius.back();
  const double t = position - k;
  return elevation_by_radius[k] + t * (elevation_by_radius[k + 1] - elevation_by_radius[k]);
}

std::optional<double> MirrorPanoMapping::Elevation(const Eigen::Vector2d& pixel) const {
  return ElevationAtRadius((pixel - centre).norm());
}

double MirrorPanoMapping::Azimuth(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d d = pixel - centre;
  return std::atan2(d.x(), d.y());
}

std::optional<Eigen::Vector3d> PanoMapping::Locate(const Eigen::Vector2d& pixel1,
                                                   const Eigen::Vector2d& pixel2) const {
  const std::optional<double> alpha1 = mirror[0].Elevation(pixel1);
  const std::optional<double> alpha2 = mirror[1].Elevation(pixel2);
  if (!alpha1 || !alpha2) return std::nullopt;
  const double disparity = *alpha2 - *alpha1;
  if (!(std::sin(disparity) > 0.0)) return std::nullopt;
  // Eq. 3.12–3.15 (ERRATA 5's sign): d = h cos α₂ / sin(α₂ − α₁) from O₁.
  const double range = baseline * std::cos(*alpha2) / std::sin(disparity);
  const double theta1 = mirror[0].Azimuth(pixel1), theta2 = mirror[1].Azimuth(pixel2);
  const double azimuth =
      std::atan2(std::sin(theta1) + std::sin(theta2), std::cos(theta1) + std::cos(theta2));
  const double horizontal = range * std::cos(*alpha1);
  return Eigen::Vector3d(horizontal * std::sin(azimuth), horizontal * std::cos(azimuth),
                         range * std::sin(*alpha1));
}

Expected<PanoMapping> FitPanoMapping(const std::vector<LandmarkDetection>& detections,
                                     const optics::TwoMirrorCamera& design,
                                     const PanoMappingOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  const optics::TwoMirrorCamera nominal = design.Nominal();
  PanoMapping mapping;
  mapping.baseline = nominal.baseline();
  for (const optics::MirrorId id : kMirrors) {
    const int index = MirrorIndex(id);
    std::vector<Sample> samples;
    for (const LandmarkDetection& d : detections) {
      if (!d.pixel[index] || !d.position.allFinite() || !d.pixel[index]->allFinite()) continue;
      const Eigen::Vector3d p = d.position - nominal.focus(id);
      samples.push_back(
          {std::atan2(p.z(), p.head<2>().norm()), std::atan2(p.x(), p.y()), *d.pixel[index]});
    }
    Expected<MirrorPanoMapping> fitted =
        FitMirror(samples, index, nominal.principal_point(), options);
    if (!fitted) return fitted.error();
    mapping.mirror[index] = std::move(*fitted);
  }
  return mapping;
}

cv::Mat RenderElevationImage(const PanoMapping& mapping, int width, int height) {
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(0, 0, 0));
  const MirrorPanoMapping& inner = mapping.mirror[1];
  const MirrorPanoMapping& outer = mapping.mirror[0];
  // One colour scale for both mirrors: the elevations either shows.
  const double low = std::min(inner.elevation_min, outer.elevation_min);
  const double high = std::max(inner.elevation_max, outer.elevation_max);
  for (int v = 0; v < height; ++v) {
    cv::Vec3b* row = image.ptr<cv::Vec3b>(v);
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector2d pixel(u, v);
      std::optional<double> alpha = inner.Elevation(pixel);
      if (!alpha && (pixel - outer.centre).norm() > inner.radius_max)
        alpha = outer.Elevation(pixel);
      if (!alpha) continue;
      // Saturation of red rises with elevation (Fig. 4.9): white-ish low, deep red high.
      const double s = std::clamp((*alpha - low) / (high - low), 0.0, 1.0);
      const auto level = static_cast<unsigned char>(std::lround(235.0 * (1.0 - s)));
      row[u] = cv::Vec3b(level, level, 235);
    }
  }
  return image;
}

}  // namespace omniguide::calib
