#include "tenax/vlm/two_view.h"

#include <random>

#include <gtest/gtest.h>

namespace tenax {
namespace {

struct Scene {
  std::vector<Eigen::Vector2d> x0, x1;
  std::vector<Eigen::Vector3d> p_C0;
};

// Points seen by two cameras; C1 = T_C1_C0 * C0. Planar: all on the floor plane y = 1 (OpenCV
// axes: y down) in C0.
Scene MakeScene(const SE3& T_C1_C0, bool planar, double noise_px, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, noise_px / 500.0);
  Scene s;
  while (s.x0.size() < 300) {
    Eigen::Vector3d p = planar ? Eigen::Vector3d(2.0 * u(rng), 1.0, 3.0 + 2.0 * u(rng))
                               : Eigen::Vector3d(2.0 * u(rng), u(rng), 4.0 + 2.0 * u(rng));
    const Eigen::Vector3d q = T_C1_C0 * p;
    if (p.z() < 0.5 || q.z() < 0.5) continue;
    const Eigen::Vector2d a = p.head<2>() / p.z(), b = q.head<2>() / q.z();
    if (a.cwiseAbs().maxCoeff() > 0.6 || b.cwiseAbs().maxCoeff() > 0.6) continue;
    s.x0.push_back(a + Eigen::Vector2d(n(rng), n(rng)));
    s.x1.push_back(b + Eigen::Vector2d(n(rng), n(rng)));
    s.p_C0.push_back(p);
  }
  return s;
}

void ExpectPose(const SE3& expected, const SE3& got) {
  EXPECT_LT(Eigen::AngleAxisd(expected.rotation().inverse() * got.rotation()).angle(), 0.01);
  EXPECT_GT(expected.translation().normalized().dot(got.translation().normalized()), 0.995);
  EXPECT_NEAR(got.translation().norm(), 1.0, 1e-9);
}

TEST(TwoView, GeneralSceneRecoversPoseAndStructureUpToScale) {
  const SE3 T_C1_C0(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY())), Eigen::Vector3d(-0.4, 0.02, -0.1));
  const Scene s = MakeScene(T_C1_C0, false, 0.5, 1);
  auto r = InitializeTwoView(s.x0, s.x1, TwoViewOptions{});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_FALSE(r->used_homography);
  ExpectPose(T_C1_C0, r->T_C1_C0);
  EXPECT_GT(r->triangulated, 250);
  const double scale = T_C1_C0.translation().norm();  // true baseline / unit baseline
  double err = 0;
  int n = 0;
  for (size_t i = 0; i < s.p_C0.size(); ++i) {
    if (!r->good[i]) continue;
    err += (r->points_C0[i] * scale - s.p_C0[i]).norm() / s.p_C0[i].norm();
    ++n;
  }
  EXPECT_LT(err / n, 0.05);  // depth noise at 4-6 m over a 0.4 m baseline is about 1-3 %
}

TEST(TwoView, APureFloorIsAmbiguousAndRefusedAFloorWithObstaclesIsNot) {
  // A homography of a plane decomposes into two poses that both see every point in front: a view
  // of nothing but floor is refused (more motion or structure is awaited).
  const SE3 T_C1_C0(Eigen::Quaterniond(Eigen::AngleAxisd(-0.08, Eigen::Vector3d::UnitY())), Eigen::Vector3d(0.3, 0.0, -0.3));
  const Scene floor = MakeScene(T_C1_C0, true, 0.5, 2);
  auto r = InitializeTwoView(floor.x0, floor.x1, TwoViewOptions{});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("ambiguous"), std::string::npos) << r.error().message;
  // Floor and obstacles together: one answer.
  const Scene things = MakeScene(T_C1_C0, false, 0.5, 3);
  Scene mixed = floor;
  mixed.x0.insert(mixed.x0.end(), things.x0.begin(), things.x0.begin() + 100);
  mixed.x1.insert(mixed.x1.end(), things.x1.begin(), things.x1.begin() + 100);
  auto m = InitializeTwoView(mixed.x0, mixed.x1, TwoViewOptions{});
  ASSERT_TRUE(m) << m.error().message;
  ExpectPose(T_C1_C0, m->T_C1_C0);
}

TEST(TwoView, TooLittleParallaxOrTooFewPointsIsRefused) {
  const SE3 tiny(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.002, 0, 0));
  const Scene s = MakeScene(tiny, false, 0.3, 3);
  auto r = InitializeTwoView(s.x0, s.x1, TwoViewOptions{});
  EXPECT_FALSE(r);
  auto few = InitializeTwoView({s.x0.begin(), s.x0.begin() + 10}, {s.x1.begin(), s.x1.begin() + 10}, TwoViewOptions{});
  ASSERT_FALSE(few);
  EXPECT_NE(few.error().message.find("10 matches"), std::string::npos);
}

// A camera that only turned (0.2 rad about its y axis): a homography fits, but no better than a
// rotation once its 5 extra parameters are paid for (GRIC), so nothing is triangulated from
// noise. (Here the parallax test would refuse it too; FrontEnd.AFastTurnAboutTheCameraBeginsNoMap
// is a turn where only GRIC does.) The same turn with a short baseline (0.15 m at 4-6 m) is a map:
// GRIC chooses the model whose residuals the baseline lowers. Tracks' noise 0.5 and 1 px.
TEST(TwoView, APureRotationIsRefusedByGricAShortBaselineIsNot) {
  const Eigen::Quaterniond R(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  for (const double noise_px : {0.5, 1.0}) {
    const Scene turn = MakeScene(SE3(R, Eigen::Vector3d::Zero()), false, noise_px, 3);
    auto refused = InitializeTwoView(turn.x0, turn.x1, TwoViewOptions{});
    ASSERT_FALSE(refused) << noise_px << " px";
    EXPECT_NE(refused.error().message.find("pure rotation"), std::string::npos) << refused.error().message;
    const Scene moved = MakeScene(SE3(R, Eigen::Vector3d(-0.15, 0.0, 0.0)), false, noise_px, 3);
    auto map = InitializeTwoView(moved.x0, moved.x1, TwoViewOptions{});
    ASSERT_TRUE(map) << noise_px << " px: " << map.error().message;
    EXPECT_LT(map->gric_e, map->gric_rotation);
  }
}

TEST(TwoView, DltTriangulatesExactly) {
  const SE3 T0, T1(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY())), Eigen::Vector3d(-1, 0, 0));
  const Eigen::Vector3d p(0.3, -0.2, 5.0);
  const Eigen::Vector3d a = T0 * p, b = T1 * p;
  const Eigen::Vector3d q = TriangulateDlt(T0, T1, a.head<2>() / a.z(), b.head<2>() / b.z());
  EXPECT_LT((q - p).norm(), 1e-9);
}

}  // namespace
}  // namespace tenax
