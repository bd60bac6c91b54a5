// Helpers the CLI verbs and the ROS adapter share: image files by extension, shipped files.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "omniguide/core/expected.h"

namespace omniguide::app::support {

/// The encoder parameters for an image path, by its extension (.png, .jpg/.jpeg; any case).
Expected<std::pair<std::string, std::vector<int>>> ImageEncoding(const std::string& path);
/// Encodes by the file's extension and writes through a temporary file.
Status WriteImage(const std::string& path, const cv::Mat& image);
/// A shipped file (e.g. config/thesis_camera.yaml): under the working directory, else under
/// the source tree the executable was built in.
Expected<std::string> ShippedFile(const std::string& relative, const std::string& flag);
inline Expected<std::string> DefaultCameraPath() {
  return ShippedFile("config/thesis_camera.yaml", "--camera");
}

}  // namespace omniguide::app::support
