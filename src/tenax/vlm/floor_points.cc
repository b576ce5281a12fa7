#include "tenax/vlm/floor_points.h"

#include <opencv2/imgproc.hpp>

namespace tenax {

cv::Mat FloorInterior(const cv::Mat& mask, int margin_px) {
  if (mask.empty()) return cv::Mat();
  if (margin_px <= 0) return mask.clone();
  // Pixels outside the image are not floor either: a corner at the image's edge is kept (the
  // border does not erode), only what lies next to non-floor pixels goes.
  cv::Mat interior;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * margin_px + 1, 2 * margin_px + 1));
  cv::erode(mask, interior, kernel, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  return interior;
}

std::vector<FloorPoint> PointsOnFloor(const std::vector<cv::KeyPoint>& keypoints, const cv::Mat& interior,
                                      const PinholeCamera& camera, const Eigen::Vector3d& n_C, double height_m,
                                      double max_range_m) {
  std::vector<FloorPoint> out;
  if (interior.empty() || !(height_m > 0)) return out;
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const int x = cvRound(keypoints[i].pt.x), y = cvRound(keypoints[i].pt.y);
    if (x < 0 || y < 0 || x >= interior.cols || y >= interior.rows || interior.at<uint8_t>(y, x) == 0) continue;
    const Eigen::Vector3d ray = camera.Unproject({keypoints[i].pt.x, keypoints[i].pt.y});
    const double towards_floor = n_C.dot(ray);
    if (!(towards_floor > 0)) continue;  // at or above the horizon
    const Eigen::Vector3d p_C = ray * (height_m / towards_floor);
    if (p_C.norm() > max_range_m) continue;
    out.push_back({static_cast<int>(i), p_C});
  }
  return out;
}

}  // namespace tenax
