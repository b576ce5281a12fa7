#include "tenax/vlm/constraint_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <set>
#include <unordered_map>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <tbb/parallel_for.h>

#include "tenax/vlm/bundle_adjustment.h"
#include "tenax/vlm/features.h"
#include "tenax/vlm/pnp.h"

namespace tenax {
namespace {

struct Correspondences {
  std::vector<Eigen::Vector3d> p_ref;  // in the reference camera's frame
  std::vector<Eigen::Vector2d> x_cur;  // normalized, in the current keyframe
  std::vector<int> cur_feature;
  std::vector<int> ref_feature;
};

// Sequential: the map points both keyframes see.
Correspondences ByMapPoint(const KeyframeView& cur, const KeyframeView& ref) {
  std::unordered_map<int, int> ref_feature_of_point;
  for (size_t i = 0; i < ref.point_of_feature.size(); ++i) {
    if (ref.point_of_feature[i] >= 0) ref_feature_of_point[ref.point_of_feature[i]] = static_cast<int>(i);
  }
  Correspondences c;
  for (size_t i = 0; i < cur.point_of_feature.size(); ++i) {
    auto it = ref_feature_of_point.find(cur.point_of_feature[i]);
    if (cur.point_of_feature[i] < 0 || it == ref_feature_of_point.end()) continue;
    c.p_ref.push_back(ref.p_C[it->second]);
    c.cur_feature.push_back(static_cast<int>(i));
    c.ref_feature.push_back(it->second);
  }
  return c;
}

// Loop: the current keyframe's descriptors against the reference's features that carry a point,
// nearest neighbour with the ratio test, one match per reference feature (the closest).
Correspondences ByDescriptor(const KeyframeView& cur, const KeyframeView& ref, const ConstraintOptions& o) {
  Correspondences c;
  std::vector<int> ref_rows;
  for (size_t i = 0; i < ref.point_of_feature.size(); ++i) {
    if (ref.point_of_feature[i] >= 0) ref_rows.push_back(static_cast<int>(i));
  }
  if (ref_rows.size() < 2 || cur.descriptors.rows < 2) return c;
  cv::Mat ref_desc(static_cast<int>(ref_rows.size()), 32, CV_8U);
  for (size_t k = 0; k < ref_rows.size(); ++k) ref.descriptors.row(ref_rows[k]).copyTo(ref_desc.row(static_cast<int>(k)));
  cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(cur.descriptors, ref_desc, knn, 2);
  std::unordered_map<int, cv::DMatch> best_for_ref;
  for (const auto& m : knn) {
    if (m.size() < 2) continue;
    if (m[0].distance > o.max_descriptor_distance || m[0].distance > o.ratio * m[1].distance) continue;
    auto it = best_for_ref.find(m[0].trainIdx);
    if (it == best_for_ref.end() || m[0].distance < it->second.distance) best_for_ref[m[0].trainIdx] = m[0];
  }
  std::vector<cv::DMatch> kept;
  for (const auto& [r, m] : best_for_ref) kept.push_back(m);
  std::sort(kept.begin(), kept.end(), [](const cv::DMatch& a, const cv::DMatch& b) { return a.queryIdx < b.queryIdx; });
  for (const auto& m : kept) {
    c.p_ref.push_back(ref.p_C[ref_rows[m.trainIdx]]);
    c.cur_feature.push_back(m.queryIdx);
    c.ref_feature.push_back(ref_rows[m.trainIdx]);
  }
  return c;
}

// Loop, second stage: every reference point projected with the seed pose T_cur_ref and matched to
// the current keypoint within `radius` pixels whose descriptor is closest (at most
// max_descriptor_distance), one reference point per keypoint (the closest).
Correspondences ByProjection(const PinholeCamera& camera, const KeyframeView& cur, const KeyframeView& ref,
                             const SE3& T_cur_ref, double radius, const ConstraintOptions& o, int* projected) {
  *projected = 0;
  const KeypointGrid grid(cur.keypoints, camera.width, camera.height, std::max(1.0, radius));
  struct Best {
    int ref_feature = -1;
    int distance = 1 << 30;
  };
  std::unordered_map<int, Best> best_for_cur;
  for (size_t r = 0; r < ref.point_of_feature.size(); ++r) {
    if (ref.point_of_feature[r] < 0) continue;
    const Eigen::Vector3d p = T_cur_ref * ref.p_C[r];
    if (p.z() <= 0) continue;
    const auto uv = camera.Project(p);
    if (!uv || !camera.InImage(*uv)) continue;
    ++*projected;
    int best = -1, best_d = o.max_descriptor_distance + 1;
    grid.ForEachWithin(uv->x(), uv->y(), radius, [&](int i) {
      const int d = static_cast<int>(
          cv::norm(cur.descriptors.row(i), ref.descriptors.row(static_cast<int>(r)), cv::NORM_HAMMING));
      if (d < best_d) best_d = d, best = i;
    });
    if (best < 0) continue;
    Best& b = best_for_cur[best];
    if (best_d < b.distance) b = {static_cast<int>(r), best_d};
  }
  std::vector<std::pair<int, int>> pairs;  // (cur feature, ref feature), in cur order
  for (const auto& [ci, b] : best_for_cur) pairs.emplace_back(ci, b.ref_feature);
  std::sort(pairs.begin(), pairs.end());
  Correspondences c;
  for (const auto& [ci, ri] : pairs) {
    c.p_ref.push_back(ref.p_C[ri]);
    c.cur_feature.push_back(ci);
    c.ref_feature.push_back(ri);
  }
  return c;
}

}  // namespace

const char* ConstraintKindName(ConstraintKind k) { return k == ConstraintKind::kSequential ? "sequential" : "loop"; }

namespace {

// The current keyframe's normalized coordinates of the correspondences' features.
void Normalise(const PinholeCamera& camera, const KeyframeView& cur, Correspondences* c) {
  c->x_cur.clear();
  for (int fi : c->cur_feature) {
    const cv::Point2f uv = cur.keypoints[fi].pt;
    c->x_cur.push_back(camera.Unproject(Eigen::Vector2d(uv.x, uv.y)).head<2>());
  }
}

PnpOptions ConstraintPnp(const PinholeCamera& camera, const ConstraintOptions& o, int min_inliers) {
  PnpOptions po;
  po.threshold_px = o.threshold_px;
  po.focal_px = std::max(camera.fx, camera.fy);
  po.iterations = o.ransac_iterations;
  po.method = cv::SOLVEPNP_AP3P;
  po.min_inliers = min_inliers;
  return po;
}

Constraint Unverified(ConstraintKind kind, const KeyframeView& cur, const KeyframeView& ref) {
  Constraint out;
  out.kind = kind;
  out.from = cur.id;
  out.to = ref.id;
  return out;
}

// Verification after the first correspondences: with a seed pose (loops), every reference point
// projected and matched again and PnP on those; then Ceres refinement, the information matrix and
// the scale ratio. `pnp` is the first stage's result on `c` when there is no seed pose.
Constraint Finish(const PinholeCamera& camera, const KeyframeView& cur, const KeyframeView& ref,
                  const ConstraintOptions& o, Constraint out, Correspondences c, PnpInFront pnp, const SE3* seed,
                  std::chrono::steady_clock::time_point t0) {
  auto done = [&](std::string reason) {
    out.reason = std::move(reason);
    if (!out.verified) out.inlier_features.clear(), out.inlier_points.clear();
    out.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  const double f = std::max(camera.fx, camera.fy);
  const PnpOptions po = ConstraintPnp(camera, o, o.min_inliers);
  if (seed) {
    // The seed pose finds the rest of the shared points by projection; the loop must hold on them.
    const double radius = o.guided_radius_px * std::max(0.5, camera.width / 640.0);
    c = ByProjection(camera, cur, ref, *seed, radius, o, &out.projected);
    out.matches = static_cast<int>(c.p_ref.size());
    if (out.matches < o.min_matches) {
      return done(std::to_string(out.matches) + " matches by projection (< " + std::to_string(o.min_matches) + ") of " +
                  std::to_string(out.projected) + " points projected");
    }
    Normalise(camera, cur, &c);
    pnp = SolvePnpInFront(c.p_ref, c.x_cur, po);
    if (!pnp.ok) {
      return done(std::to_string(pnp.ransac_inliers) + " PnP inliers after projection (< " +
                  std::to_string(o.min_inliers) + ")");
    }
  }
  SE3 T_cur_ref = pnp.T_C_W;
  std::vector<Eigen::Vector3d> pts;
  std::vector<Eigen::Vector2d> xs;
  const std::vector<int> which = pnp.inliers;  // index into c
  for (int i : which) {
    pts.push_back(c.p_ref[i]);
    xs.push_back(c.x_cur[i]);
  }
  if (static_cast<int>(pts.size()) < o.min_inliers) return done(std::to_string(pts.size()) + " inliers in front of the camera");
  BaOptions bo;
  bo.focal_px = f;
  bo.huber_px = o.threshold_px;
  std::vector<double> residual;
  RefinePose(&T_cur_ref, pts, xs, bo, &residual);
  std::vector<Eigen::Vector3d> in_pts;
  std::vector<Eigen::Vector2d> in_xs;
  double sum2 = 0.0;
  // The refined pose's inliers among c's correspondences `index` (residual per entry).
  auto keep_inliers = [&](const std::vector<int>& index, const std::vector<double>& residual) {
    in_pts.clear(), in_xs.clear(), out.inlier_features.clear(), out.inlier_points.clear();
    sum2 = 0.0;
    for (size_t k = 0; k < index.size(); ++k) {
      if (residual[k] > o.threshold_px) continue;
      const int i = index[k];
      in_pts.push_back(c.p_ref[i]);
      in_xs.push_back(c.x_cur[i]);
      out.inlier_features.emplace_back(c.cur_feature[i], c.ref_feature[i]);
      const int p_cur = cur.point_of_feature[c.cur_feature[i]], p_ref = ref.point_of_feature[c.ref_feature[i]];
      if (p_cur >= 0 && p_ref >= 0) out.inlier_points.emplace_back(p_cur, p_ref);
      sum2 += residual[k] * residual[k];
    }
    out.inliers = static_cast<int>(in_pts.size());
  };
  keep_inliers(which, residual);
  if (out.inliers < o.min_inliers) return done(std::to_string(out.inliers) + " inliers after refinement");
  // Further rounds (ORB-SLAM's relocalisation: search by projection again with the optimised
  // pose, in a narrower window): a pose found from a few matches lands the rest of the points
  // within pixels once refined. Each round is kept only when it has more inliers.
  for (int round = 1; seed && round < o.projection_rounds; ++round) {
    const double radius = o.refined_radius_px * std::max(0.5, camera.width / 640.0);
    int projected = 0;
    Correspondences again = ByProjection(camera, cur, ref, T_cur_ref, radius, o, &projected);
    Normalise(camera, cur, &again);
    SE3 T = T_cur_ref;
    std::vector<double> r;
    RefinePose(&T, again.p_ref, again.x_cur, bo, &r);
    if (std::count_if(r.begin(), r.end(), [&](double e) { return e <= o.threshold_px; }) <= out.inliers) break;
    T_cur_ref = T;
    c = std::move(again);
    out.projected = projected;
    out.matches = static_cast<int>(c.p_ref.size());
    std::vector<int> all(c.p_ref.size());
    std::iota(all.begin(), all.end(), 0);
    keep_inliers(all, r);
  }
  out.rmse_px = std::sqrt(sum2 / out.inliers);
  out.information = PoseInformation(T_cur_ref, in_pts, in_xs, f);
  out.T_to_from = T_cur_ref.Inverse();
  // Scale ratio: the depth of each match that is 3-D in both maps, in reference units over current units.
  std::vector<double> ratios;
  for (size_t i = 0; i < c.p_ref.size(); ++i) {
    const int fi = c.cur_feature[i];
    if (cur.point_of_feature[fi] < 0) continue;
    const Eigen::Vector3d in_cur = T_cur_ref * c.p_ref[i];
    const double e = f * (in_cur.head<2>() / in_cur.z() - c.x_cur[i]).norm();
    const double d_cur = cur.p_C[fi].norm();
    if (in_cur.z() <= 0 || e > o.threshold_px || d_cur <= 0) continue;
    ratios.push_back(in_cur.norm() / d_cur);
  }
  if (static_cast<int>(ratios.size()) >= o.min_scale_pairs) {
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    out.scale = ratios[ratios.size() / 2];
    out.scale_known = true;
  }
  out.verified = true;
  return done("");
}

}  // namespace

KeyframeView WithNeighbourPoints(const KeyframeView& reference,
                                 const std::vector<std::shared_ptr<const KeyframeView>>& neighbours) {
  KeyframeView local = reference;
  std::set<int> have(reference.point_of_feature.begin(), reference.point_of_feature.end());
  std::vector<cv::Mat> rows = {reference.descriptors};
  for (const auto& n : neighbours) {
    if (!n || n->segment != reference.segment || n->id == reference.id) continue;
    const SE3 T_ref_n = reference.T_C_W * n->T_C_W.Inverse();
    for (size_t k = 0; k < n->point_of_feature.size() && k < n->p_C.size(); ++k) {
      const int p = n->point_of_feature[k];
      if (p < 0 || !have.insert(p).second) continue;
      const Eigen::Vector3d p_C = T_ref_n * n->p_C[k];
      if (p_C.z() <= 0) continue;
      local.keypoints.push_back(n->keypoints[k]);
      rows.push_back(n->descriptors.row(static_cast<int>(k)));
      local.point_of_feature.push_back(p);
      local.p_C.push_back(p_C);
    }
  }
  cv::vconcat(rows, local.descriptors);
  return local;
}

Constraint BuildConstraint(const PinholeCamera& camera, const KeyframeView& cur, const KeyframeView& ref,
                           ConstraintKind kind, const ConstraintOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  Constraint out = Unverified(kind, cur, ref);
  auto fail = [&](std::string reason) {
    out.reason = std::move(reason);
    out.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  const bool guided = kind == ConstraintKind::kLoop && o.guided_radius_px > 0;
  const int first_matches = guided ? o.seed_min_matches : o.min_matches;
  const int first_inliers = guided ? o.seed_min_inliers : o.min_inliers;
  Correspondences c = kind == ConstraintKind::kSequential ? ByMapPoint(cur, ref) : ByDescriptor(cur, ref, o);
  out.matches = static_cast<int>(c.p_ref.size());
  if (out.matches < first_matches)
    return fail(std::to_string(out.matches) + " matches (< " + std::to_string(first_matches) + ")");
  Normalise(camera, cur, &c);
  PnpInFront pnp = SolvePnpInFront(c.p_ref, c.x_cur, ConstraintPnp(camera, o, first_inliers));
  if (!pnp.ok)
    return fail(std::to_string(pnp.ransac_inliers) + " PnP inliers (< " + std::to_string(first_inliers) + ")");
  if (guided) {
    const SE3 seed = pnp.T_C_W;
    return Finish(camera, cur, ref, o, std::move(out), {}, {}, &seed, t0);
  }
  return Finish(camera, cur, ref, o, std::move(out), std::move(c), std::move(pnp), nullptr, t0);
}

Constraint BuildConstraintFromSeed(const PinholeCamera& camera, const KeyframeView& cur, const KeyframeView& ref,
                                   const SE3& T_cur_ref, const ConstraintOptions& options) {
  return Finish(camera, cur, ref, options, Unverified(ConstraintKind::kLoop, cur, ref), {}, {}, &T_cur_ref,
                std::chrono::steady_clock::now());
}

std::vector<Constraint> BuildConstraints(const PinholeCamera& camera, const KeyframeView& current,
                                         const std::vector<std::shared_ptr<const KeyframeView>>& references,
                                         bool first_is_sequential, const ConstraintOptions& options, bool parallel) {
  std::vector<Constraint> out(references.size());
  auto build = [&](size_t i) {
    const ConstraintKind kind = i == 0 && first_is_sequential ? ConstraintKind::kSequential : ConstraintKind::kLoop;
    out[i] = BuildConstraint(camera, current, *references[i], kind, options);
  };
  if (parallel) {
    tbb::parallel_for(size_t{0}, references.size(), build);
  } else {
    for (size_t i = 0; i < references.size(); ++i) build(i);
  }
  return out;
}

}  // namespace tenax
