#include "tenax/geometry/trajectory.h"

#include <gtest/gtest.h>

#include <fstream>

namespace tenax {
namespace {

std::filesystem::path WriteText(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

TEST(TumTrajectory, WriteReadRoundTrip) {
  Trajectory traj;
  for (int i = 0; i < 5; ++i) {
    traj.push_back({1e9 + 0.1 * i, SE3(ExpSO3(Eigen::Vector3d(0.1 * i, -0.2, 0.3)), Eigen::Vector3d(i, 2.0 * i, -1))});
  }
  const auto path = std::filesystem::temp_directory_path() / "tenax_traj.txt";
  ASSERT_TRUE(WriteTumTrajectory(path, traj));
  const auto back = ReadTumTrajectory(path);
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->size(), traj.size());
  for (size_t i = 0; i < traj.size(); ++i) {
    EXPECT_NEAR((*back)[i].t, traj[i].t, 1e-9);
    EXPECT_LT(((*back)[i].T_W_X.translation() - traj[i].T_W_X.translation()).norm(), 1e-7);
    EXPECT_LT(LogSO3((*back)[i].T_W_X.rotation().conjugate() * traj[i].T_W_X.rotation()).norm(), 1e-7);
  }
}

TEST(TumTrajectory, MalformedLineNamesFileAndLine) {
  const auto p = WriteText("tenax_bad_traj.txt", "# c\n1.0 0 0 0 0 0 0 1\n2.0 0 0 zero 0 0 0 1\n");
  const auto r = ReadTumTrajectory(p);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("tenax_bad_traj.txt:3:"), std::string::npos) << r.error().message;
}

TEST(TumTrajectory, NonMonotonicTimestampIsAnError) {
  const auto p = WriteText("tenax_nonmono.txt", "2.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n");
  const auto r = ReadTumTrajectory(p);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("tenax_nonmono.txt:2:"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("not after"), std::string::npos);
}

TEST(TumTrajectory, PoseAtInterpolates) {
  Trajectory traj = {{0.0, SE3()}, {1.0, SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(2, 0, 0))}};
  const auto mid = PoseAt(traj, 0.25, 2.0);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->translation().x(), 0.5, 1e-12);
  EXPECT_FALSE(PoseAt(traj, 1.5, 2.0));
  EXPECT_FALSE(PoseAt(traj, 0.5, 0.5));  // gap too long
}

}  // namespace
}  // namespace tenax
