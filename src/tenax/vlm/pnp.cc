#include "tenax/vlm/pnp.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace tenax {

PnpInFront SolvePnpInFront(const std::vector<Eigen::Vector3d>& points_W, const std::vector<Eigen::Vector2d>& x,
                           const PnpOptions& o) {
  PnpInFront r;
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (size_t i = 0; i < points_W.size(); ++i) {
    object.emplace_back(points_W[i].x(), points_W[i].y(), points_W[i].z());
    image.emplace_back(x[i].x(), x[i].y());
  }
  cv::Mat rvec, tvec;
  std::vector<int> in;
  const bool ok = cv::solvePnPRansac(object, image, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, false,
                                     o.iterations, static_cast<float>(o.threshold_px / o.focal_px), 0.99, in, o.method);
  r.ransac_inliers = static_cast<int>(in.size());
  if (!ok || r.ransac_inliers < o.min_inliers) return r;
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(tvec, te);
  r.T_C_W = SE3(Re, te);
  for (int k : in) {
    const Eigen::Vector3d c = r.T_C_W * points_W[k];
    if (c.z() <= 0) continue;
    if (o.recheck_px > 0 && o.focal_px * (c.head<2>() / c.z() - x[k]).norm() > o.recheck_px) continue;
    r.inliers.push_back(k);
  }
  r.ok = true;
  return r;
}

}  // namespace tenax
