#include "tenax/explore/relocalization_runner.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tenax/common/atomic_file.h"
#include "tenax/common/event_log.h"
#include "tenax/common/progress.h"
#include "tenax/common/shipped_file.h"
#include "tenax/geometry/alignment.h"
#include "tenax/geometry/trajectory.h"
#include "tenax/report/png_file.h"
#include "tenax/vlm/map_file.h"

namespace tenax {
namespace {

double AngleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.inverse() * b).angle() * 180.0 / M_PI;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct QueryRecord {
  double t = 0.0;
  bool localized = false, scored = false, near = false;
  bool retrieved_near = false;            // place recognition proposed a keyframe near the query
  bool near_verified = false;             // diagnosis: verification against the near keyframes located it
  bool some_candidate_right = false;      // some verified candidate's pose was within success_m
  double error_m = 0.0, error_deg = 0.0;  // the submap placed locally
  double error_global_m = -1.0;           // the submap placed by all its keyframes (-1: not placed)
  Eigen::Vector3d truth = Eigen::Vector3d::Zero(), estimate = Eigen::Vector3d::Zero();
};

// The Sim(3) placing a submap in the world near p_M, from its keyframes nearest to p_M (estimated
// poses S_M_K, true poses T_W_K). Well posed on purpose: a robot turning on the spot leaves
// dozens of keyframes at one point, where an alignment of the centres has no scale, and a
// corridor leaves them on a line, without roll about it; so the neighbourhood grows until the
// true centres spread `min_spread_m` (standard deviation along their principal axis; or all are
// used), and each keyframe adds the points one metre (in world units) along its optical axis and
// its down axis, which fix the rotation.
std::optional<Sim3> PlaceLocally(const std::vector<Sim3>& S_M_K, const std::vector<SE3>& T_W_K,
                                 const Eigen::Vector3d& p_M, int nearest, double min_spread_m) {
  std::vector<std::pair<double, size_t>> by_distance;
  for (size_t i = 0; i < S_M_K.size(); ++i) by_distance.emplace_back((S_M_K[i].translation() - p_M).norm(), i);
  std::sort(by_distance.begin(), by_distance.end());
  auto spread = [&](size_t n) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < n; ++k) mean += T_W_K[by_distance[k].second].translation();
    mean /= static_cast<double>(n);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d d = T_W_K[by_distance[k].second].translation() - mean;
      cov += d * d.transpose();
    }
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov / n).eigenvalues();
    return std::sqrt(std::max(0.0, ev(2)));  // ascending: the largest
  };
  size_t n = std::min(by_distance.size(), static_cast<size_t>(std::max(3, nearest)));
  while (n < by_distance.size() && spread(n) < min_spread_m) n = std::min(by_distance.size(), n * 3 / 2 + 1);
  std::vector<Eigen::Vector3d> e, t;
  for (size_t k = 0; k < n; ++k) {
    e.push_back(S_M_K[by_distance[k].second].translation());
    t.push_back(T_W_K[by_distance[k].second].translation());
  }
  auto S = AlignUmeyama(e, t, true);
  if (!S) return std::nullopt;
  const double map_units_per_metre = 1.0 / S->scale();
  for (size_t k = 0; k < n; ++k) {
    const Sim3& S_k = S_M_K[by_distance[k].second];
    const SE3& T_k = T_W_K[by_distance[k].second];
    for (const Eigen::Vector3d axis : {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY()}) {
      e.push_back(S_k.translation() + S_k.rotation() * axis * map_units_per_metre);
      t.push_back(T_k.translation() + T_k.rotation() * axis);
    }
  }
  auto S_full = AlignUmeyama(e, t, true);
  if (!S_full) return *S;
  return *S_full;
}

cv::Mat DrawQueries(const VisualMap& map, const std::vector<QueryRecord>& q, double success_m,
                    const std::string& title) {
  std::vector<Eigen::Vector2d> kfs;
  for (const auto& k : map.keyframes) {
    if (k.T_W_C_truth) kfs.emplace_back(k.T_W_C_truth->translation().head<2>());
  }
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  auto grow = [&](const Eigen::Vector2d& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); };
  for (const auto& p : kfs) grow(p);
  for (const auto& r : q) {
    if (r.scored || !r.localized) grow(r.truth.head<2>());
  }
  if (lo.x() > hi.x()) lo.setZero(), hi.setOnes();
  const int size = 720, margin = 40;
  const double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-3});
  const double s = (size - 2 * margin) / span;
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(margin + (p.x() - lo.x()) * s),
                     static_cast<int>(size - margin - (p.y() - lo.y()) * s));
  };
  for (const auto& p : kfs) cv::circle(img, px(p), 2, cv::Scalar(170, 170, 170), cv::FILLED);
  for (const auto& r : q) {
    const cv::Scalar colour = !r.localized                        ? cv::Scalar(40, 40, 220)
                              : r.scored && r.error_m < success_m ? cv::Scalar(40, 170, 40)
                                                                  : cv::Scalar(0, 140, 255);
    cv::circle(img, px(r.truth.head<2>()), 5, colour, r.near ? cv::FILLED : 1, cv::LINE_AA);
    if (r.localized && r.scored) cv::line(img, px(r.truth.head<2>()), px(r.estimate.head<2>()), colour, 1, cv::LINE_AA);
  }
  cv::putText(img, title, {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "grey: map keyframes; filled: near the map; green ok, orange off, red failed", {10, size - 12},
              cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
  return img;
}

}  // namespace

Result<nlohmann::json> RunRelocalization(FrameSource& source, const RelocalizationRunOptions& o,
                                         const std::filesystem::path& out) {
  auto map = LoadVisualMap(o.map);
  if (!map) return map.error();
  const std::string vocabulary_path = FindShippedFile(o.vocabulary).string();
  auto vocabulary = Vocabulary::Load(vocabulary_path);
  if (!vocabulary) return vocabulary.error();
  auto shared_vocabulary = std::make_shared<const Vocabulary>(std::move(*vocabulary));
  // Per submap, its keyframes with truth: estimated poses (in M) and true poses, for placing the
  // submap in the world, as a whole and locally.
  std::map<int, std::vector<Sim3>> est_pose;
  std::map<int, std::vector<SE3>> true_pose;
  for (const auto& k : map->keyframes) {
    if (!k.T_W_C_truth) continue;
    est_pose[k.submap].push_back(k.S_M_K);
    true_pose[k.submap].push_back(*k.T_W_C_truth);
  }
  std::map<int, Sim3> S_W_M;
  nlohmann::json alignment_rmse = nlohmann::json::object();
  for (const auto& [submap, poses] : est_pose) {
    if (poses.size() < 3) continue;
    std::vector<Eigen::Vector3d> e, t;
    for (size_t i = 0; i < poses.size(); ++i) {
      e.push_back(poses[i].translation());
      t.push_back(true_pose.at(submap)[i].translation());
    }
    if (auto S = AlignUmeyama(e, t, true)) {
      S_W_M[submap] = *S;
      alignment_rmse[std::to_string(submap)] = AlignedRmse(e, t, *S);
    }
  }
  // The submap placed in the world by its keyframes nearest to p_M: the error of a located query
  // then measures the relocalisation, not the map's drift far away.
  auto place_locally = [&](int submap, const Eigen::Vector3d& p_M) -> std::optional<Sim3> {
    auto it = est_pose.find(submap);
    if (it == est_pose.end() || it->second.size() < 3) return std::nullopt;
    return PlaceLocally(it->second, true_pose.at(submap), p_M, o.local_keyframes, o.local_spread_m);
  };
  std::vector<std::pair<int, SE3>> keyframe_truth;
  for (const auto& k : map->keyframes) {
    if (k.T_W_C_truth) keyframe_truth.emplace_back(k.id, *k.T_W_C_truth);
  }
  auto relocalizer = Relocalizer::Create(std::move(*map), shared_vocabulary, o.relocalizer);
  if (!relocalizer) return Error{o.map.string() + ": " + relocalizer.error().message};
  const VisualMap& saved = (*relocalizer)->map();
  if (auto s = EnsureDirectory(out / "plots"); !s) return s.error();
  EventLog events;
  if (auto s = events.Open(out / "events.jsonl"); !s) return s.error();
  events.Write(0.0, "run_start",
               {{"command", "relocalize"},
                {"map", o.map.string()},
                {"dataset", o.dataset_name},
                {"map_keyframes", static_cast<int>(saved.keyframes.size())},
                {"submaps_placed", static_cast<int>(S_W_M.size())}});
  std::vector<QueryRecord> records;
  std::vector<double> times;
  std::string lines;
  Trajectory located;
  ProgressLine progress("relocalize", 5.0);
  cv::Mat gray;
  const int total = source.size();
  while (true) {
    auto next = source.Next();
    if (!next) return next.error();
    if (!*next) break;
    const Frame& f = **next;
    if (f.image.channels() == 3) {
      cv::cvtColor(f.image, gray, cv::COLOR_BGR2GRAY);
    } else {
      gray = f.image;
    }
    const RelocalizationResult r = (*relocalizer)->Locate(gray);
    times.push_back(r.ms);
    QueryRecord q;
    q.t = f.t;
    q.localized = r.localized;
    nlohmann::json j = {
        {"t", f.t}, {"localized", r.localized}, {"reason", r.reason}, {"candidates", r.candidates}, {"ms", r.ms}};
    nlohmann::json tried = nlohmann::json::array();
    bool some_candidate_right = false;
    for (const auto& c : r.tried) {
      // The pose a verified candidate gave, placed as the winner's is (below), against the truth.
      nlohmann::json error = nullptr;
      if (c.off_plane >= 0 && f.T_W_C && !f.gt_position_only) {
        if (auto S_local = place_locally(c.submap, c.S_M_C.translation())) {
          const double e = ((*S_local * c.S_M_C).translation() - f.T_W_C->translation()).norm();
          error = e;
          some_candidate_right = some_candidate_right || e < o.success_m;
        }
      }
      tried.push_back(
          {c.keyframe, c.score, c.matches, c.inliers, c.reason, c.off_plane, error, c.projected, c.rmse_px});
    }
    // [keyframe, place score, matches, inliers, why not verified, inliers off their plane, position error m,
    //  local-map observations projected, reprojection RMSE px]
    j["tried"] = tried;
    q.some_candidate_right = some_candidate_right;
    if (f.T_W_C && !f.gt_position_only) {
      q.truth = f.T_W_C->translation();
      j["truth_W"] = {q.truth.x(), q.truth.y(), q.truth.z()};
      std::vector<std::pair<double, int>> near_keyframes;  // (distance in near units, id)
      for (const auto& [id, k] : keyframe_truth) {
        const double d = (k.translation() - q.truth).norm(), a = AngleDeg(k.rotation(), f.T_W_C->rotation());
        if (d <= o.near_distance_m && a <= o.near_angle_deg) {
          near_keyframes.emplace_back(d / o.near_distance_m + a / o.near_angle_deg, id);
        }
      }
      std::sort(near_keyframes.begin(), near_keyframes.end());
      q.near = !near_keyframes.empty();
      j["near"] = q.near;
      if (q.near) {
        j["nearest_keyframe"] = near_keyframes.front().second;
        j["nearest_offset"] = near_keyframes.front().first;  // metres / near_distance_m + degrees / near_angle_deg
        for (const auto& c : r.tried) {
          for (const auto& [score, id] : near_keyframes) q.retrieved_near = q.retrieved_near || c.keyframe == id;
        }
        j["retrieved_near"] = q.retrieved_near;
      }
      if (q.near && o.diagnose_near) {
        std::vector<int> ids;
        for (size_t i = 0; i < near_keyframes.size() && static_cast<int>(i) < o.relocalizer.candidates; ++i) {
          ids.push_back(near_keyframes[i].second);
        }
        const RelocalizationResult d = (*relocalizer)->LocateAmong(gray, ids);
        nlohmann::json dt = nlohmann::json::array();
        for (const auto& c : d.tried) dt.push_back({c.keyframe, c.matches, c.inliers, c.reason});
        j["near_verification"] = {{"localized", d.localized}, {"reason", d.reason}, {"tried", dt}};
        if (d.localized) {
          if (auto S_local = place_locally(d.submap, d.S_M_C.translation())) {
            const double e = ((*S_local * d.S_M_C).translation() - q.truth).norm();
            j["near_verification"]["error_m"] = e;
            q.near_verified = e < o.success_m;
          }
        }
      }
    }
    if (!r.ambiguous_S_M_C.empty() && f.T_W_C && !f.gt_position_only) {
      nlohmann::json errors = nlohmann::json::array();  // winner's, rival's
      for (const Sim3& S_M_C : r.ambiguous_S_M_C) {
        const auto S_local = place_locally(r.submap, S_M_C.translation());
        errors.push_back(S_local ? nlohmann::json(((*S_local * S_M_C).translation() - q.truth).norm())
                                 : nlohmann::json(nullptr));
      }
      j["ambiguous_errors_m"] = errors;
    }
    if (r.localized) {
      j["submap"] = r.submap;
      j["keyframe"] = r.keyframe;
      j["inliers"] = r.inliers;
      j["off_plane"] = r.off_plane;
      const Eigen::Vector3d p_M = r.S_M_C.translation();
      j["position_M"] = {p_M.x(), p_M.y(), p_M.z()};
      if (auto it = S_W_M.find(r.submap); it != S_W_M.end()) {
        const Sim3 S_W_C = it->second * r.S_M_C;
        located.push_back({f.t, SE3(S_W_C.rotation(), S_W_C.translation())});
        if (f.T_W_C && !f.gt_position_only) {
          q.error_global_m = (S_W_C.translation() - q.truth).norm();
          j["error_global_m"] = q.error_global_m;
        }
      }
      if (auto S_local = place_locally(r.submap, p_M); S_local && f.T_W_C && !f.gt_position_only) {
        const Sim3 S_W_C = *S_local * r.S_M_C;
        q.estimate = S_W_C.translation();
        q.scored = true;
        q.error_m = (q.estimate - q.truth).norm();
        q.error_deg = AngleDeg(S_W_C.rotation(), f.T_W_C->rotation());
        j["error_m"] = q.error_m;
        j["error_deg"] = q.error_deg;
      }
      events.Write(f.t, "relocalized", j);
    } else {
      events.Write(f.t, "relocalization_failed", {{"reason", r.reason}});
    }
    records.push_back(q);
    lines += j.dump() + "\n";
    if (o.progress) progress.Update(cv::format("query %d/%d", static_cast<int>(records.size()), total));
  }
  int localized = 0, success = 0, strict = 0, near = 0, near_success = 0, near_strict = 0, scored = 0, global = 0;
  int retrieved_near = 0, near_verified = 0, some_right = 0, some_right_near = 0;
  std::vector<double> errors;
  for (const QueryRecord& q : records) {
    localized += q.localized;
    scored += q.scored;
    const bool ok = q.scored && q.error_m < o.success_m;
    const bool ok_strict = q.scored && q.error_m < o.strict_m && q.error_deg < o.strict_deg;
    success += ok;
    strict += ok_strict;
    near += q.near;
    near_success += q.near && ok;
    near_strict += q.near && ok_strict;
    retrieved_near += q.retrieved_near;
    near_verified += q.near_verified;
    some_right += q.some_candidate_right;
    some_right_near += q.near && q.some_candidate_right;
    if (q.scored) errors.push_back(q.error_m);
    global += q.error_global_m >= 0.0 && q.error_global_m < o.success_m;
  }
  const int n = static_cast<int>(records.size());
  auto rate = [](int a, int b) { return b > 0 ? nlohmann::json(static_cast<double>(a) / b) : nlohmann::json(nullptr); };
  if (o.progress)
    progress.Finish(cv::format("%d queries, %d localised, %d within %.1f m", n, localized, success, o.success_m));
  double sum_ms = 0.0;
  for (double t : times) sum_ms += t;
  const CameraUp& up = (*relocalizer)->camera_up();
  nlohmann::json m = {{"command", "relocalize"},
                      {"map", o.map.string()},
                      {"dataset", o.dataset_name},
                      {"map_keyframes", static_cast<int>(saved.keyframes.size())},
                      {"map_submaps", static_cast<int>(saved.submaps.size())},
                      {"submaps_placed", static_cast<int>(S_W_M.size())},
                      {"submap_alignment_rmse_m", alignment_rmse},
                      {"ground_robot_prior", (*relocalizer)->uses_ground_robot_prior()},
                      {"min_inliers", o.relocalizer.planar_min_inliers},
                      {"min_off_plane_inliers", o.relocalizer.min_off_plane_inliers},
                      {"prefer_off_plane_inliers", o.relocalizer.prefer_off_plane_inliers},
                      {"projection_rounds", o.relocalizer.constraints.projection_rounds},
                      {"camera_up",
                       {{"up_C", {up.up_C.x(), up.up_C.y(), up.up_C.z()}},
                        {"planar", up.planar},
                        {"turns", up.turns},
                        {"axis_deviation_deg", up.axis_deviation_deg},
                        {"elevation_deg", up.elevation_deg}}},
                      {"queries", n},
                      {"localized", localized},
                      {"localized_rate", rate(localized, n)},
                      {"queries_scored", scored},
                      {"success_rate", rate(success, n)},
                      {"precision", rate(success, scored)},
                      {"strict_success_rate", rate(strict, n)},
                      {"success_rate_global", rate(global, n)},
                      {"near_queries", near},
                      {"success_rate_near", rate(near_success, near)},
                      {"strict_success_rate_near", rate(near_strict, near)},
                      {"near_retrieval_rate", rate(retrieved_near, near)},
                      // Queries where some verified candidate (set aside, outvoted or refused as
                      // ambiguous included) was right: the most a better choice among them could reach.
                      {"some_candidate_right_rate", rate(some_right, n)},
                      {"some_candidate_right_rate_near", rate(some_right_near, near)},
                      {"success_m", o.success_m},
                      {"near_distance_m", o.near_distance_m},
                      {"near_angle_deg", o.near_angle_deg},
                      {"error_m_median", errors.empty() ? nlohmann::json(nullptr) : nlohmann::json(Median(errors))},
                      {"ms_mean", n > 0 ? sum_ms / n : 0.0},
                      {"ms_median", Median(times)}};
  if (o.diagnose_near) m["near_verified_rate"] = rate(near_verified, near);
  if (auto s = WriteFileAtomically(out / "relocalization.jsonl", lines); !s) return s.error();
  if (auto s = WriteTumTrajectory(out / "trajectory.txt", located); !s) return s.error();
  const cv::Mat plot = DrawQueries(saved, records, o.success_m,
                                   cv::format("%s: %d/%d within %.1f m (near the map: %d/%d)", o.dataset_name.c_str(),
                                              success, n, o.success_m, near_success, near));
  if (auto s = WritePng(out / "plots" / "queries.png", plot); !s) return s.error();
  events.Write(n, "run_end", {{"queries", n}, {"localized", localized}});
  if (auto s = WriteJsonAtomically(out / "metrics.json", m); !s) return s.error();
  return m;
}

}  // namespace tenax
