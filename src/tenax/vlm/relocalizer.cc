#include "tenax/vlm/relocalizer.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <set>

#include <opencv2/features2d.hpp>

#include <Eigen/Geometry>

#include "tenax/vlm/plane_support.h"

namespace tenax {

RelocalizerOptions::RelocalizerOptions() {
  constraints.seed_min_matches = 12;
  constraints.seed_min_inliers = 10;
}

bool RelocalizerOptions::Check(std::string* why) const {
  if (candidates < 1) return *why = "relocalizer.candidates must be >= 1", false;
  if (covisible_keyframes < 0) return *why = "relocalizer.covisible_keyframes must be >= 0", false;
  if (!(ambiguity_inlier_ratio >= 0.0 && ambiguity_inlier_ratio <= 1.0)) {
    return *why = "relocalizer.ambiguity_inlier_ratio must be in [0, 1]", false;
  }
  if (constraints.min_inliers < 4) return *why = "relocalizer.constraints.min_inliers must be >= 4", false;
  if (planar_min_inliers < 4) return *why = "relocalizer.planar_min_inliers must be >= 4", false;
  if (planar_neighbours < 1) return *why = "relocalizer.planar_neighbours must be >= 1", false;
  if (planar_pose.iterations < 1 || planar_pose.min_inliers < 2 || !(planar_pose.threshold_px > 0)) {
    return *why = "relocalizer.planar_pose needs iterations >= 1, min_inliers >= 2, threshold_px > 0", false;
  }
  if (min_off_plane_inliers < 0 || prefer_off_plane_inliers < 0 || !(plane_band > 0)) {
    return *why = "relocalizer.min_off_plane_inliers and prefer_off_plane_inliers must be >= 0, plane_band > 0", false;
  }
  if (constraints.projection_rounds < 1 || !(constraints.refined_radius_px > 0))
    return *why = "relocalizer.constraints.projection_rounds must be >= 1 and refined_radius_px > 0", false;
  if (!(max_tilt_deg > 0) || !(max_height > 0))
    return *why = "relocalizer.max_tilt_deg and max_height must be > 0", false;
  return true;
}

Result<std::unique_ptr<Relocalizer>> Relocalizer::Create(VisualMap map, std::shared_ptr<const Vocabulary> vocabulary,
                                                         RelocalizerOptions options) {
  std::string why;
  if (!options.Check(&why)) return Error{why};
  if (!vocabulary) return Error{"relocalisation needs the vocabulary the map was built with"};
  if (map.vocabulary_checksum != vocabulary->checksum()) {
    return Error{cv::format("the map was built with vocabulary %08x (%d words), not with this one (%08x, %d words)",
                            map.vocabulary_checksum, map.vocabulary_words, vocabulary->checksum(),
                            vocabulary->words())};
  }
  if (map.keyframes.empty()) return Error{"the map has no keyframes"};
  return std::unique_ptr<Relocalizer>(new Relocalizer(std::move(map), std::move(vocabulary), options));
}

Relocalizer::Relocalizer(VisualMap map, std::shared_ptr<const Vocabulary> vocabulary, RelocalizerOptions options)
    : map_(std::move(map)), vocabulary_(std::move(vocabulary)), o_(options) {
  std::unordered_map<int, const VisualMapPoint*> points;
  for (const VisualMapPoint& p : map_.points) points[p.id] = &p;
  std::unordered_map<int, std::vector<size_t>> seen_by;  // point -> keyframes
  views_.reserve(map_.keyframes.size());
  for (size_t i = 0; i < map_.keyframes.size(); ++i) {
    const VisualMapKeyframe& k = map_.keyframes[i];
    KeyframeView v;
    v.id = k.id;
    v.segment = k.submap;
    v.t = k.t;
    v.T_C_W = k.S_M_K.Inverse().Rigid();  // only the points below are used, in the camera's units
    v.keypoints = k.keypoints;
    v.descriptors = k.descriptors;
    v.point_of_feature = k.point_of_feature;
    v.p_C.assign(k.keypoints.size(), Eigen::Vector3d::Zero());
    const Sim3 S_K_M = k.S_M_K.Inverse();
    for (size_t f = 0; f < k.keypoints.size(); ++f) {
      auto it = k.point_of_feature[f] >= 0 ? points.find(k.point_of_feature[f]) : points.end();
      if (it == points.end() || it->second->submap != k.submap) {
        v.point_of_feature[f] = -1;
        continue;
      }
      v.p_C[f] = S_K_M * it->second->p_M;
      if (v.p_C[f].z() <= 0) {
        v.point_of_feature[f] = -1;
        continue;
      }
      seen_by[it->first].push_back(i);
    }
    index_[k.id] = i;
    database_.Add(k.id, vocabulary_->Transform(k.descriptors));
    views_.push_back(std::move(v));
  }
  median_depth_.assign(views_.size(), 1.0);
  for (size_t i = 0; i < views_.size(); ++i) {
    std::vector<double> z;
    for (size_t f = 0; f < views_[i].p_C.size(); ++f) {
      if (views_[i].point_of_feature[f] >= 0) z.push_back(views_[i].p_C[f].z());
    }
    if (!z.empty()) {
      std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
      median_depth_[i] = z[z.size() / 2];
    }
  }
  std::vector<Sim3> S_M_K;
  std::vector<int> submap;
  for (const VisualMapKeyframe& k : map_.keyframes) {
    S_M_K.push_back(k.S_M_K);
    submap.push_back(k.submap);
  }
  up_ = EstimateCameraUp(S_M_K, submap);
  covisible_.resize(views_.size());
  for (size_t i = 0; i < views_.size(); ++i) {
    std::map<size_t, int> shared;
    for (int p : views_[i].point_of_feature) {
      if (p < 0) continue;
      for (size_t j : seen_by[p]) {
        if (j != i) ++shared[j];
      }
    }
    std::vector<std::pair<int, size_t>> ranked;
    for (const auto& [j, n] : shared) ranked.emplace_back(-n, j);
    std::sort(ranked.begin(), ranked.end());
    for (size_t r = 0; r < ranked.size() && static_cast<int>(r) < o_.covisible_keyframes; ++r) {
      covisible_[i].push_back(ranked[r].second);
    }
  }
}

KeyframeView Relocalizer::LocalMap(size_t i) const {
  // The keyframe's points and those of its covisible keyframes (same submap), in its camera
  // frame: more points and more views of the place than one keyframe holds. With
  // every_observation a point seen by several of them comes with each one's descriptor (the
  // query's viewpoint may be closer to any of them), otherwise once, with the first one's.
  const KeyframeView& w = views_[i];
  if (covisible_[i].empty()) return w;
  KeyframeView local = w;
  std::set<int> have(w.point_of_feature.begin(), w.point_of_feature.end());
  std::vector<cv::Mat> rows = {w.descriptors};
  const Sim3 S_W_M = map_.keyframes[i].S_M_K.Inverse();
  for (size_t j : covisible_[i]) {
    const KeyframeView& v = views_[j];
    const Sim3 S_W_V = S_W_M * map_.keyframes[j].S_M_K;
    for (size_t k = 0; k < v.keypoints.size(); ++k) {
      const int p = v.point_of_feature[k];
      if (p < 0) continue;
      if (!have.insert(p).second && !o_.every_observation) continue;
      const Eigen::Vector3d p_W = S_W_V * v.p_C[k];
      if (p_W.z() <= 0) continue;
      local.keypoints.push_back(v.keypoints[k]);
      rows.push_back(v.descriptors.row(static_cast<int>(k)));
      local.point_of_feature.push_back(p);
      local.p_C.push_back(p_W);
    }
  }
  cv::vconcat(rows, local.descriptors);
  return local;
}

Constraint Relocalizer::VerifyPlanar(const KeyframeView& query, const std::vector<Eigen::Vector2d>& x_query,
                                     const KeyframeView& local, size_t i) const {
  Constraint c;
  c.kind = ConstraintKind::kLoop;
  c.from = query.id;
  c.to = local.id;
  std::vector<int> rows;
  for (size_t r = 0; r < local.point_of_feature.size(); ++r) {
    if (local.point_of_feature[r] >= 0) rows.push_back(static_cast<int>(r));
  }
  if (static_cast<int>(rows.size()) < o_.planar_pose.min_inliers || query.descriptors.empty()) {
    c.reason = std::to_string(rows.size()) + " map points";
    return c;
  }
  cv::Mat descriptors(static_cast<int>(rows.size()), 32, CV_8U);
  for (size_t k = 0; k < rows.size(); ++k) local.descriptors.row(rows[k]).copyTo(descriptors.row(static_cast<int>(k)));
  std::vector<std::vector<cv::DMatch>> knn;
  cv::BFMatcher(cv::NORM_HAMMING).knnMatch(query.descriptors, descriptors, knn, o_.planar_neighbours);
  std::vector<Eigen::Vector3d> p_K;
  std::vector<Eigen::Vector2d> x_Q;
  for (const auto& m : knn) {
    for (const cv::DMatch& d : m) {
      if (d.distance > o_.constraints.max_descriptor_distance) break;
      p_K.push_back(local.p_C[rows[d.trainIdx]]);
      x_Q.push_back(x_query[d.queryIdx]);
    }
  }
  c.matches = static_cast<int>(p_K.size());
  PlanarPoseOptions po = o_.planar_pose;
  po.focal_px = std::max(map_.camera.fx, map_.camera.fy);
  po.threshold_px = o_.planar_pose.threshold_px * std::max(0.5, map_.camera.width / 640.0);
  const PlanarPose seed = SolvePlanarPoseRansac(p_K, x_Q, up_.up_C, po);
  if (!seed.ok) {
    c.reason = cv::format("%zu planar inliers of %d matches (< %d)", seed.inliers.size(), c.matches, po.min_inliers);
    return c;
  }
  ConstraintOptions co = o_.constraints;
  co.min_inliers = co.min_matches = o_.planar_min_inliers;
  c = BuildConstraintFromSeed(map_.camera, query, local, seed.T_Q_K, co);
  if (!c.verified) return c;
  const PlanarDeviation d = DeviationFromPlanar(c.T_to_from.Inverse(), up_.up_C);
  if (d.tilt_deg > o_.max_tilt_deg || std::abs(d.height) > o_.max_height * median_depth_[i]) {
    c.verified = false;
    c.reason = cv::format("not level: tilted %.1f deg, %.2f of the scene depth above the keyframe", d.tilt_deg,
                          d.height / median_depth_[i]);
  }
  return c;
}

RelocalizationResult Relocalizer::Locate(const cv::Mat& gray) const { return Verify(gray, nullptr); }

RelocalizationResult Relocalizer::LocateAmong(const cv::Mat& gray, const std::vector<int>& keyframes) const {
  return Verify(gray, &keyframes);
}

RelocalizationResult Relocalizer::Verify(const cv::Mat& gray, const std::vector<int>* given) const {
  const auto t0 = std::chrono::steady_clock::now();
  RelocalizationResult out;
  auto done = [&](std::string reason) {
    out.reason = std::move(reason);
    out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  if (gray.empty() || gray.type() != CV_8UC1) return done("the query is not an 8-bit grayscale image");
  const Features f = DetectGridOrb(StretchContrast(gray, o_.stretch), o_.features);
  if (f.keypoints.size() < static_cast<size_t>(o_.constraints.min_inliers)) {
    return done(std::to_string(f.keypoints.size()) + " features in the query");
  }
  KeyframeView query;
  query.id = -1;
  query.keypoints = f.keypoints;
  query.descriptors = f.descriptors;
  query.point_of_feature.assign(f.keypoints.size(), -1);
  query.p_C.assign(f.keypoints.size(), Eigen::Vector3d::Zero());
  std::vector<PlaceMatch> hits;
  if (given) {
    for (int id : *given) {
      if (index_.count(id)) hits.push_back({id, 0.0});
    }
  } else {
    hits = database_.Query(vocabulary_->Transform(f.descriptors), o_.candidates);
  }
  out.candidates = static_cast<int>(hits.size());
  std::vector<Eigen::Vector2d> x_query;  // normalized, once for every candidate (the prior's path)
  if (uses_ground_robot_prior()) {
    for (const cv::KeyPoint& k : query.keypoints) {
      x_query.push_back(map_.camera.Unproject(Eigen::Vector2d(k.pt.x, k.pt.y)).head<2>());
    }
  }
  struct Verified {
    size_t view;  // index into the map's keyframes
    Constraint c;
    int off_plane;  // inliers off their dominant plane
    size_t tried;   // entry in out.tried
  };
  std::vector<Verified> verified;
  for (const PlaceMatch& h : hits) {
    const size_t i = index_.at(h.keyframe);
    const KeyframeView local = LocalMap(i);
    Constraint c = uses_ground_robot_prior()
                       ? VerifyPlanar(query, x_query, local, i)
                       : BuildConstraint(map_.camera, query, local, ConstraintKind::kLoop, o_.constraints);
    int off_plane = -1;
    if (c.verified) {
      std::vector<Eigen::Vector3d> p;
      for (const auto& [q, r] : c.inlier_features) p.push_back(local.p_C[r]);
      off_plane = PointsOffDominantPlane(p, o_.plane_band * median_depth_[i]);
      if (off_plane < o_.min_off_plane_inliers) {
        c.verified = false;
        c.reason = cv::format("%d inliers, all but %d on one plane (< %d off it)", c.inliers, off_plane,
                              o_.min_off_plane_inliers);
      }
    }
    RelocalizationResult::Tried& t = out.tried.emplace_back();
    t.keyframe = h.keyframe;
    t.score = h.score;
    t.matches = c.matches;
    t.inliers = c.verified ? c.inliers : 0;
    t.reason = c.reason;
    t.off_plane = off_plane;
    if (off_plane >= 0) {
      t.S_M_C = map_.keyframes[i].S_M_K * Sim3(c.T_to_from);
      t.submap = map_.keyframes[i].submap;
      t.projected = c.projected;
      t.rmse_px = c.rmse_px;
    }
    if (c.verified) verified.push_back({i, std::move(c), off_plane, out.tried.size() - 1});
  }
  // Poses that rest on one plane give way to one that does not: they neither win nor make it
  // ambiguous (a periodic floor fits shifted and turned poses as well as the right one). When
  // no candidate reaches the bar, all compete.
  const int prefer = o_.prefer_off_plane_inliers;
  const bool some_off_plane = prefer > 0 && std::any_of(verified.begin(), verified.end(),
                                                        [&](const Verified& v) { return v.off_plane >= prefer; });
  if (some_off_plane) {
    std::vector<Verified> kept;
    for (Verified& v : verified) {
      if (v.off_plane >= prefer) {
        kept.push_back(std::move(v));
        continue;
      }
      out.tried[v.tried].reason =
          cv::format("set aside: %d inliers off its plane, another candidate has >= %d", v.off_plane, prefer);
    }
    verified.swap(kept);
  }
  if (verified.empty()) return done("none of " + std::to_string(hits.size()) + " candidate keyframes verified");
  // The most inliers wins (the first of equals, in place recognition's order).
  const Verified& winner = *std::max_element(
      verified.begin(), verified.end(), [](const Verified& x, const Verified& y) { return x.c.inliers < y.c.inliers; });
  const Constraint& best = winner.c;
  const size_t best_view = winner.view;
  out.off_plane = winner.off_plane;
  const Sim3 S_M_best = map_.keyframes[best_view].S_M_K * Sim3(best.T_to_from);
  for (const Verified& v : verified) {
    const Constraint& c = v.c;
    const VisualMapKeyframe& k = map_.keyframes[v.view];
    if (k.submap != map_.keyframes[best_view].submap || c.inliers < o_.ambiguity_inlier_ratio * best.inliers) continue;
    if (o_.ambiguity_inlier_ratio <= 0.0) break;
    const Sim3 S_M_other = k.S_M_K * Sim3(c.T_to_from);
    const double rotation_deg =
        Eigen::AngleAxisd(S_M_best.rotation().inverse() * S_M_other.rotation()).angle() * 180.0 / M_PI;
    const double depth_M = median_depth_[best_view] * map_.keyframes[best_view].S_M_K.scale();
    const double translation = (S_M_best.translation() - S_M_other.translation()).norm();
    if (rotation_deg > o_.ambiguity_rotation_deg || translation > o_.ambiguity_translation * depth_M) {
      out.candidates = static_cast<int>(hits.size());
      out.submap = map_.keyframes[best_view].submap;
      out.ambiguous_S_M_C = {S_M_best, S_M_other};
      return done(cv::format("ambiguous: keyframes %d (%d inliers) and %d (%d inliers) verify poses %.0f deg apart",
                             map_.keyframes[best_view].id, best.inliers, k.id, c.inliers, rotation_deg));
    }
  }
  const VisualMapKeyframe& k = map_.keyframes[best_view];
  out.localized = true;
  out.submap = k.submap;
  out.keyframe = k.id;
  out.inliers = best.inliers;
  out.S_M_C = k.S_M_K * Sim3(best.T_to_from);  // T_to_from = T_K_query, in the keyframe's units
  return done("keyframe " + std::to_string(k.id) + ", " + std::to_string(best.inliers) + " inliers");
}

}  // namespace tenax
