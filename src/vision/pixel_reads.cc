#include "omniguide/vision/pixel_reads.h"

#include <cmath>

namespace omniguide::vision {

cv::Mat EmptyReads(const cv::Size& size) { return cv::Mat::zeros(size, CV_8UC1); }

void MarkRead(cv::Mat& reads, int u, int v) {
  if (u < 0 || v < 0 || u >= reads.cols || v >= reads.rows) return;
  reads.at<uchar>(v, u) = 255;
}

void MarkBilinearRead(cv::Mat& reads, double u, double v) {
  if (!std::isfinite(u) || !std::isfinite(v)) return;
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  for (int dv = 0; dv < 2; ++dv) {
    for (int du = 0; du < 2; ++du) MarkRead(reads, u0 + du, v0 + dv);
  }
}

bool FrameHolds(const cv::Mat& valid, const cv::Mat& reads) {
  if (valid.empty()) return true;
  if (valid.size() != reads.size() || valid.type() != CV_8UC1 || reads.type() != CV_8UC1) {
    return false;
  }
  for (int v = 0; v < reads.rows; ++v) {
    const uchar* need = reads.ptr<uchar>(v);
    const uchar* have = valid.ptr<uchar>(v);
    for (int u = 0; u < reads.cols; ++u) {
      if (need[u] && !have[u]) return false;
    }
  }
  return true;
}

int ReadCount(const cv::Mat& reads) { return reads.empty() ? 0 : cv::countNonZero(reads); }

}  // namespace omniguide::vision
