#include "tenax/camera/pinhole_camera.h"

#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>

namespace tenax {

bool PinholeCamera::HasDistortion() const {
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

bool PinholeCamera::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  for (double v : {fx, fy, cx, cy}) {
    if (!std::isfinite(v)) return fail("intrinsics are not finite");
  }
  for (double d : distortion) {
    if (!std::isfinite(d)) return fail("distortion coefficients are not finite");
  }
  if (fx <= 0 || fy <= 0) return fail("focal lengths must be positive (fx " + std::to_string(fx) + ", fy " +
                                      std::to_string(fy) + ")");
  if (width < 0 || height < 0) return fail("image size must not be negative");
  return true;
}

Eigen::Matrix3d PinholeCamera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Vector2d PinholeCamera::Distort(const Eigen::Vector2d& xn) const {
  const auto [k1, k2, p1, p2, k3] = distortion;
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

std::optional<Eigen::Vector2d> PinholeCamera::Project(const Eigen::Vector3d& p_C) const {
  // Written out rather than through cv::projectPoints: it runs per point in inner loops, and the
  // model is OpenCV's exactly (the test compares the two).
  if (p_C.z() <= 1e-9) return std::nullopt;
  const Eigen::Vector2d xd = Distort(p_C.head<2>() / p_C.z());
  return Eigen::Vector2d(fx * xd.x() + cx, fy * xd.y() + cy);
}

Eigen::Vector3d PinholeCamera::Unproject(const Eigen::Vector2d& pixel) const {
  if (!HasDistortion()) return {(pixel.x() - cx) / fx, (pixel.y() - cy) / fy, 1.0};
  const cv::Matx33d k(fx, 0, cx, 0, fy, cy, 0, 0, 1);
  const cv::Vec<double, 5> d(distortion[0], distortion[1], distortion[2], distortion[3], distortion[4]);
  std::vector<cv::Point2d> in = {{pixel.x(), pixel.y()}}, out;
  cv::undistortPoints(in, out, k, d, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  return {out[0].x, out[0].y, 1.0};
}

bool PinholeCamera::InImage(const Eigen::Vector2d& pixel) const {
  return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < width - 0.5 && pixel.y() < height - 0.5;
}

PinholeCamera PinholeCamera::FromFovY(int width, int height, double fovy_rad) {
  PinholeCamera cam;
  cam.width = width;
  cam.height = height;
  cam.fy = 0.5 * height / std::tan(0.5 * fovy_rad);
  cam.fx = cam.fy;
  cam.cx = 0.5 * (width - 1);
  cam.cy = 0.5 * (height - 1);
  return cam;
}

}  // namespace tenax
