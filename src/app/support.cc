#include "omniguide/app/support.h"

#include <cctype>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "omniguide/core/text_io.h"

namespace omniguide::app::support {

/// The encoder parameters for an image path, by its extension (.png, .jpg/.jpeg; any case).
Expected<std::pair<std::string, std::vector<int>>> ImageEncoding(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".png")
    return std::pair{extension, std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, 6}};
  if (extension == ".jpg" || extension == ".jpeg") {
    return std::pair{extension, std::vector<int>{cv::IMWRITE_JPEG_QUALITY, 92}};
  }
  return Error::InvalidInput(path + ": unknown image type '" + extension + "' (use .png or .jpg)");
}

/// Encodes by the file's extension and writes through a temporary file.
Status WriteImage(const std::string& path, const cv::Mat& image) {
  Expected<std::pair<std::string, std::vector<int>>> encoding = ImageEncoding(path);
  if (!encoding) return encoding.error();
  std::vector<uchar> bytes;
  if (!cv::imencode(encoding->first, image, bytes, encoding->second)) {
    return Error::Runtime(path + ": image encoding failed");
  }
  return WriteFileAtomically(
      path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Expected<std::string> ShippedFile(const std::string& relative_path, const std::string& flag) {
  const std::filesystem::path relative = relative_path;
  std::vector<std::filesystem::path> candidates = {relative};
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    for (std::filesystem::path dir = exe.parent_path(); !dir.empty() && dir != dir.root_path();
         dir = dir.parent_path()) {
      candidates.push_back(dir / relative);
    }
  }
  for (const std::filesystem::path& candidate : candidates) {
    if (std::filesystem::is_regular_file(candidate, error)) return candidate.string();
  }
  return Error::InvalidInput("no " + flag + " given and " + relative_path + " not found; pass " +
                             flag + " FILE");
}

}  // namespace omniguide::app::support
