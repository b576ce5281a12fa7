#include "tenax/explore/map_grading.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace tenax {
namespace {

// A level camera at (x, y) looking along heading ψ (map = world, z up; OpenCV camera axes).
Sim3 LevelCamera(double x, double y, double heading) {
  Eigen::Matrix3d R;
  R.col(2) = Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(0) = R.col(1).cross(R.col(2));
  return Sim3(Eigen::Quaterniond(R), Eigen::Vector3d(x, y, 0.35), 1.0);
}

// A saved map of a 3 × 3 m room: a first pass row by row, each keyframe sharing its points with
// the 7 before it (new space), then, when `turn_in_cells`, a turn on the spot in every cell with
// all those keyframes seeing one set of points (a place mapped before: many covisible).
VisualMap RoomMap(bool turn_in_cells) {
  VisualMap map;
  map.metric = true;
  map.submaps = {0};
  auto add = [&](double x, double y, double heading, std::vector<int> points) {
    VisualMapKeyframe k;
    k.id = static_cast<int>(map.keyframes.size());
    k.t = k.id;
    k.S_M_K = LevelCamera(x, y, heading);
    k.point_of_feature = std::move(points);
    map.keyframes.push_back(std::move(k));
  };
  for (int row = 0; row < 3; ++row) {
    for (int i = 0; i < 15; ++i) {
      const int r = row * 15 + i;
      std::vector<int> points;
      for (int p = 2 * r; p < 2 * r + 30; ++p) points.push_back(p);
      add(row % 2 == 0 ? 0.1 + 0.2 * i : 2.9 - 0.2 * i, row + 0.5, row % 2 == 0 ? 0.0 : std::numbers::pi, points);
    }
  }
  if (turn_in_cells) {
    std::vector<int> common;
    for (int p = 10000; p < 10020; ++p) common.push_back(p);
    for (int ix = 0; ix < 3; ++ix)
      for (int iy = 0; iy < 3; ++iy)
        for (int k = 0; k < 18; ++k)
          add(ix + 0.5, iy + 0.5, -std::numbers::pi + 1e-6 + k * 20.0 * std::numbers::pi / 180.0, common);
  }
  return map;
}

TEST(MapGrading, AMapTurnedInEverywhereWouldHaveStopped) {
  const auto out = std::filesystem::temp_directory_path() / "tenax_map_grading_complete";
  std::filesystem::remove_all(out);
  auto m = GradeMap(RoomMap(true), MapGradingOptions{}, out);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_FALSE((*m)["completeness_coarse_at_s"].is_null());
  ASSERT_FALSE((*m)["completeness_would_stop_at_s"].is_null());
  // Not before the first pass ended (45 keyframes, 1 s apart): a first pass is sparse.
  EXPECT_GT((*m)["completeness_would_stop_at_s"].get<double>(), 45.0);
  EXPECT_TRUE((*m)["completeness_final_fine_holds"].get<bool>()) << (*m)["completeness_reason"];
  EXPECT_EQ((*m)["completeness_cells_scored"].get<int>(), 9);
  EXPECT_EQ((*m)["keyframes"].get<int>(), 45 + 9 * 18);
  EXPECT_TRUE(std::filesystem::exists(out / "metrics.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "plots" / "completeness_grid.png"));
}

TEST(MapGrading, AFirstPassAloneIsNotComplete) {
  const auto out = std::filesystem::temp_directory_path() / "tenax_map_grading_first_pass";
  auto m = GradeMap(RoomMap(false), MapGradingOptions{}, out);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_TRUE((*m)["completeness_coarse_at_s"].is_null());  // 7 covisible older keyframes each: sparse
  EXPECT_TRUE((*m)["completeness_would_stop_at_s"].is_null());
  EXPECT_FALSE((*m)["completeness_final_fine_holds"].get<bool>());
}

TEST(MapGrading, AnEmptyMapOrBadOptionsAreErrors) {
  const auto out = std::filesystem::temp_directory_path() / "tenax_map_grading_bad";
  EXPECT_FALSE(GradeMap(VisualMap{}, MapGradingOptions{}, out));
  MapGradingOptions o;
  o.completeness.distribution.cell_size = 0.0;
  auto m = GradeMap(RoomMap(true), o, out);
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("cell_size"), std::string::npos);
}

// Queries counted by the completeness of their cell: a room crossed row by row in one direction,
// then turned in only in its first column. The map's frame is the world's turned by 90° and
// shifted; a query's true position is taken back into it through the keyframes' true poses.
TEST(MapGrading, QueriesAreCountedByTheirCellsCompleteness) {
  VisualMap map = RoomMap(false);
  for (int iy = 0; iy < 3; ++iy) {
    for (int k = 0; k < 18; ++k) {
      VisualMapKeyframe kf;
      kf.id = static_cast<int>(map.keyframes.size());
      kf.t = kf.id;
      kf.S_M_K = LevelCamera(0.5, iy + 0.5, -std::numbers::pi + 1e-6 + k * 20.0 * std::numbers::pi / 180.0);
      map.keyframes.push_back(std::move(kf));
    }
  }
  const SE3 T_W_M(Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ())),
                  Eigen::Vector3d(4.0, -1.0, 0.0));
  for (VisualMapKeyframe& kf : map.keyframes) kf.T_W_C_truth = T_W_M * kf.S_M_K.Rigid();
  const auto out = std::filesystem::temp_directory_path() / "tenax_map_grading_reloc";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out / "reloc");
  {
    std::ofstream jsonl(out / "reloc" / "relocalization.jsonl");
    auto query = [&](double x_M, double y_M, bool near, double error_m) {
      const Eigen::Vector3d p = T_W_M * Eigen::Vector3d(x_M, y_M, 0.35);
      nlohmann::json j = {{"t", 0.0}, {"localized", error_m >= 0}, {"near", near}, {"truth_W", {p.x(), p.y(), p.z()}}};
      if (error_m >= 0) j["error_m"] = error_m;
      jsonl << j.dump() << "\n";
    };
    query(0.4, 1.6, true, 0.1);   // turned-in cell, located
    query(0.6, 2.2, true, 0.2);   // turned-in cell, located
    query(0.5, 0.5, false, 0.9);  // turned-in cell, placed 0.9 m off: a failure
    query(2.5, 0.5, true, -1);    // a cell crossed once, not located
    query(1.5, 2.5, false, 0.3);  // a cell crossed once, located
    query(7.0, 7.0, false, -1);   // outside the grid
    jsonl << R"({"t": 1.0, "localized": false})"
          << "\n";  // no ground truth: left out
  }
  MapGradingOptions o;
  o.relocalization = out / "reloc";
  auto m = GradeMap(map, o, out);
  ASSERT_TRUE(m) << m.error().message;
  const nlohmann::json& r = (*m)["reloc_by_cell"];
  EXPECT_EQ(r["complete"]["queries"].get<int>(), 3);
  EXPECT_NEAR(r["complete"]["success_rate"].get<double>(), 2.0 / 3.0, 1e-12);
  EXPECT_EQ(r["complete"]["near_queries"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(r["complete"]["success_rate_near"].get<double>(), 1.0);
  EXPECT_EQ(r["low"]["queries"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(r["low"]["success_rate"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(r["low"]["success_rate_near"].get<double>(), 0.0);
  EXPECT_EQ(r["unscored"]["queries"].get<int>(), 1);
  EXPECT_TRUE(r["unscored"]["success_rate_near"].is_null());
  EXPECT_TRUE(std::filesystem::exists(out / "plots" / "queries_on_grid.png"));

  std::ofstream(out / "reloc" / "relocalization.jsonl", std::ios::app) << "{not json\n";
  auto bad = GradeMap(map, o, out);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("relocalization.jsonl:8"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace tenax
