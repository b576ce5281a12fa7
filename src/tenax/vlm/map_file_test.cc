#include "tenax/vlm/map_file.h"

#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

namespace tenax {
namespace {

VisualMap SmallMap() {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VisualMap m;
  m.camera = PinholeCamera::FromFovY(640, 480, 0.9);
  m.camera.distortion = {0.01, -0.02, 0.0, 0.0, 0.001};
  m.vocabulary_checksum = 0xdeadbeef;
  m.vocabulary_words = 10000;
  m.metric = true;
  m.submaps = {0, 3};
  for (int p = 0; p < 30; ++p)
    m.points.push_back({100 + p, p < 20 ? 0 : 3, Eigen::Vector3d(u(rng), u(rng), 2 + u(rng))});
  for (int k = 0; k < 4; ++k) {
    VisualMapKeyframe kf;
    kf.id = 10 + k;
    kf.submap = k < 3 ? 0 : 3;
    kf.t = 0.5 * k;
    kf.S_M_K = Sim3(Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * k, Eigen::Vector3d::UnitY())),
                    Eigen::Vector3d(k, 0, 0.1), 1.0 + 0.1 * k);
    for (int f = 0; f < 25; ++f) {
      kf.keypoints.emplace_back(cv::Point2f(10.5f * f, 7.25f * f), 31.0f, 12.5f * f, 0.0f, f % 4);
      kf.point_of_feature.push_back(f % 3 == 0 ? -1 : 100 + (kf.submap == 0 ? f % 20 : 20 + f % 10));
    }
    kf.descriptors.create(25, 32, CV_8U);
    cv::randu(kf.descriptors, 0, 256);
    if (k != 2) kf.T_W_C_truth = SE3(Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5), Eigen::Vector3d(1, 2, 0.35 * k));
    m.keyframes.push_back(kf);
  }
  VisualMapEdge e;
  e.i = 10, e.j = 11;
  e.S_i_j = Sim3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.3, 0, 0), 1.01);
  e.information = Matrix7d::Identity() * 4.0;
  e.information(0, 3) = e.information(3, 0) = 0.5;
  m.edges.push_back(e);
  e.i = 10, e.j = 13, e.loop = true, e.switched_off = true;
  m.edges.push_back(e);
  return m;
}

std::filesystem::path TempDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("tenax_map_file_test_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

TEST(MapFile, RoundTrip) {
  const VisualMap m = SmallMap();
  const auto path = TempDir("roundtrip") / "map.tnx";
  ASSERT_TRUE(SaveVisualMap(m, path));
  const Result<VisualMap> back = LoadVisualMap(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->camera.width, 640);
  EXPECT_DOUBLE_EQ(back->camera.fx, m.camera.fx);
  EXPECT_DOUBLE_EQ(back->camera.distortion[4], 0.001);
  EXPECT_EQ(back->vocabulary_checksum, 0xdeadbeefu);
  EXPECT_EQ(back->vocabulary_words, 10000);
  EXPECT_TRUE(back->metric);
  EXPECT_EQ(back->submaps, m.submaps);
  ASSERT_EQ(back->keyframes.size(), m.keyframes.size());
  for (size_t k = 0; k < m.keyframes.size(); ++k) {
    const auto &a = m.keyframes[k], &b = back->keyframes[k];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.submap, b.submap);
    EXPECT_DOUBLE_EQ(a.t, b.t);
    EXPECT_TRUE(a.S_M_K.Matrix().isApprox(b.S_M_K.Matrix(), 1e-12));
    ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
    for (size_t f = 0; f < a.keypoints.size(); ++f) {
      EXPECT_EQ(a.keypoints[f].pt, b.keypoints[f].pt);
      EXPECT_EQ(a.keypoints[f].octave, b.keypoints[f].octave);
      EXPECT_FLOAT_EQ(a.keypoints[f].angle, b.keypoints[f].angle);
    }
    EXPECT_EQ(cv::norm(a.descriptors, b.descriptors, cv::NORM_HAMMING), 0.0);
    EXPECT_EQ(a.point_of_feature, b.point_of_feature);
    ASSERT_EQ(a.T_W_C_truth.has_value(), b.T_W_C_truth.has_value());
    if (a.T_W_C_truth) {
      EXPECT_TRUE(a.T_W_C_truth->Matrix().isApprox(b.T_W_C_truth->Matrix(), 1e-12));
    }
  }
  ASSERT_EQ(back->points.size(), m.points.size());
  EXPECT_EQ(back->points[7].p_M, m.points[7].p_M);
  EXPECT_EQ(back->points[25].submap, 3);
  ASSERT_EQ(back->edges.size(), 2u);
  EXPECT_TRUE(back->edges[1].loop);
  EXPECT_TRUE(back->edges[1].switched_off);
  EXPECT_EQ(back->edges[0].information, m.edges[0].information);
  EXPECT_DOUBLE_EQ(back->edges[0].S_i_j.scale(), 1.01);
  // Saved again, byte for byte the same.
  EXPECT_EQ(SerializeVisualMap(*back), SerializeVisualMap(m));
}

TEST(MapFile, ErrorsNameTheFileAndTheProblem) {
  const std::string good = SerializeVisualMap(SmallMap());
  auto error = [](const std::string& bytes) {
    const auto r = DeserializeVisualMap(bytes, "x/map.tnx");
    return r ? std::string("loaded") : r.error().message;
  };
  // Truncated: anywhere in the payload, and inside the header.
  EXPECT_NE(error(good.substr(0, good.size() - 100)).find("x/map.tnx: truncated map"), std::string::npos);
  EXPECT_NE(error(good.substr(0, 12)).find("truncated map"), std::string::npos);
  EXPECT_NE(error(good + "zz").find("unexpected bytes"), std::string::npos);
  // Corrupted: one payload byte flipped.
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  EXPECT_NE(error(flipped).find("checksum mismatch"), std::string::npos);
  // A newer format.
  std::string newer = good;
  newer[8] = static_cast<char>(kMapFormatVersion + 1);
  EXPECT_NE(error(newer).find("version 2 is newer than this program's (1)"), std::string::npos);
  EXPECT_NE(error("PK\x03\x04 not a map").find("not a tenax map"), std::string::npos);
  EXPECT_NE(error("").find("not a tenax map"), std::string::npos);
  const auto missing = LoadVisualMap("/nonexistent/map.tnx");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/map.tnx: cannot open"), std::string::npos);
}

// Well-formed bytes that say something impossible are refused too (a bug in a writer).
TEST(MapFile, RefusesDanglingReferences) {
  VisualMap m = SmallMap();
  m.keyframes[1].point_of_feature[1] = 999;
  auto r = DeserializeVisualMap(SerializeVisualMap(m), "m.tnx");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("keyframe 1: a feature refers to point 999"), std::string::npos);
  m = SmallMap();
  m.keyframes[0].submap = 7;
  r = DeserializeVisualMap(SerializeVisualMap(m), "m.tnx");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("submap 7 is not in the map"), std::string::npos);
  m = SmallMap();
  m.edges[0].j = 55;
  r = DeserializeVisualMap(SerializeVisualMap(m), "m.tnx");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("keyframe 55 is not in the map"), std::string::npos);
}

// A failed save leaves the previous map as it was.
TEST(MapFile, FailedSaveKeepsTheOldMap) {
  const auto dir = TempDir("atomic");
  const auto path = dir / "map.tnx";
  ASSERT_TRUE(SaveVisualMap(SmallMap(), path));
  const auto before = std::filesystem::file_size(path);
  EXPECT_FALSE(SaveVisualMap(SmallMap(), dir / "missing_folder" / "map.tnx"));
  VisualMap other = SmallMap();
  other.edges.pop_back();
  other.keyframes.pop_back();
  ASSERT_TRUE(SaveVisualMap(other, path));
  EXPECT_LT(std::filesystem::file_size(path), before);
  EXPECT_TRUE(LoadVisualMap(path));
  for (const auto& e : std::filesystem::directory_iterator(dir)) EXPECT_EQ(e.path().filename(), "map.tnx");
}

}  // namespace
}  // namespace tenax
