#include "tenax/vlm/constraint_builder.h"

#include <algorithm>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

namespace tenax {
namespace {

// Two keyframes of one scene: a reference in map units and a current one whose map is `scale`
// times smaller (another submap); shared points carry the same id and nearly the same descriptor.
struct Pair {
  PinholeCamera camera = PinholeCamera::FromFovY(640, 480, 1.0);
  KeyframeView ref, cur;
  SE3 T_ref_cur;
};

Pair MakePair(double cur_map_scale, uint64_t seed, double outliers = 0.2) {
  Pair s;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::uniform_int_distribution<int> byte(0, 255);
  const SE3 T_ref_W;  // the reference camera at the origin
  const SE3 T_cur_W(Eigen::Quaterniond(Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitY())), Eigen::Vector3d(-0.4, 0.05, -0.2));
  s.T_ref_cur = T_ref_W * T_cur_W.Inverse();
  s.ref.id = 3;
  s.cur.id = 40;
  s.cur.segment = 1;
  int id = 0;
  while (s.ref.keypoints.size() < 300) {
    const Eigen::Vector3d p(2.0 * u(rng), 1.0 * u(rng), 4.0 + 1.5 * u(rng));
    const auto a = s.camera.Project(T_ref_W * p), b = s.camera.Project(T_cur_W * p);
    if (!a || !b || !s.camera.InImage(*a) || !s.camera.InImage(*b)) continue;
    cv::Mat d(1, 32, CV_8U);
    for (int k = 0; k < 32; ++k) d.at<uint8_t>(0, k) = static_cast<uint8_t>(byte(rng));
    s.ref.keypoints.emplace_back(cv::Point2f(static_cast<float>(a->x()), static_cast<float>(a->y())), 31.0f);
    s.ref.descriptors.push_back(d);
    s.ref.point_of_feature.push_back(id);
    s.ref.p_C.push_back(T_ref_W * p);
    cv::Mat e = d.clone();
    e.at<uint8_t>(0, byte(rng) % 32) ^= 0x5;  // a few bits differ in the other view
    const bool outlier = u(rng) < 2.0 * outliers - 1.0;
    const Eigen::Vector2d uv = outlier ? Eigen::Vector2d(320 + 300 * u(rng), 240 + 220 * u(rng))
                                       : Eigen::Vector2d(b->x() + noise(rng), b->y() + noise(rng));
    s.cur.keypoints.emplace_back(cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y())), 31.0f);
    s.cur.descriptors.push_back(e);
    s.cur.point_of_feature.push_back(id);
    s.cur.p_C.push_back(cur_map_scale * (T_cur_W * p));
    ++id;
  }
  return s;
}

void ExpectClose(const SE3& a, const SE3& b, double rad, double m) {
  EXPECT_LT(Eigen::AngleAxisd(a.rotation().inverse() * b.rotation()).angle(), rad);
  EXPECT_LT((a.translation() - b.translation()).norm(), m);
}

TEST(ConstraintBuilder, SequentialAndLoopConstraintsRecoverTheRelativePoseAndScale) {
  const Pair s = MakePair(0.5, 1);
  ConstraintOptions o;
  for (ConstraintKind kind : {ConstraintKind::kSequential, ConstraintKind::kLoop}) {
    const Constraint c = BuildConstraint(s.camera, s.cur, s.ref, kind, o);
    ASSERT_TRUE(c.verified) << ConstraintKindName(kind) << ": " << c.reason;
    EXPECT_EQ(c.from, 40);
    EXPECT_EQ(c.to, 3);
    EXPECT_GT(c.inliers, 200);
    EXPECT_LT(c.inliers, 260);  // the planted outliers are out
    ExpectClose(c.T_to_from, s.T_ref_cur, 0.005, 0.01);
    ASSERT_TRUE(c.scale_known);
    EXPECT_NEAR(c.scale, 2.0, 0.02);  // current map units -> reference map units
    EXPECT_LT(c.rmse_px, 1.5);
    ASSERT_EQ(static_cast<int>(c.inlier_features.size()), c.inliers);
    for (const auto& [f_cur, f_ref] : c.inlier_features) {
      EXPECT_EQ(s.cur.point_of_feature[f_cur], s.ref.point_of_feature[f_ref]);  // the same scene point
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(c.information);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);  // every direction of the pose is observed
  }
}

TEST(ConstraintBuilder, UnrelatedKeyframesAreNotVerified) {
  const Pair a = MakePair(1.0, 2), b = MakePair(1.0, 3);
  const Constraint c = BuildConstraint(a.camera, a.cur, b.ref, ConstraintKind::kLoop, ConstraintOptions{});
  EXPECT_FALSE(c.verified);
  EXPECT_FALSE(c.reason.empty());
}

// A reference keyframe that holds 15 of the place's points (the last keyframe before a loss) and
// a neighbour 0.3 m to its side that holds the rest: against the keyframe alone the loop has too
// few matches; against its local map it is verified, with the right pose.
TEST(ConstraintBuilder, ALoopAgainstTheReferencesLocalMapHasThePointsItsNeighboursHold) {
  Pair s = MakePair(1.0, 11);
  auto neighbour = std::make_shared<KeyframeView>();
  neighbour->id = s.ref.id + 1;
  const SE3 T_n_ref(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY())), Eigen::Vector3d(0.3, 0, 0));
  s.ref.T_C_W = SE3();
  neighbour->T_C_W = T_n_ref * s.ref.T_C_W;
  KeyframeView own = s.ref;
  for (size_t i = 15; i < own.point_of_feature.size(); ++i) {
    neighbour->keypoints.push_back(s.ref.keypoints[i]);  // (pixels are not used for the reference's points)
    neighbour->descriptors.push_back(s.ref.descriptors.row(static_cast<int>(i)));
    neighbour->point_of_feature.push_back(s.ref.point_of_feature[i]);
    neighbour->p_C.push_back(T_n_ref * s.ref.p_C[i]);
    own.point_of_feature[i] = -1;  // a feature without a point
  }
  neighbour->point_of_feature.push_back(s.ref.point_of_feature[0]);  // seen by both: kept once
  neighbour->p_C.push_back(T_n_ref * s.ref.p_C[0]);
  neighbour->keypoints.push_back(s.ref.keypoints[0]);
  neighbour->descriptors.push_back(s.ref.descriptors.row(0));
  auto elsewhere = std::make_shared<KeyframeView>(*neighbour);
  elsewhere->segment = 5;  // another map's keyframe: not part of the local map

  const Constraint alone = BuildConstraint(s.camera, s.cur, own, ConstraintKind::kLoop, ConstraintOptions{});
  EXPECT_FALSE(alone.verified) << alone.reason;
  const KeyframeView local = WithNeighbourPoints(own, {neighbour, elsewhere});
  ASSERT_EQ(local.point_of_feature.size(), own.point_of_feature.size() + (s.ref.point_of_feature.size() - 15));
  for (size_t i = 0; i < own.point_of_feature.size(); ++i)
    EXPECT_EQ(local.point_of_feature[i], own.point_of_feature[i]);
  EXPECT_LT((local.p_C.back() - s.ref.p_C.back()).norm(), 1e-9);  // back in the reference's frame
  const Constraint c = BuildConstraint(s.camera, s.cur, local, ConstraintKind::kLoop, ConstraintOptions{});
  ASSERT_TRUE(c.verified) << c.reason;
  EXPECT_GT(c.inliers, 100);
  ExpectClose(c.T_to_from, s.T_ref_cur, 0.01, 0.02);
}

TEST(ConstraintBuilder, SerialAndParallelBuildsGiveTheSameConstraints) {
  const Pair s = MakePair(1.0, 4);
  std::vector<std::shared_ptr<const KeyframeView>> refs;
  for (int i = 0; i < 4; ++i) {
    Pair other = MakePair(1.0, 4);  // same scene, the reference's points in another order
    KeyframeView r = other.ref;
    r.id = 10 + i;
    std::vector<int> order(r.keypoints.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
    std::shuffle(order.begin(), order.end(), std::mt19937_64(i));
    KeyframeView shuffled = r;
    shuffled.descriptors = cv::Mat(0, 32, CV_8U);
    for (size_t k = 0; k < order.size(); ++k) {
      shuffled.keypoints[k] = r.keypoints[order[k]];
      shuffled.descriptors.push_back(r.descriptors.row(order[k]));
      shuffled.point_of_feature[k] = r.point_of_feature[order[k]];
      shuffled.p_C[k] = r.p_C[order[k]];
    }
    refs.push_back(std::make_shared<const KeyframeView>(shuffled));
  }
  const auto serial = BuildConstraints(s.camera, s.cur, refs, true, ConstraintOptions{}, false);
  const auto parallel = BuildConstraints(s.camera, s.cur, refs, true, ConstraintOptions{}, true);
  ASSERT_EQ(serial.size(), 4u);
  ASSERT_EQ(parallel.size(), 4u);
  EXPECT_EQ(serial[0].kind, ConstraintKind::kSequential);
  EXPECT_EQ(serial[1].kind, ConstraintKind::kLoop);
  for (size_t i = 0; i < serial.size(); ++i) {
    EXPECT_TRUE(serial[i].verified) << serial[i].reason;
    EXPECT_EQ(serial[i].to, parallel[i].to);
    EXPECT_EQ(serial[i].inliers, parallel[i].inliers);
    EXPECT_EQ(serial[i].T_to_from.Matrix(), parallel[i].T_to_from.Matrix());
    EXPECT_EQ(serial[i].information, parallel[i].information);
  }
}

}  // namespace
}  // namespace tenax
