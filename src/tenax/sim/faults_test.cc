#include "tenax/sim/faults.h"

#include <gtest/gtest.h>

#include <fstream>

#include "tenax/sim/simulator.h"

namespace tenax {
namespace {

std::filesystem::path Write(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

TEST(FaultSchedule, ReadsTheDocumentedExample) {
  const auto p = Write("tenax_faults.yaml",
                       "faults: [{type: blackout, at: 20.0, duration: 1.0}, {type: blur, at: 30, duration: 0.5, strength: 15},\n"
                       "  {type: exposure, at: 40, duration: 2, gain: 0.3}, {type: drop, at: 50, duration: 0.5},\n"
                       "  {type: kidnap, at: 60, x: 1.0, y: -1.0, yaw: 1.57}]\n");
  auto s = FaultSchedule::Load(p);
  ASSERT_TRUE(s) << s.error().message;
  ASSERT_EQ(s->faults().size(), 5u);
  EXPECT_TRUE(s->Dropped(50.2));
  EXPECT_FALSE(s->Dropped(50.6));
  ASSERT_EQ(s->KidnapsBetween(59.9, 60.0).size(), 1u);
  EXPECT_DOUBLE_EQ(s->KidnapsBetween(59.9, 60.0)[0].yaw, 1.57);
  cv::Mat img(10, 10, CV_8UC3, cv::Scalar(100, 100, 100));
  EXPECT_EQ(s->ApplyToImage(20.5, &img), 1);
  EXPECT_EQ(cv::countNonZero(img.reshape(1)), 0);
  cv::Mat dim(10, 10, CV_8UC3, cv::Scalar(100, 100, 100));
  s->ApplyToImage(41.0, &dim);
  EXPECT_EQ(dim.at<cv::Vec3b>(5, 5)[0], 30);
  cv::Mat untouched(10, 10, CV_8UC3, cv::Scalar(100, 100, 100));
  EXPECT_EQ(s->ApplyToImage(10.0, &untouched), 0);
}

TEST(FaultSchedule, AKidnapIntoAnObstacleOrOffTheFloorIsAnErrorNamingTheLine) {
  WorldInfo room;
  room.file = "room.xml";
  Footprint floor;
  floor.half_x = 3;
  floor.half_y = 3;
  room.floors.push_back(floor);
  Footprint crate;
  crate.name = "crate";
  crate.x = 1.0;
  crate.y = -1.0;
  crate.half_x = crate.half_y = 0.3;
  room.obstacles.push_back(crate);
  const auto p = Write("tenax_faults_kidnap.yaml",
                       "faults:\n  - {type: kidnap, at: 10, to: spawn}\n  - {type: kidnap, at: 20, x: -1.0, y: 1.0}\n"
                       "  - {type: kidnap, at: 30, x: 1.0, y: -1.0}\n  - {type: kidnap, at: 40, x: 2.9, y: 0}\n");
  auto s = FaultSchedule::Load(p);
  ASSERT_TRUE(s) << s.error().message;
  const Status in_crate = s->CheckKidnapDestinations(room, 0.18);
  ASSERT_FALSE(in_crate);
  EXPECT_NE(in_crate.error().message.find("tenax_faults_kidnap.yaml:4: faults[2]"), std::string::npos)
      << in_crate.error().message;
  EXPECT_NE(in_crate.error().message.find("(1.00, -1.00)"), std::string::npos) << in_crate.error().message;
  EXPECT_NE(in_crate.error().message.find("inside obstacle 'crate'"), std::string::npos) << in_crate.error().message;
  room.obstacles.clear();
  const Status at_the_edge = s->CheckKidnapDestinations(room, 0.18);
  ASSERT_FALSE(at_the_edge);
  EXPECT_NE(at_the_edge.error().message.find(":5: faults[3]"), std::string::npos) << at_the_edge.error().message;
  EXPECT_NE(at_the_edge.error().message.find("off the floor"), std::string::npos) << at_the_edge.error().message;
  room.floors[0].half_x = 4;
  EXPECT_TRUE(s->CheckKidnapDestinations(room, 0.18));  // the spawn and the free destinations pass
}

TEST(FaultSchedule, SpinTakesTheWheelsAndTexturelessFadesTheContrast) {
  const auto p = Write("tenax_faults_spin.yaml",
                       "faults: [{type: spin, at: 5, duration: 1.5, rate: -3}, {type: textureless, at: 10, duration: "
                       "2, residual: 0.1}]\n");
  auto s = FaultSchedule::Load(p);
  ASSERT_TRUE(s) << s.error().message;
  ASSERT_TRUE(s->SpinRate(5.5));
  EXPECT_DOUBLE_EQ(*s->SpinRate(5.5), -3.0);
  EXPECT_FALSE(s->SpinRate(6.6));
  cv::Mat img(10, 10, CV_8UC3, cv::Scalar(100, 100, 100));
  img(cv::Rect(0, 0, 5, 10)).setTo(cv::Scalar(200, 200, 200));  // contrast 100 around the mean 150
  cv::Mat start = img.clone(), half = img.clone(), end = img.clone();
  EXPECT_EQ(s->ApplyToImage(10.0, &start), 1);
  s->ApplyToImage(11.0, &half);
  s->ApplyToImage(11.999, &end);
  EXPECT_EQ(start.at<cv::Vec3b>(0, 0)[0], 200);
  EXPECT_NEAR(half.at<cv::Vec3b>(0, 0)[0] - half.at<cv::Vec3b>(0, 9)[0], 55, 2);  // 1 - 0.5 * 0.9
  EXPECT_NEAR(end.at<cv::Vec3b>(0, 0)[0] - end.at<cv::Vec3b>(0, 9)[0], 10, 2);
  auto bad = FaultSchedule::Load(
      Write("tenax_faults_spin_bad.yaml", "faults:\n  - {type: spin, at: 1, duration: 1, rate: 0}\n"));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("rate"), std::string::npos) << bad.error().message;
}

TEST(FaultSchedule, UnknownTypeAndMissingFieldsAreErrorsWithLines) {
  auto s = FaultSchedule::Load(Write("tenax_faults_bad.yaml", "faults:\n  - {type: blackout, at: 1, duration: 1}\n  - {type: earthquake, at: 2}\n"));
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("tenax_faults_bad.yaml:3"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("earthquake"), std::string::npos);
  auto typo = FaultSchedule::Load(Write("tenax_faults_typo.yaml", "faults:\n  - {type: blur, at: 1, duration: 1, strenght: 3}\n"));
  ASSERT_FALSE(typo);
  EXPECT_NE(typo.error().message.find("strenght"), std::string::npos) << typo.error().message;
  auto no_at = FaultSchedule::Load(Write("tenax_faults_noat.yaml", "faults:\n  - {type: drop, duration: 1}\n"));
  ASSERT_FALSE(no_at);
}

}  // namespace
}  // namespace tenax
