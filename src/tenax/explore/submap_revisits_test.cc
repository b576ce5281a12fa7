#include "tenax/explore/submap_revisits.h"

#include <gtest/gtest.h>

namespace tenax {
namespace {

KeyframeTruth At(int submap, double x, double yaw_deg) {
  const double a = yaw_deg * M_PI / 180.0;
  return {submap, SE3(Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(x, 0, 0))};
}

TEST(SubmapRevisits, CountsTheKeyframesThatStandNearAnotherSubmapsKeyframes) {
  // Submap 1 passes where submap 0 stood (x 0 and 0.1, same heading), then turns away; submap 2
  // stands 3 m off; submap 3 stands at submap 0's place facing the other way.
  const std::vector<KeyframeTruth> kfs = {At(0, 0.0, 0),  At(0, 0.1, 0),  At(0, 0.2, 0), At(1, 0.05, 2),
                                          At(1, 0.15, 0), At(1, 0.2, 90), At(2, 3.0, 0), At(3, 0.0, 180)};
  const std::vector<SubmapRevisit> r = SubmapRevisits(kfs, RevisitOptions{});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].a, 0);
  EXPECT_EQ(r[0].b, 1);
  EXPECT_EQ(r[0].keyframes, 5);  // 0.0, 0.1, 0.2 of submap 0 and 0.05, 0.15 of submap 1
  EXPECT_NEAR(r[0].closest, 0.05, 1e-9);
  RevisitOptions wide;
  wide.near = 7.0;                                  // 3 m and 180° fit in 1 m + 30° seven times over
  EXPECT_EQ(SubmapRevisits(kfs, wide).size(), 5u);  // all pairs but 2-3 (3 m and 180°: 9)
}

}  // namespace
}  // namespace tenax
