#include "omniguide/calib/checkerboard_views.h"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <string>

namespace omniguide::calib {
namespace {

// A view needs at least this many corners: a board pose has 6 degrees of freedom and each
// corner gives 2 equations.
constexpr std::size_t kMinCornersPerView = 4;

Expected<cv::FileStorage> Open(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) {
    return Error::InvalidInput(path.string() + ": no such file");
  }
  try {
    cv::FileStorage fs(path.string(), cv::FileStorage::READ);
    if (!fs.isOpened()) return Error::InvalidInput(path.string() + ": cannot be read");
    return fs;
  } catch (const cv::Exception& e) {
    return Error::InvalidInput(path.string() + ": not an OpenCV FileStorage file (" +
                               std::string(e.err) + ")");
  }
}

Expected<ImageSize> ReadSize(const cv::FileStorage& fs, const std::string& file,
                             const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.empty()) return Error::InvalidInput(file + ": " + key + ": missing");
  cv::Size size;
  try {
    node >> size;
  } catch (const cv::Exception&) {
    return Error::InvalidInput(file + ": " + key + ": not a width and a height");
  }
  if (size.width <= 0 || size.height <= 0) {
    return Error::InvalidInput(fmt::format("{}: {}: {}x{} px is not a positive image size", file,
                                           key, size.width, size.height));
  }
  return ImageSize{size.width, size.height};
}

// A sequence of matrices, one per view, of `channels`-vectors.
Expected<std::vector<cv::Mat>> ReadViews(const cv::FileStorage& fs, const std::string& file,
                                         const std::string& key, int channels) {
  const cv::FileNode node = fs[key];
  if (node.empty()) return Error::InvalidInput(file + ": " + key + ": missing");
  if (!node.isSeq()) {
    return Error::InvalidInput(file + ": " + key + ": not a sequence of views");
  }
  std::vector<cv::Mat> views;
  int index = 0;
  for (const cv::FileNode& view : node) {
    cv::Mat m;
    try {
      view >> m;
    } catch (const cv::Exception&) {
      return Error::InvalidInput(fmt::format("{}: {}[{}]: not a matrix", file, key, index));
    }
    if (m.empty() || !(m.channels() == channels || (m.channels() == 1 && m.cols == channels))) {
      return Error::InvalidInput(
          fmt::format("{}: {}[{}]: expected {}-vectors", file, key, index, channels));
    }
    cv::Mat as_double;
    m.reshape(1, static_cast<int>(m.total() * m.channels() / channels))
        .convertTo(as_double, CV_64F);
    views.push_back(as_double);
    ++index;
  }
  if (views.empty()) return Error::InvalidInput(file + ": " + key + ": no views");
  return views;
}

template <int N>
Expected<std::vector<std::vector<Eigen::Matrix<double, N, 1>>>> ToPoints(
    const std::vector<cv::Mat>& views, const std::string& file, const std::string& key) {
  std::vector<std::vector<Eigen::Matrix<double, N, 1>>> out;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const cv::Mat& m = views[v];
    std::vector<Eigen::Matrix<double, N, 1>> points;
    for (int r = 0; r < m.rows; ++r) {
      Eigen::Matrix<double, N, 1> p;
      for (int k = 0; k < N; ++k) p[k] = m.at<double>(r, k);
      if (!p.allFinite()) {
        return Error::InvalidInput(
            fmt::format("{}: {}[{}]: point {} is not finite", file, key, v, r));
      }
      points.push_back(p);
    }
    if (points.size() < kMinCornersPerView) {
      return Error::InvalidInput(fmt::format("{}: {}[{}]: {} corners, at least {} needed", file,
                                             key, v, points.size(), kMinCornersPerView));
    }
    out.push_back(std::move(points));
  }
  return out;
}

Status SameCounts(const std::vector<std::vector<Eigen::Vector3d>>& object,
                  const std::vector<std::vector<Eigen::Vector2d>>& image, const std::string& file,
                  const std::string& image_key) {
  if (object.size() != image.size()) {
    return Error::InvalidInput(fmt::format("{}: {}: {} views, objectPoints has {}", file, image_key,
                                           image.size(), object.size()));
  }
  for (std::size_t v = 0; v < object.size(); ++v) {
    if (object[v].size() != image[v].size()) {
      return Error::InvalidInput(fmt::format("{}: {}[{}]: {} points, objectPoints[{}] has {}", file,
                                             image_key, v, image[v].size(), v, object[v].size()));
    }
  }
  return Status::Ok();
}

Expected<std::vector<std::vector<Eigen::Vector3d>>> ReadObjectPoints(const cv::FileStorage& fs,
                                                                     const std::string& file) {
  OMNIGUIDE_ASSIGN_OR_RETURN(const std::vector<cv::Mat> views,
                             ReadViews(fs, file, "objectPoints", 3));
  return ToPoints<3>(views, file, "objectPoints");
}

// One camera's detections under `key`, view for view as many as the object points.
Expected<std::vector<std::vector<Eigen::Vector2d>>> ReadImagePoints(
    const cv::FileStorage& fs, const std::string& file, const std::string& key,
    const std::vector<std::vector<Eigen::Vector3d>>& object) {
  OMNIGUIDE_ASSIGN_OR_RETURN(const std::vector<cv::Mat> views, ReadViews(fs, file, key, 2));
  OMNIGUIDE_ASSIGN_OR_RETURN(std::vector<std::vector<Eigen::Vector2d>> image,
                             ToPoints<2>(views, file, key));
  if (Status s = SameCounts(object, image, file, key); !s) return s.error();
  return image;
}

}  // namespace

std::size_t CheckerboardViews::corner_count() const {
  std::size_t n = 0;
  for (const auto& view : image_points) n += view.size();
  return n;
}

Expected<CheckerboardViews> ReadCheckerboardViews(const std::filesystem::path& path) {
  const std::string file = path.string();
  OMNIGUIDE_ASSIGN_OR_RETURN(cv::FileStorage fs, Open(path));
  CheckerboardViews views;
  OMNIGUIDE_ASSIGN_OR_RETURN(views.image_size, ReadSize(fs, file, "imageSize"));
  OMNIGUIDE_ASSIGN_OR_RETURN(views.object_points, ReadObjectPoints(fs, file));
  OMNIGUIDE_ASSIGN_OR_RETURN(views.image_points,
                             ReadImagePoints(fs, file, "imagePoints", views.object_points));
  return views;
}

Expected<StereoCheckerboardViews> ReadStereoCheckerboardViews(const std::filesystem::path& path) {
  const std::string file = path.string();
  OMNIGUIDE_ASSIGN_OR_RETURN(cv::FileStorage fs, Open(path));
  StereoCheckerboardViews views;
  OMNIGUIDE_ASSIGN_OR_RETURN(views.image_size1, ReadSize(fs, file, "imageSize1"));
  OMNIGUIDE_ASSIGN_OR_RETURN(views.image_size2, ReadSize(fs, file, "imageSize2"));
  OMNIGUIDE_ASSIGN_OR_RETURN(views.object_points, ReadObjectPoints(fs, file));
  OMNIGUIDE_ASSIGN_OR_RETURN(views.image_points1,
                             ReadImagePoints(fs, file, "imagePoints1", views.object_points));
  OMNIGUIDE_ASSIGN_OR_RETURN(views.image_points2,
                             ReadImagePoints(fs, file, "imagePoints2", views.object_points));
  return views;
}

}  // namespace omniguide::calib
