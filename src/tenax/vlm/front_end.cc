#include "tenax/vlm/front_end.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "tenax/vlm/ground_scale.h"

namespace tenax {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

double MedianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

const char* TrackingStateName(TrackingState s) {
  switch (s) {
    case TrackingState::kInitializing: return "initializing";
    case TrackingState::kOk: return "ok";
    case TrackingState::kWeak: return "weak";
    case TrackingState::kLost: return "lost";
  }
  return "?";
}

FrontEnd::FrontEnd(const PinholeCamera& camera, FrontEndOptions options) : camera_(camera), o_(options) {
  focal_ = 0.5 * (camera_.fx + camera_.fy);
  o_.two_view.focal_px = focal_;
  const double w = camera_.width > 0 ? camera_.width : 640.0;
  o_.max_tracks = std::max(100, static_cast<int>(o_.max_tracks * std::min(1.0, w / 640.0)));
  o_.min_track_spacing_px *= std::max(0.5, w / 640.0);
}

Eigen::Vector2d FrontEnd::Normalized(const cv::Point2f& uv) const {
  return camera_.Unproject({uv.x, uv.y}).head<2>();
}

int FrontEnd::LinkedTracks() const {
  return static_cast<int>(std::count_if(tracks_.begin(), tracks_.end(), [](const FeatureTrack& x) { return x.point >= 0; }));
}

bool FrontEnd::IsGround(const cv::Mat& mask, const cv::Point2f& uv) const {
  if (mask.empty()) return false;
  const int x = cvRound(uv.x), y = cvRound(uv.y);
  return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask.at<uint8_t>(y, x) != 0;
}

std::optional<std::string> FrontEnd::CheckFrame(const cv::Mat& gray, double t) const {
  if (gray.empty()) return std::string("empty image");
  if (gray.type() != CV_8UC1) return std::string("not an 8-bit gray image");
  if (camera_.width > 0 && (gray.cols != camera_.width || gray.rows != camera_.height)) {
    return "image is " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows) + ", calibration " +
           std::to_string(camera_.width) + "x" + std::to_string(camera_.height);
  }
  if (!(t > last_t_)) return "timestamp " + std::to_string(t) + " not after the previous " + std::to_string(last_t_);
  cv::Scalar mean, stddev;
  cv::meanStdDev(gray, mean, stddev);
  if (mean[0] < o_.min_mean) return "too dark (mean grey " + std::to_string(mean[0]) + ")";
  if (mean[0] > o_.max_mean) return "saturated (mean grey " + std::to_string(mean[0]) + ")";
  if (stddev[0] < o_.min_stddev) return "textureless (grey stddev " + std::to_string(stddev[0]) + ")";
  return std::nullopt;
}

void FrontEnd::Reset() {
  map_.Clear();
  tracks_.clear();
  initialized_ = false;
  have_velocity_ = false;
  metric_ = false;
  have_reference_ = false;
  keyframes_since_scale_ = 0;
}

void FrontEnd::TrackKlt(const std::vector<cv::Mat>& pyr, const cv::Mat& gray, StageTimes* times) {
  const auto t0 = Clock::now();
  if (tracks_.empty() || prev_pyramid_.empty()) return;
  std::vector<cv::Point2f> p0(tracks_.size()), p1(tracks_.size()), back;
  // The constant-velocity motion model predicts where each map point will be: KLT starts there,
  // which keeps fast turns within its search window. Candidates start where they were.
  const SE3 pred = velocity_ * T_C_W_last_;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    p0[i] = p1[i] = tracks_[i].uv;
    if (!initialized_ || !have_velocity_ || tracks_[i].point < 0) continue;
    const MapPoint* mp = map_.point(tracks_[i].point);
    if (!mp) continue;
    if (auto px = camera_.Project(pred * mp->p_W)) {
      if (camera_.InImage(*px)) p1[i] = cv::Point2f(static_cast<float>(px->x()), static_cast<float>(px->y()));
    }
  }
  std::vector<uint8_t> st, st_back;
  std::vector<float> err;
  const cv::Size win(o_.klt_window, o_.klt_window);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
  cv::calcOpticalFlowPyrLK(prev_pyramid_, pyr, p0, p1, st, err, win, o_.klt_levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  back = p0;
  cv::calcOpticalFlowPyrLK(pyr, prev_pyramid_, p1, back, st_back, err, win, o_.klt_levels, crit,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<FeatureTrack> kept;
  kept.reserve(tracks_.size());
  const cv::Rect image(0, 0, gray.cols, gray.rows);
  for (size_t i = 0; i < tracks_.size(); ++i) {
    if (!st[i] || !st_back[i]) continue;
    if (cv::norm(back[i] - p0[i]) > o_.klt_fb_max_px) continue;
    if (!image.contains(cv::Point(cvFloor(p1[i].x), cvFloor(p1[i].y)))) continue;
    FeatureTrack t = tracks_[i];
    t.uv = p1[i];
    kept.push_back(t);
  }
  tracks_.swap(kept);
  times->klt_ms = Ms(t0, Clock::now());
}

void FrontEnd::StartInitialization(const cv::Mat& gray, double t) {
  have_reference_ = true;
  ref_t_ = t;
  ref_frames_ = 0;
  ref_features_ = DetectGridOrb(gray, o_.features);
  tracks_.clear();
  for (size_t i = 0; i < ref_features_.keypoints.size(); ++i) {
    FeatureTrack tr;
    tr.uv = ref_features_.keypoints[i].pt;
    tr.origin_feature = static_cast<int>(i);
    tr.x_origin = Normalized(tr.uv);
    tr.uv_last_kf = tr.uv;
    tracks_.push_back(tr);
  }
}

TrackResult FrontEnd::Initialize(const cv::Mat& gray, double t, const cv::Mat& mask, TrackResult r) {
  const auto t0 = Clock::now();
  r.state = TrackingState::kInitializing;
  if (!have_reference_ || tracks_.size() < static_cast<size_t>(o_.two_view.min_points) ||
      ++ref_frames_ > o_.init_max_frames) {
    StartInitialization(gray, t);
    ref_mask_ = mask.empty() ? cv::Mat() : mask.clone();
    r.reason = "new initialisation reference (" + std::to_string(tracks_.size()) + " features)";
    r.times.init_ms = Ms(t0, Clock::now());
    return r;
  }
  std::vector<double> flow;
  for (const auto& tr : tracks_) flow.push_back(cv::norm(tr.uv - tr.uv_last_kf));
  r.flow_px = MedianOf(flow);
  if (r.flow_px < o_.init_flow * gray.cols) {
    r.reason = "waiting for parallax (median flow " + std::to_string(r.flow_px) + " px)";
    return r;
  }
  std::vector<Eigen::Vector2d> x0, x1;
  for (const auto& tr : tracks_) {
    x0.push_back(tr.x_origin);
    x1.push_back(Normalized(tr.uv));
  }
  auto init = InitializeTwoView(x0, x1, o_.two_view);
  if (!init) {
    r.reason = init.error().message;
    r.times.init_ms = Ms(t0, Clock::now());
    return r;
  }
  // The map: keyframe 0 at the origin, keyframe 1 at the two-view pose (unit baseline).
  map_ = Map();
  Keyframe k0;
  k0.frame_index = frame_index_ - ref_frames_;
  k0.t = ref_t_;
  k0.features = ref_features_;
  k0.point_of_feature.assign(k0.features.keypoints.size(), -1);
  const int id0 = map_.AddKeyframe(std::move(k0));
  Keyframe k1;
  k1.frame_index = frame_index_;
  k1.t = t;
  k1.T_C_W = init->T_C1_C0;
  const int id1 = map_.AddKeyframe(std::move(k1));
  std::vector<FeatureTrack> kept;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    if (!init->good[i]) continue;
    FeatureTrack tr = tracks_[i];
    MapPoint p;
    p.p_W = init->points_C0[i];
    p.descriptor = ref_features_.descriptors.row(tr.origin_feature).clone();
    p.ground_votes = IsGround(ref_mask_, ref_features_.keypoints[tr.origin_feature].pt) + IsGround(mask, tr.uv);
    const int pid = map_.AddPoint(std::move(p));
    map_.AddObservation(pid, id0, tr.x_origin);
    map_.AddObservation(pid, id1, Normalized(tr.uv));
    map_.keyframe(id0)->point_of_feature[tr.origin_feature] = pid;
    tr.point = pid;
    kept.push_back(tr);
  }
  tracks_.swap(kept);
  stats_.points_created += map_.good_points();
  // Features of keyframe 1 (for place recognition and new tracks).
  Keyframe* kf1 = map_.keyframe(id1);
  kf1->features = DetectGridOrb(gray, o_.features);
  kf1->point_of_feature.assign(kf1->features.keypoints.size(), -1);
  LocalBundleAdjustment();
  T_C_W_last_ = map_.keyframe(id1)->T_C_W;
  have_velocity_ = false;
  initialized_ = true;
  ++stats_.initializations;
  stats_.keyframes += 2;
  AddNewTracks(*map_.keyframe(id1));
  for (auto& tr : tracks_) tr.uv_last_kf = tr.uv;
  tracked_at_last_kf_ = LinkedTracks();
  r.rescaled = UpdateScale();
  r.state = TrackingState::kOk;
  r.initialized_now = true;
  r.keyframe = true;
  r.T_W_C = map_.keyframe(id1)->T_C_W.Inverse();
  r.inliers = r.tracked = tracked_at_last_kf_;
  r.reason = std::string(init->used_homography ? "homography" : "essential") + " initialisation, " +
             std::to_string(init->triangulated) + " points, parallax " + std::to_string(init->median_parallax_deg) + " deg";
  r.times.init_ms = Ms(t0, Clock::now());
  return r;
}

bool FrontEnd::EstimatePose(SE3* T_C_W, int* inliers, std::string* reason) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  std::vector<int> idx;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    const FeatureTrack& tr = tracks_[i];
    if (tr.point < 0) continue;
    const MapPoint* p = map_.point(tr.point);
    if (!p || p->bad) continue;
    const Eigen::Vector2d x = Normalized(tr.uv);
    obj.emplace_back(p->p_W.x(), p->p_W.y(), p->p_W.z());
    img.emplace_back(x.x(), x.y());
    idx.push_back(static_cast<int>(i));
  }
  *inliers = 0;
  if (obj.size() < 6) {
    *reason = std::to_string(obj.size()) + " map points tracked";
    return false;
  }
  // RANSAC from minimal samples, without the motion prior (a prior seeding OpenCV's iterative
  // refinement was seen to converge to poses that put the inliers behind the camera). OpenCV's
  // reprojection test does not look at depth, so a mirrored pose can "explain" points behind it:
  // only inliers in front of the camera count. AP3P first; EPnP when AP3P's pose fails that test.
  const double thr = o_.pnp_threshold_px / focal_;
  std::vector<Eigen::Vector3d> pts;
  std::vector<Eigen::Vector2d> xs;
  SE3 T;
  int ransac_inliers = 0;
  for (const int method : {cv::SOLVEPNP_AP3P, cv::SOLVEPNP_EPNP}) {
    cv::Mat rvec, tvec, R;
    std::vector<int> in;
    const bool ok =
        cv::solvePnPRansac(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, false, 100, thr, 0.99, in, method);
    if (!ok || static_cast<int>(in.size()) < o_.weak_inliers) continue;
    cv::Rodrigues(rvec, R);
    Eigen::Matrix3d Re;
    Eigen::Vector3d te;
    cv::cv2eigen(R, Re);
    cv::cv2eigen(tvec, te);
    const SE3 candidate(Re, te);
    std::vector<Eigen::Vector3d> cand_pts;
    std::vector<Eigen::Vector2d> cand_xs;
    for (int k : in) {
      const Eigen::Vector3d p(obj[k].x, obj[k].y, obj[k].z), c = candidate * p;
      const Eigen::Vector2d x(img[k].x, img[k].y);
      if (c.z() <= 0 || focal_ * (c.head<2>() / c.z() - x).norm() > o_.pnp_threshold_px) continue;
      cand_pts.push_back(p);
      cand_xs.push_back(x);
    }
    ransac_inliers = std::max(ransac_inliers, static_cast<int>(in.size()));
    if (cand_pts.size() > pts.size()) {
      pts.swap(cand_pts);
      xs.swap(cand_xs);
      T = candidate;
    }
    if (static_cast<int>(pts.size()) >= o_.ok_inliers) break;
  }
  if (static_cast<int>(pts.size()) < o_.weak_inliers) {
    *reason = "PnP: " + std::to_string(pts.size()) + " inliers in front of the camera (RANSAC " +
              std::to_string(ransac_inliers) + " of " + std::to_string(obj.size()) + ")";
    *inliers = static_cast<int>(pts.size());
    return false;
  }
  BaOptions bo;
  bo.focal_px = focal_;
  bo.huber_px = o_.pnp_threshold_px;
  bo.max_iterations = 10;
  RefinePose(&T, pts, xs, bo);
  // Re-classify every tracked point against the refined pose; outliers lose their map link.
  int n = 0;
  std::vector<bool> drop(tracks_.size(), false);
  for (size_t k = 0; k < idx.size(); ++k) {
    const Eigen::Vector3d c = T * Eigen::Vector3d(obj[k].x, obj[k].y, obj[k].z);
    const double e = c.z() > 0 ? focal_ * (c.head<2>() / c.z() - Eigen::Vector2d(img[k].x, img[k].y)).norm() : 1e9;
    if (e <= 2.0 * o_.pnp_threshold_px) {
      ++n;
    } else {
      drop[idx[k]] = true;
    }
  }
  std::vector<FeatureTrack> kept;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    if (!drop[i]) kept.push_back(tracks_[i]);
  }
  tracks_.swap(kept);
  *T_C_W = T;
  *inliers = n;
  return true;
}

void FrontEnd::AddNewTracks(const Keyframe& kf) {
  // An occupancy grid of the existing tracks keeps new ones apart.
  const double s = o_.min_track_spacing_px;
  const int gw = static_cast<int>(std::ceil(std::max(1, camera_.width) / s)) + 1;
  const int gh = static_cast<int>(std::ceil(std::max(1, camera_.height) / s)) + 1;
  std::vector<uint8_t> used(static_cast<size_t>(gw) * gh, 0);
  auto cell = [&](const cv::Point2f& p) {
    const int x = std::clamp(static_cast<int>(p.x / s), 0, gw - 1), y = std::clamp(static_cast<int>(p.y / s), 0, gh - 1);
    return static_cast<size_t>(y) * gw + x;
  };
  for (const auto& tr : tracks_) used[cell(tr.uv)] = 1;
  // Strongest corners first.
  std::vector<int> order(kf.features.keypoints.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return kf.features.keypoints[a].response > kf.features.keypoints[b].response;
  });
  for (int i : order) {
    if (static_cast<int>(tracks_.size()) >= o_.max_tracks) break;
    if (kf.point_of_feature[i] >= 0) continue;
    const cv::Point2f p = kf.features.keypoints[i].pt;
    if (used[cell(p)]) continue;
    used[cell(p)] = 1;
    FeatureTrack tr;
    tr.uv = p;
    tr.origin_kf = kf.id;
    tr.origin_feature = i;
    tr.x_origin = Normalized(p);
    tracks_.push_back(tr);
  }
}

void FrontEnd::MakeKeyframe(const cv::Mat& gray, double t, const cv::Mat& mask, TrackResult* r) {
  const auto t0 = Clock::now();
  Keyframe kf;
  kf.frame_index = frame_index_;
  kf.t = t;
  kf.T_C_W = T_C_W_last_;
  kf.features = DetectGridOrb(gray, o_.features);
  kf.point_of_feature.assign(kf.features.keypoints.size(), -1);
  const int id = map_.AddKeyframe(std::move(kf));
  Keyframe* k = map_.keyframe(id);
  // Tracked map points get an observation here; their keypoint (if one is within 2 px) is linked.
  cv::Mat kp_index(gray.rows, gray.cols, CV_32S, cv::Scalar(-1));
  for (size_t i = 0; i < k->features.keypoints.size(); ++i) {
    const cv::Point2f p = k->features.keypoints[i].pt;
    kp_index.at<int>(std::clamp(cvRound(p.y), 0, gray.rows - 1), std::clamp(cvRound(p.x), 0, gray.cols - 1)) =
        static_cast<int>(i);
  }
  auto nearby_keypoint = [&](const cv::Point2f& p) {
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        const int x = cvRound(p.x) + dx, y = cvRound(p.y) + dy;
        if (x < 0 || y < 0 || x >= gray.cols || y >= gray.rows) continue;
        const int i = kp_index.at<int>(y, x);
        if (i >= 0) return i;
      }
    }
    return -1;
  };
  const SE3 T_C_W = k->T_C_W;
  const Eigen::Vector3d c_now = T_C_W.Inverse().translation();
  int created = 0;
  for (auto& tr : tracks_) {
    const Eigen::Vector2d x = Normalized(tr.uv);
    if (tr.point >= 0) {
      map_.AddObservation(tr.point, id, x);
      if (MapPoint* p = map_.point(tr.point)) p->ground_votes += IsGround(mask, tr.uv);
      const int f = nearby_keypoint(tr.uv);
      if (f >= 0 && k->point_of_feature[f] < 0) k->point_of_feature[f] = tr.point;
      continue;
    }
    // A candidate: triangulate it from its origin keyframe when the parallax is enough.
    const Keyframe* origin = map_.keyframe(tr.origin_kf);
    if (!origin) continue;
    const Eigen::Vector3d p = TriangulateDlt(origin->T_C_W, T_C_W, tr.x_origin, x);
    if (!p.allFinite()) continue;
    const Eigen::Vector3d c_origin = origin->T_C_W.Inverse().translation();
    if (ParallaxRad(p, c_origin, c_now) < o_.min_parallax_deg * M_PI / 180.0) continue;
    const Eigen::Vector3d a = origin->T_C_W * p, b = T_C_W * p;
    if (a.z() <= 0 || b.z() <= 0) continue;
    const double ea = focal_ * (a.head<2>() / a.z() - tr.x_origin).norm();
    const double eb = focal_ * (b.head<2>() / b.z() - x).norm();
    if (ea > o_.max_reprojection_px || eb > o_.max_reprojection_px) continue;
    MapPoint mp;
    mp.p_W = p;
    mp.descriptor = origin->features.descriptors.row(tr.origin_feature).clone();
    mp.ground_votes = IsGround(mask, tr.uv);
    const int pid = map_.AddPoint(std::move(mp));
    map_.AddObservation(pid, tr.origin_kf, tr.x_origin);
    map_.AddObservation(pid, id, x);
    map_.keyframe(tr.origin_kf)->point_of_feature[tr.origin_feature] = pid;
    const int f = nearby_keypoint(tr.uv);
    if (f >= 0 && k->point_of_feature[f] < 0) k->point_of_feature[f] = pid;
    tr.point = pid;
    ++created;
  }
  stats_.points_created += created;
  AddNewTracks(*k);
  r->times.keyframe_ms = Ms(t0, Clock::now());
  const auto t1 = Clock::now();
  LocalBundleAdjustment();
  DropBadTracks();
  T_C_W_last_ = map_.keyframe(id)->T_C_W;
  r->times.ba_ms = Ms(t1, Clock::now());
  for (auto& tr : tracks_) tr.uv_last_kf = tr.uv;
  tracked_at_last_kf_ = LinkedTracks();
  ++stats_.keyframes;
  ++keyframes_since_scale_;
  r->keyframe = true;
  r->rescaled = UpdateScale();
}

void FrontEnd::LocalBundleAdjustment() {
  // The window: the latest local_ba_keyframes keyframes; keyframes outside it that see the
  // window's points are held fixed, and so is the map's first keyframe (the gauge).
  const auto& kfs = map_.keyframes();
  std::vector<int> window;
  for (auto it = kfs.rbegin(); it != kfs.rend() && static_cast<int>(window.size()) < o_.local_ba_keyframes; ++it) {
    window.push_back(it->first);
  }
  if (window.size() < 2) return;
  const int first_kf = kfs.begin()->first;
  std::set<int> in_window(window.begin(), window.end());
  std::set<int> point_ids;
  for (int k : window) {
    for (int p : map_.keyframe(k)->points) {
      const MapPoint* mp = map_.point(p);
      if (mp && !mp->bad) point_ids.insert(p);
    }
  }
  BaProblem pb;
  std::map<int, int> pose_index, point_index;
  auto add_pose = [&](int k, bool fixed) {
    auto it = pose_index.find(k);
    if (it != pose_index.end()) return it->second;
    const int i = static_cast<int>(pb.poses.size());
    pb.poses.push_back(map_.keyframe(k)->T_C_W);
    pb.pose_fixed.push_back(fixed);
    pose_index[k] = i;
    return i;
  };
  for (int k : window) add_pose(k, k == first_kf);
  std::vector<std::pair<int, int>> obs_ids;  // (point id, keyframe id) per observation
  for (int p : point_ids) {
    const MapPoint* mp = map_.point(p);
    const int j = static_cast<int>(pb.points.size());
    pb.points.push_back(mp->p_W);
    point_index[p] = j;
    for (const auto& o : mp->observations) {
      const bool local = in_window.count(o.keyframe) > 0;
      const int i = add_pose(o.keyframe, !local || o.keyframe == first_kf);
      pb.observations.push_back({i, j, o.x});
      obs_ids.push_back({p, o.keyframe});
    }
  }
  if (kfs.size() == 2) {
    // Two views, both fixed: only the points move (structure-only refinement); monocular BA
    // would otherwise shrink the young map.
    pb.pose_fixed.assign(pb.poses.size(), true);
  }
  BaOptions bo;
  bo.focal_px = focal_;
  bo.huber_px = o_.max_reprojection_px;
  bo.max_iterations = o_.ba_iterations;
  SolveBundleAdjustment(&pb, bo);
  for (const auto& [k, i] : pose_index) {
    if (!pb.pose_fixed[i]) map_.keyframe(k)->T_C_W = pb.poses[i];
  }
  for (const auto& [p, j] : point_index) map_.point(p)->p_W = pb.points[j];
  // Observations that no longer fit are removed; points left with fewer than two are culled.
  int culled = 0;
  for (size_t k = 0; k < pb.observations.size(); ++k) {
    if (pb.residual_px[k] > 2.0 * o_.max_reprojection_px) {
      MapPoint* mp = map_.point(obs_ids[k].first);
      const bool was_bad = mp->bad;
      map_.RemoveObservation(obs_ids[k].first, obs_ids[k].second);
      culled += !was_bad && mp->bad;
    }
  }
  stats_.points_culled += culled;
}

void FrontEnd::DropBadTracks() {
  std::vector<FeatureTrack> kept;
  for (const auto& tr : tracks_) {
    if (tr.point >= 0) {
      const MapPoint* p = map_.point(tr.point);
      if (!p || p->bad) continue;
    } else if (!map_.keyframe(tr.origin_kf)) {
      continue;
    }
    kept.push_back(tr);
  }
  tracks_.swap(kept);
}

bool FrontEnd::UpdateScale() {
  if (!(o_.camera_height_m > 0)) return false;
  // Until the map is metric, try at every keyframe; then correct drift every 5 keyframes.
  if (metric_ && keyframes_since_scale_ < 5) return false;
  // The floor points of the whole map (a well-conditioned plane fit) against the recent keyframes'
  // heights: measured here, fitting only the recent keyframes' own points was noisier (scale error
  // 10 % against 6 % on a 60 s default-world drive).
  std::vector<Eigen::Vector3d> ground, centres;
  for (const auto& [id, p] : map_.points()) {
    if (!p.bad && p.ground_votes * 2 > static_cast<int>(p.observations.size())) ground.push_back(p.p_W);
  }
  const auto& kfs = map_.keyframes();
  int n = 0;
  for (auto it = kfs.rbegin(); it != kfs.rend() && n < 10; ++it, ++n) centres.push_back(it->second.T_C_W.Inverse().translation());
  auto s = EstimateGroundScale(ground, centres, o_.camera_height_m, o_.min_ground_points);
  keyframes_since_scale_ = 0;
  if (!s) return false;
  // A metric map is corrected only when it drifted by more than 2 %.
  if (metric_ && std::abs(s->scale - 1.0) < 0.02) return false;
  map_.Scale(s->scale);
  T_C_W_last_ = SE3(T_C_W_last_.rotation(), T_C_W_last_.translation() * s->scale);
  velocity_ = SE3(velocity_.rotation(), velocity_.translation() * s->scale);
  metric_ = true;
  ++stats_.rescales;
  stats_.last_scale_factor = s->scale;
  return true;
}

TrackResult FrontEnd::Track(const cv::Mat& gray, double t, const cv::Mat& ground_mask) {
  TrackResult r;
  r.segment = segment_;
  ++stats_.frames;
  if (auto bad = CheckFrame(gray, t)) {
    // A bad frame is skipped: the tracks wait for the next good one.
    ++stats_.bad_frames;
    r.state = TrackingState::kLost;
    r.reason = "bad frame: " + *bad;
    if (gray.empty() || gray.type() != CV_8UC1 || (camera_.width > 0 && gray.cols != camera_.width)) return r;
    if (t > last_t_) last_t_ = t;
    return r;
  }
  last_t_ = t;
  std::vector<cv::Mat> pyramid;
  cv::buildOpticalFlowPyramid(gray, pyramid, cv::Size(o_.klt_window, o_.klt_window), o_.klt_levels);
  TrackKlt(pyramid, gray, &r.times);
  prev_pyramid_ = std::move(pyramid);
  if (!initialized_) {
    r = Initialize(gray, t, ground_mask, r);
    ++frame_index_;
    return r;
  }
  const auto t0 = Clock::now();
  SE3 T;
  std::string why;
  int inliers = 0;
  r.tracked = LinkedTracks();
  const bool posed = EstimatePose(&T, &inliers, &why);
  r.times.pose_ms = Ms(t0, Clock::now());
  r.inliers = inliers;
  if (!posed || inliers < o_.weak_inliers) {
    r.state = TrackingState::kLost;
    r.reason = posed ? std::to_string(inliers) + " inliers" : why;
    ++stats_.losses;
    ++segment_;
    Reset();
    ++frame_index_;
    return r;
  }
  velocity_ = T * T_C_W_last_.Inverse();
  have_velocity_ = true;
  T_C_W_last_ = T;
  r.state = inliers >= o_.ok_inliers ? TrackingState::kOk : TrackingState::kWeak;
  if (r.state == TrackingState::kWeak) r.reason = std::to_string(inliers) + " inliers (< " + std::to_string(o_.ok_inliers) + ")";

  // Keyframe selection, layer 1: the optical-flow distance since the last keyframe.
  std::vector<double> flow;
  int linked = 0;
  for (const auto& tr : tracks_) {
    flow.push_back(cv::norm(tr.uv - tr.uv_last_kf));
    linked += tr.point >= 0;
  }
  r.flow_px = MedianOf(flow);
  const bool layer1 = r.flow_px > o_.keyframe_flow * gray.cols || linked < o_.keyframe_tracked_ratio * tracked_at_last_kf_ ||
                      r.state == TrackingState::kWeak;
  if (layer1) {
    ++stats_.layer1_passed;
    MakeKeyframe(gray, t, ground_mask, &r);
  } else {
    ++stats_.layer1_rejected;
  }
  r.T_W_C = T_C_W_last_.Inverse();
  r.segment = segment_;
  ++frame_index_;
  return r;
}

}  // namespace tenax
