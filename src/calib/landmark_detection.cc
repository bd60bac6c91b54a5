#include "omniguide/calib/landmark_detection.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace omniguide::calib {
namespace {

using optics::MirrorId;

struct Blob {
  Eigen::Vector2d centre;
  bool used = false;
};

Eigen::Vector2d Median(std::vector<Eigen::Vector2d> v) {
  if (v.empty()) return Eigen::Vector2d::Zero();
  const auto median_of = [&](int axis) {
    std::vector<double> x;
    for (const Eigen::Vector2d& p : v) x.push_back(p(axis));
    std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
    return x[x.size() / 2];
  };
  return {median_of(0), median_of(1)};
}

}  // namespace

bool LandmarkImageOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (min_blue_red < 0 || min_blue_red > 255 || max_green < 0 || max_green > 255 ||
      max_green >= min_blue_red) {
    return fail("marker colour thresholds must be 8-bit with max_green < min_blue_red");
  }
  if (min_blob_pixels < 1) return fail("blobs need at least one pixel");
  if (!(first_search_px > 0.0) || !(match_share > 0.0 && match_share < 0.5)) {
    return fail("landmark matching radii out of range");
  }
  return true;
}

Expected<LandmarkImageResult> DetectLandmarksInImage(const cv::Mat& image,
                                                     const optics::TwoMirrorCamera& camera,
                                                     const std::vector<Eigen::Vector3d>& landmarks,
                                                     const LandmarkImageOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  const optics::TwoMirrorCamera design = camera.Nominal();
  if (image.empty() || image.type() != CV_8UC3 || image.cols != design.config().width ||
      image.rows != design.config().height) {
    return Error::InvalidInput("landmark image must be 8-bit BGR " +
                               std::to_string(design.config().width) + "x" +
                               std::to_string(design.config().height) + ", got " +
                               std::to_string(image.cols) + "x" + std::to_string(image.rows));
  }
  // Marker-coloured pixels, their weight how far the colour is from grey.
  cv::Mat mask(image.size(), CV_8UC1, cv::Scalar(0));
  cv::Mat weight(image.size(), CV_32FC1, cv::Scalar(0));
  for (int v = 0; v < image.rows; ++v) {
    const cv::Vec3b* row = image.ptr<cv::Vec3b>(v);
    for (int u = 0; u < image.cols; ++u) {
      const int b = row[u][0], g = row[u][1], r = row[u][2];
      if (b >= options.min_blue_red && r >= options.min_blue_red && g <= options.max_green) {
        mask.at<uchar>(v, u) = 255;
        weight.at<float>(v, u) = static_cast<float>(b + r - 2 * g);
      }
    }
  }
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8);
  std::vector<Eigen::Vector3d> sums(count, Eigen::Vector3d::Zero());  // Σw·u, Σw·v, Σw
  for (int v = 0; v < labels.rows; ++v) {
    for (int u = 0; u < labels.cols; ++u) {
      const int label = labels.at<int>(v, u);
      if (label <= 0) continue;
      const double w = weight.at<float>(v, u);
      sums[label] += Eigen::Vector3d(w * u, w * v, w);
    }
  }
  std::vector<Blob> blobs;
  for (int label = 1; label < count; ++label) {
    if (stats.at<int>(label, cv::CC_STAT_AREA) < options.min_blob_pixels ||
        !(sums[label].z() > 0.0))
      continue;
    blobs.push_back({sums[label].head<2>() / sums[label].z()});
  }
  LandmarkImageResult result;
  result.blobs = static_cast<int>(blobs.size());
  if (blobs.empty()) {
    return Error::InvalidInput("no landmark markers (magenta blobs) found in the image");
  }
  result.detections.resize(landmarks.size());
  for (std::size_t i = 0; i < landmarks.size(); ++i) result.detections[i].position = landmarks[i];
  for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
    const int m = MirrorIndex(id);
    std::vector<std::optional<Eigen::Vector2d>> predicted(landmarks.size());
    for (std::size_t i = 0; i < landmarks.size(); ++i)
      predicted[i] = design.Project(landmarks[i], id);
    const auto nearest_blob = [&](const Eigen::Vector2d& p, double radius) -> int {
      int best = -1;
      double best_distance = radius;
      for (std::size_t b = 0; b < blobs.size(); ++b) {
        const double d = (blobs[b].centre - p).norm();
        if (d < best_distance) best_distance = d, best = static_cast<int>(b);
      }
      return best;
    };
    // Pass 1: the mirror's image shift by consensus — of every (landmark, blob within the
    // first search) displacement, the one most others agree with to within kAgree, refined as
    // the median of those that agree. Nearest blobs alone would vote for a neighbour's.
    constexpr double kAgree = 3.0;  // px
    std::vector<Eigen::Vector2d> candidates;
    for (std::size_t i = 0; i < landmarks.size(); ++i) {
      if (!predicted[i]) continue;
      for (const Blob& blob : blobs) {
        const Eigen::Vector2d d = blob.centre - *predicted[i];
        if (d.norm() < options.first_search_px) candidates.push_back(d);
      }
    }
    int best_votes = 0;
    Eigen::Vector2d best = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& c : candidates) {
      int votes = 0;
      for (const Eigen::Vector2d& other : candidates) votes += (other - c).norm() < kAgree;
      if (votes > best_votes) best_votes = votes, best = c;
    }
    std::vector<Eigen::Vector2d> agreeing;
    for (const Eigen::Vector2d& c : candidates) {
      if ((c - best).norm() < kAgree) agreeing.push_back(c);
    }
    result.shift_px[m] = Median(agreeing);
    // Pass 2: within a share of the spacing to the nearest other prediction, shift taken out,
    // and the blob must not be nearer another landmark's prediction.
    for (std::size_t i = 0; i < landmarks.size(); ++i) {
      if (!predicted[i]) continue;
      double spacing = 1e9;
      for (std::size_t j = 0; j < landmarks.size(); ++j) {
        if (j != i && predicted[j])
          spacing = std::min(spacing, (*predicted[j] - *predicted[i]).norm());
      }
      const Eigen::Vector2d expected = *predicted[i] + result.shift_px[m];
      const int b = nearest_blob(expected, options.match_share * spacing);
      if (b < 0 || blobs[b].used) continue;
      blobs[b].used = true;
      result.detections[i].pixel[m] = blobs[b].centre;
      ++result.matched[m];
    }
  }
  return result;
}

}  // namespace omniguide::calib
