// Matches along epipolar lines (epipolar_search.h) between two synthetic views with a known
// relative pose: every returned pair is a true one, a look-alike off the line is refused, and
// keypoints that are not free stay out.
#include <random>

#include <gtest/gtest.h>

#include "tenax/vlm/epipolar_search.h"

namespace tenax {
namespace {

constexpr double kFocal = 500.0;

struct Side {
  Features features;
  std::vector<Eigen::Vector2d> x;
  std::vector<std::uint8_t> free;
  std::vector<int> point;  // the scene point each keypoint is, -1 for a decoy
  EpipolarView View() const { return {&features, &x, &free}; }
};

void Add(Side* s, const Eigen::Vector2d& x, const cv::Mat& descriptor, int point) {
  s->features.keypoints.emplace_back(static_cast<float>(320 + kFocal * x.x()), static_cast<float>(240 + kFocal * x.y()),
                                     31.0f);
  s->features.descriptors.push_back(descriptor);
  s->x.push_back(x);
  s->free.push_back(1);
  s->point.push_back(point);
}

cv::Mat RandomDescriptor(std::mt19937* rng) {
  cv::Mat d(1, 32, CV_8U);
  for (int k = 0; k < 32; ++k) d.at<uchar>(0, k) = static_cast<uchar>((*rng)() & 0xff);
  return d;
}

cv::Mat WithFlippedBits(const cv::Mat& d, int bits, std::mt19937* rng) {
  cv::Mat out = d.clone();
  for (int k = 0; k < bits; ++k) {
    const int bit = static_cast<int>((*rng)() % 256);
    out.at<uchar>(0, bit / 8) ^= static_cast<uchar>(1 << (bit % 8));
  }
  return out;
}

// A sees 150 points 2–5 m ahead; B is 0.3 m to the right and turned 5° about y. B's
// descriptors are A's with 4 bits flipped. Decoy 0 in B carries point 0's descriptor exactly,
// 40 px across the line.
struct Scene {
  Side a, b;
  SE3 T_B_A;
};

Scene MakeScene() {
  Scene s;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), depth(2.0, 5.0);
  const SE3 T_A_B(Eigen::Quaterniond(Eigen::AngleAxisd(5.0 * M_PI / 180.0, Eigen::Vector3d::UnitY())),
                  Eigen::Vector3d(0.3, 0.0, 0.0));
  s.T_B_A = T_A_B.Inverse();
  for (int p = 0; s.a.point.size() < 150; ++p) {
    const double z = depth(rng);
    const Eigen::Vector3d p_A(0.5 * u(rng) * z, 0.4 * u(rng) * z, z);
    const Eigen::Vector3d p_B = s.T_B_A * p_A;
    if (p_B.z() <= 0 || std::abs(p_B.x() / p_B.z()) > 0.6 || std::abs(p_B.y() / p_B.z()) > 0.45) continue;
    const cv::Mat d = RandomDescriptor(&rng);
    Add(&s.a, p_A.head<2>() / p_A.z(), d, p);
    Add(&s.b, p_B.head<2>() / p_B.z(), WithFlippedBits(d, 4, &rng), p);
  }
  // The decoy: point 0's descriptor, moved across its epipolar line in B.
  const Eigen::Vector3d line = Hat(s.T_B_A.translation()) * s.T_B_A.R() * s.a.x[0].homogeneous();
  const Eigen::Vector2d normal = line.head<2>().normalized();
  Add(&s.b, s.b.x[0] + normal * 40.0 / kFocal, s.a.features.descriptors.row(0).clone(), -1);
  return s;
}

TEST(EpipolarSearch, ReturnsOnlyTrueMatchesAndRefusesALookAlikeOffTheLine) {
  const Scene s = MakeScene();
  const auto pairs = MatchAlongEpipolarLines(s.a.View(), s.b.View(), s.T_B_A, kFocal, 1.2f);
  int right = 0;
  bool point0 = false;
  for (const auto& [i, j] : pairs) {
    EXPECT_EQ(s.a.point[i], s.b.point[j]) << "keypoint " << i << " of A matched keypoint " << j << " of B";
    right += s.a.point[i] == s.b.point[j];
    point0 |= i == 0 && s.b.point[j] == 0;
  }
  // Points near B's epipole are left out on purpose; nearly all others are found.
  EXPECT_GE(right, 140);
  EXPECT_TRUE(point0) << "point 0 should match its true keypoint, not the exact look-alike off the line";
}

TEST(EpipolarSearch, LeavesKeypointsThatAreNotFreeOut) {
  Scene s = MakeScene();
  for (size_t i = 0; i < s.a.free.size(); i += 2) s.a.free[i] = 0;  // even keypoints of A taken
  for (size_t j = 1; j < s.b.free.size(); j += 4) s.b.free[j] = 0;  // some of B's taken
  const auto pairs = MatchAlongEpipolarLines(s.a.View(), s.b.View(), s.T_B_A, kFocal, 1.2f);
  EXPECT_FALSE(pairs.empty());
  for (const auto& [i, j] : pairs) {
    EXPECT_TRUE(s.a.free[i]);
    EXPECT_TRUE(s.b.free[j]);
  }
}

TEST(EpipolarSearch, GivesNothingWithoutABaseline) {
  const Scene s = MakeScene();
  const SE3 pure_rotation(s.T_B_A.rotation(), Eigen::Vector3d::Zero());
  EXPECT_TRUE(MatchAlongEpipolarLines(s.a.View(), s.b.View(), pure_rotation, kFocal, 1.2f).empty());
}

}  // namespace
}  // namespace tenax
