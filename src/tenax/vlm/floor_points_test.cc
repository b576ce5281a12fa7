#include "tenax/vlm/floor_points.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "tenax/vlm/ground_motion_prior.h"

namespace tenax {
namespace {

// The simulated robot's mount: 0.35 m up, pitched down by 17 degrees.
GroundMotionPrior Mount() {
  GroundMotionPrior g;
  g.height_m = 0.35;
  g.forward_m = 0.10;
  g.pitch_deg = 17.0;
  return g;
}

TEST(FloorPoints, AFloorPixelMeetsTheFloorAtTheMountsHeight) {
  const PinholeCamera cam = PinholeCamera::FromFovY(640, 480, 60.0 * M_PI / 180.0);
  const GroundMotionPrior g = Mount();
  const Eigen::Vector3d n_C = g.FloorNormalInCamera();
  cv::Mat mask(480, 640, CV_8UC1, cv::Scalar(255));
  // Below the image centre the view is of the floor; the centre pixel looks 17 degrees down, so
  // it meets the floor 0.35 / sin(17 deg) = 1.197 m away.
  std::vector<cv::KeyPoint> kps = {cv::KeyPoint(static_cast<float>(cam.cx), static_cast<float>(cam.cy), 7.f),
                                   cv::KeyPoint(100.f, 450.f, 7.f),
                                   cv::KeyPoint(600.f, 300.f, 7.f)};
  const auto points = PointsOnFloor(kps, mask, cam, n_C, g.height_m, 10.0);
  ASSERT_EQ(points.size(), 3u);
  EXPECT_NEAR(points[0].p_C.norm(), 0.35 / std::sin(17.0 * M_PI / 180.0), 1e-6);
  for (const FloorPoint& f : points) {
    EXPECT_NEAR(n_C.dot(f.p_C), g.height_m, 1e-12) << "on the plane";
    const auto px = cam.Project(f.p_C);
    ASSERT_TRUE(px.has_value());
    EXPECT_NEAR((*px - Eigen::Vector2d(kps[f.keypoint].pt.x, kps[f.keypoint].pt.y)).norm(), 0.0, 1e-6)
        << "on its ray";
  }
}

TEST(FloorPoints, PixelsAboveTheHorizonFarOrOffTheMaskGetNoPoint) {
  const PinholeCamera cam = PinholeCamera::FromFovY(640, 480, 60.0 * M_PI / 180.0);
  const GroundMotionPrior g = Mount();
  cv::Mat mask(480, 640, CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, 400, 100, 80)).setTo(0);
  std::vector<cv::KeyPoint> kps = {
      cv::KeyPoint(320.f, 10.f, 7.f),   // above the horizon (17 degrees above the centre row)
      cv::KeyPoint(320.f, 140.f, 7.f),  // below it but far: ~3.5 degrees down, 5.8 m away
      cv::KeyPoint(50.f, 450.f, 7.f),   // not floor in the mask
      cv::KeyPoint(320.f, 400.f, 7.f)};
  const auto points = PointsOnFloor(kps, mask, cam, g.FloorNormalInCamera(), g.height_m, 3.5);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0].keypoint, 3);
}

TEST(FloorPoints, TheInteriorLeavesAMarginAlongWhatIsNotFloor) {
  cv::Mat mask = cv::Mat::zeros(100, 100, CV_8UC1);
  mask(cv::Rect(0, 50, 100, 50)).setTo(255);  // the lower half is floor, a wall's foot at row 50
  const cv::Mat inner = FloorInterior(mask, 4);
  EXPECT_EQ(inner.at<uint8_t>(52, 50), 0) << "within the margin of the wall";
  EXPECT_NE(inner.at<uint8_t>(56, 50), 0);
  EXPECT_NE(inner.at<uint8_t>(99, 0), 0) << "the image's edge is no boundary";
  EXPECT_TRUE(FloorInterior(cv::Mat(), 4).empty());
}

}  // namespace
}  // namespace tenax
