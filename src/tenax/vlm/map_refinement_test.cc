// Global adjustment of a saved map (map_refinement.h) and the points' support (point_support.h),
// on a synthetic map with a known answer: cameras on a line looking at a wall of points.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "tenax/vlm/map_refinement.h"
#include "tenax/vlm/point_support.h"

namespace tenax {
namespace {

// Eight keyframes 0.2 m apart along x, all looking down +z at 60 points 3–4 m away; every
// keyframe observes every point it sees, with exact pixels.
VisualMap WallMap() {
  VisualMap map;
  map.camera.width = 640;
  map.camera.height = 480;
  map.camera.fx = map.camera.fy = 500;
  map.camera.cx = 320;
  map.camera.cy = 240;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int j = 0; j < 60; ++j)
    map.points.push_back({100 + j, 0, Eigen::Vector3d(1.5 * u(rng), u(rng), 3.5 + 0.5 * u(rng))});
  for (int i = 0; i < 8; ++i) {
    VisualMapKeyframe k;
    k.id = i;
    k.submap = 0;
    k.S_M_K = Sim3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.2 * i, 0, 0), 1.0);
    for (const VisualMapPoint& p : map.points) {
      const auto uv = map.camera.Project(k.S_M_K.Inverse() * p.p_M);
      if (!uv || !map.camera.InImage(*uv)) continue;
      k.keypoints.emplace_back(static_cast<float>(uv->x()), static_cast<float>(uv->y()), 31.0f);
      k.point_of_feature.push_back(p.id);
    }
    k.descriptors = cv::Mat::zeros(static_cast<int>(k.keypoints.size()), 32, CV_8U);
    map.keyframes.push_back(k);
  }
  return map;
}

TEST(PointSupport, MeasuresParallaxAndReprojectionError) {
  VisualMap map = WallMap();
  map.points[0].p_M += Eigen::Vector3d(0.1, 0, 0);  // ~14 px off in every view
  // What the setup implies for point 101: its observing keyframes, and on a line the widest pair
  // of rays is from the two outermost centres.
  std::vector<Eigen::Vector3d> centres;
  for (const VisualMapKeyframe& k : map.keyframes) {
    if (std::count(k.point_of_feature.begin(), k.point_of_feature.end(), 101)) centres.push_back(k.S_M_K.translation());
  }
  ASSERT_GE(centres.size(), 2u);
  const Eigen::Vector3d p = map.points[1].p_M;
  const double widest_deg =
      std::acos((p - centres.front()).normalized().dot((p - centres.back()).normalized())) * 180.0 / M_PI;
  const auto support = MeasurePointSupport(map);
  EXPECT_EQ(support.at(101).observations, static_cast<int>(centres.size()));
  EXPECT_NEAR(support.at(101).parallax_deg, widest_deg, 1e-6);
  EXPECT_GT(widest_deg, 3.0);
  EXPECT_LT(support.at(101).max_reprojection_px, 0.01);
  EXPECT_GT(support.at(100).max_reprojection_px, 10.0);
}

TEST(MapRefinement, PullsDisplacedPointsAndKeyframesBackOntoTheirObservations) {
  const VisualMap truth = WallMap();
  VisualMap map = truth;
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.03);
  for (VisualMapPoint& p : map.points) p.p_M += Eigen::Vector3d(n(rng), n(rng), n(rng));
  for (size_t i = 2; i < map.keyframes.size(); ++i) {  // the first two hold the gauge
    Sim3& S = map.keyframes[i].S_M_K;
    S = Sim3(S.rotation(), S.translation() + Eigen::Vector3d(n(rng), n(rng), n(rng)), 1.0);
  }
  MapRefinementOptions o;
  o.ba.max_iterations = 30;
  const MapRefinementStats s = RefineVisualMap(&map, o);
  EXPECT_EQ(s.submaps, 1);
  EXPECT_EQ(s.keyframes, 8);
  EXPECT_EQ(s.points, 60);
  EXPECT_GT(s.initial_median_px, 2.0);
  EXPECT_LT(s.final_median_px, 0.05);
  EXPECT_GT(s.final_within_3px, 0.99);
  for (size_t i = 0; i < map.keyframes.size(); ++i) {
    EXPECT_LT((map.keyframes[i].S_M_K.translation() - truth.keyframes[i].S_M_K.translation()).norm(), 0.01) << i;
  }
  for (size_t j = 0; j < map.points.size(); ++j) {
    EXPECT_LT((map.points[j].p_M - truth.points[j].p_M).norm(), 0.03) << j;
  }
}

TEST(MapRefinement, LeavesWrongAssociationsOut) {
  VisualMap map = WallMap();
  map.keyframes[4].keypoints[0].pt.x += 80.0f;  // an observation of the wrong corner
  const MapRefinementStats s = RefineVisualMap(&map, MapRefinementOptions{});
  EXPECT_EQ(s.outliers, 1);
  EXPECT_LT(s.final_median_px, 0.01);
}

}  // namespace
}  // namespace tenax
