#include "tenax/camera/pinhole_camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

namespace tenax {
namespace {

PinholeCamera EurocLikeCamera() {
  PinholeCamera c;
  c.width = 752;
  c.height = 480;
  c.fx = 458.654;
  c.fy = 457.296;
  c.cx = 367.215;
  c.cy = 248.375;
  c.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0.001};
  return c;
}

TEST(PinholeCamera, ProjectMatchesOpenCv) {
  const PinholeCamera c = EurocLikeCamera();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 200; ++i) pts.emplace_back(u(rng), u(rng), 1.0 + std::abs(u(rng)) * 3);
  std::vector<cv::Point2d> ref;
  const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  const cv::Vec<double, 5> d(c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3], c.distortion[4]);
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, d, ref);
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto px = c.Project({pts[i].x, pts[i].y, pts[i].z});
    ASSERT_TRUE(px);
    EXPECT_NEAR(px->x(), ref[i].x, 1e-9);
    EXPECT_NEAR(px->y(), ref[i].y, 1e-9);
  }
}

TEST(PinholeCamera, UnprojectInvertsProject) {
  const PinholeCamera c = EurocLikeCamera();
  for (double x : {-0.4, 0.0, 0.3}) {
    for (double y : {-0.3, 0.1, 0.25}) {
      const Eigen::Vector3d p(x, y, 1.0);
      const auto px = c.Project(p * 2.0);
      ASSERT_TRUE(px);
      const Eigen::Vector3d ray = c.Unproject(*px);
      EXPECT_NEAR(ray.x(), x, 1e-7);
      EXPECT_NEAR(ray.y(), y, 1e-7);
    }
  }
}

TEST(PinholeCamera, BehindCameraIsNotProjected) {
  EXPECT_FALSE(EurocLikeCamera().Project({0.1, 0.1, -1.0}));
  EXPECT_FALSE(EurocLikeCamera().Project({0.1, 0.1, 0.0}));
}

TEST(PinholeCamera, FromFovYAndCheck) {
  const PinholeCamera c = PinholeCamera::FromFovY(640, 480, M_PI / 3);
  EXPECT_NEAR(c.fy, 240.0 / std::tan(M_PI / 6), 1e-9);
  std::string why;
  EXPECT_TRUE(c.Check(&why));
  PinholeCamera bad = c;
  bad.fx = -1;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("focal"), std::string::npos);
}

}  // namespace
}  // namespace tenax
