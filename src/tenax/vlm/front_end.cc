#include "tenax/vlm/front_end.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <thread>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <tbb/parallel_invoke.h>

#include "tenax/vlm/ground_scale.h"
#include "tenax/vlm/pnp.h"
#include "tenax/vlm/pure_rotation.h"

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

const char* ExecutionModeName(ExecutionMode m) {
  switch (m) {
    case ExecutionMode::kSerial: return "serial";
    case ExecutionMode::kPfb: return "pfb";
    case ExecutionMode::kPmc: return "pmc";
  }
  return "?";
}

std::optional<ExecutionMode> ParseExecutionMode(const std::string& name) {
  for (ExecutionMode m : {ExecutionMode::kSerial, ExecutionMode::kPfb, ExecutionMode::kPmc}) {
    if (name == ExecutionModeName(m)) return m;
  }
  return std::nullopt;
}

FrontEnd::~FrontEnd() {
  if (job_done_.valid()) job_done_.wait();
}

std::shared_ptr<const KeyframeView> FrontEnd::view(int keyframe) const {
  auto it = views_.find(keyframe);
  return it == views_.end() ? nullptr : it->second;
}

FrontEnd::FrontEnd(const PinholeCamera& camera, FrontEndOptions options, std::shared_ptr<const Vocabulary> vocabulary)
    : camera_(camera), o_(options), vocabulary_(std::move(vocabulary)) {
  focal_ = 0.5 * (camera_.fx + camera_.fy);
  if (o_.mode == ExecutionMode::kPmc) {
    const int cores = static_cast<int>(std::thread::hardware_concurrency());
    const int threads = o_.mapping_threads > 0 ? o_.mapping_threads : std::max(1, cores - 1);
    arena_ = std::make_unique<tbb::task_arena>(threads);
  }
  o_.two_view.focal_px = focal_;
  const double w = camera_.width > 0 ? camera_.width : 640.0;
  o_.max_tracks = std::max(100, static_cast<int>(o_.max_tracks * std::min(1.0, w / 640.0)));
  o_.min_track_spacing_px *= std::max(0.5, w / 640.0);
}

PnpOptions FrontEnd::FramePnpOptions() const {
  PnpOptions po;
  po.threshold_px = o_.pnp_threshold_px;
  po.focal_px = focal_;
  po.min_inliers = o_.weak_inliers;
  po.recheck_px = o_.pnp_threshold_px;
  return po;
}

BaOptions FrontEnd::PoseRefineOptions() const {
  BaOptions bo;
  bo.focal_px = focal_;
  bo.huber_px = o_.pnp_threshold_px;
  bo.max_iterations = 10;
  return bo;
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

std::optional<std::string> FrontEnd::CheckFrame(const cv::Mat& gray, double t, double* mean_out,
                                                double* stddev_out) const {
  if (gray.empty()) return std::string("empty image");
  if (gray.type() != CV_8UC1) return std::string("not an 8-bit gray image");
  if (camera_.width > 0 && (gray.cols != camera_.width || gray.rows != camera_.height)) {
    return "image is " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows) + ", calibration " +
           std::to_string(camera_.width) + "x" + std::to_string(camera_.height);
  }
  if (!(t > last_t_)) return "timestamp " + std::to_string(t) + " not after the previous " + std::to_string(last_t_);
  cv::Scalar mean, stddev;
  cv::meanStdDev(gray, mean, stddev);
  *mean_out = mean[0];
  *stddev_out = stddev[0];
  if (mean[0] < o_.min_mean) return "too dark (mean grey " + std::to_string(mean[0]) + ")";
  if (mean[0] > o_.max_mean) return "saturated (mean grey " + std::to_string(mean[0]) + ")";
  if (stddev[0] < o_.min_stddev) return "textureless (grey stddev " + std::to_string(stddev[0]) + ")";
  return std::nullopt;
}

void FrontEnd::Reset() {
  ClearMap();
  ClearTracking();
}

void FrontEnd::ClearMap() {
  CollectMappingJob(/*discard=*/true, nullptr);
  HandOver(/*all=*/true);
  map_.Clear();
  metric_ = false;
  scale_confirmed_ = false;
  refused_correction_.reset();
  keyframes_since_scale_ = 0;
  floor_pairs_.clear();
  floor_views_.clear();
}

void FrontEnd::ClearTracking() {
  floor_tracking_since_ = -1.0;
  init_frames_.clear();
  tracks_.clear();
  initialized_ = false;
  have_velocity_ = false;
  have_reference_ = false;
}

void FrontEnd::GiveUpLostMap() {
  if (!recently_lost_) return;
  recently_lost_ = false;
  ClearMap();
  NextSegment();
  ++stats_.lost_maps_given_up;
}

void FrontEnd::NextSegment() {
  ++segment_;
  if (blind_lost_segment_ >= 0) blind_after_[segment_] = blind_lost_segment_;
  blind_lost_segment_ = -1;
}

Eigen::Vector3d FrontEnd::MapUp() const {
  // Keyframe 0, at the origin of every map (both initialisations), stands on the floor.
  return -o_.ground_motion.FloorNormalInCamera();
}

bool FrontEnd::FloorScaleUsable() const { return o_.floor_scale && o_.camera_height_m > 0; }

FrontEnd::MappingJob::FloorTask FrontEnd::FloorTaskFor(int keyframe, const cv::Mat& gray, const cv::Mat& mask) const {
  MappingJob::FloorTask task;
  task.to = keyframe;
  task.gray = gray.clone();
  task.mask = mask.clone();
  const Keyframe* b = map_.keyframe(keyframe);
  if (!b) return task;
  // The latest kept floor at least floor_pair_min_s older, else the oldest kept.
  int from = -1;
  for (const auto& [k, view] : floor_views_) {
    const Keyframe* a = map_.keyframe(k);
    if (k == keyframe || !a || view->empty() || a->t >= b->t) continue;
    if (from < 0 || b->t - a->t >= o_.floor_pair_min_s) from = k;
  }
  if (from < 0) return task;
  task.from = from;
  task.previous = floor_views_.at(from);
  task.T_B_A = b->T_C_W * map_.keyframe(from)->T_C_W.Inverse();
  return task;
}

void FrontEnd::RunFloorTask(MappingJob* job, const PinholeCamera& camera, const FrontEndOptions& o) {
  MappingJob::FloorTask& f = *job->floor;
  const auto t0 = Clock::now();
  auto view = std::make_shared<const FloorView>(PrepareFloorView(f.gray, f.mask, o.floor_scale_options));
  if (f.previous && !view->empty()) {
    f.tried = true;
    auto fit = EstimateFloorBaseline(*f.previous, *view, camera, f.T_B_A, o.ground_motion.FloorNormalInCamera(),
                                     o.camera_height_m, o.floor_scale_options);
    if (fit) {
      f.baseline_m = fit->baseline_m;
      if (f.ba_pair) {
        job->ba.baselines.push_back(
            {f.ba_pair->first, f.ba_pair->second, fit->baseline_m, o.floor_baseline_sigma * fit->baseline_m});
      }
    }
  }
  f.view = std::move(view);
  f.gray.release();
  f.mask.release();
  f.ms = Ms(t0, Clock::now());
}

std::optional<std::pair<double, int>> FrontEnd::FloorMotionScale(const std::vector<int>& keyframes) const {
  const std::set<int> in(keyframes.begin(), keyframes.end());
  std::vector<double> ratios;
  for (int k : keyframes) {
    auto it = floor_pairs_.find(k);
    if (it == floor_pairs_.end() || !in.count(it->second.from)) continue;
    const Keyframe* a = map_.keyframe(it->second.from);
    const Keyframe* b = map_.keyframe(k);
    if (!a || !b) continue;
    const double map_baseline = (b->T_C_W.Inverse().translation() - a->T_C_W.Inverse().translation()).norm();
    if (map_baseline > 0) ratios.push_back(it->second.baseline_m / map_baseline);
  }
  if (static_cast<int>(ratios.size()) < std::max(1, o_.floor_scale_min_pairs)) return std::nullopt;
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  return std::make_pair(ratios[ratios.size() / 2], static_cast<int>(ratios.size()));
}

bool FrontEnd::TrackOnFloor(const cv::Mat& gray, double t, const cv::Mat& mask, SE3* T_C_W, std::string* why) {
  if (!o_.floor_tracking || !FloorScaleUsable() || !FloorPlaneKnown(mask) || !metric_) return false;
  if (floor_tracking_since_ >= 0 && t - floor_tracking_since_ > o_.floor_tracking_max_s) {
    *why = "floor tracking for " + std::to_string(t - floor_tracking_since_) + " s (at most " +
           std::to_string(o_.floor_tracking_max_s) + ")";
    return false;
  }
  // The latest keyframe whose floor is kept.
  const Keyframe* reference = nullptr;
  std::shared_ptr<const FloorView> floor;
  for (auto it = floor_views_.rbegin(); it != floor_views_.rend(); ++it) {
    const Keyframe* k = map_.keyframe(it->first);
    if (k && it->second && !it->second->empty()) {
      reference = k;
      floor = it->second;
      break;
    }
  }
  if (!reference) return false;
  const FloorView view = PrepareFloorView(gray, mask, o_.floor_scale_options);
  const SE3 guess = have_velocity_ ? velocity_ * T_C_W_last_ : T_C_W_last_;
  auto fit = AlignFloorPlanar(*floor, view, camera_, guess * reference->T_C_W.Inverse(),
                              o_.ground_motion.FloorNormalInCamera(), o_.camera_height_m, o_.floor_scale_options);
  if (!fit) {
    *why = fit.error().message;
    return false;
  }
  const SE3 T = fit->T_B_A * reference->T_C_W;
  const double jump = (T.Inverse().translation() - guess.Inverse().translation()).norm();
  if (fit->zncc < o_.floor_tracking_min_zncc || jump > o_.floor_tracking_max_jump_m) {
    *why = "floor tracking: the floor agrees with keyframe " + std::to_string(reference->id) + "'s to ZNCC " +
           std::to_string(fit->zncc) + ", " + std::to_string(jump) + " m from the motion model's guess";
    return false;
  }
  *T_C_W = T;
  *why = "floor tracking: ZNCC " + std::to_string(fit->zncc) + " with keyframe " + std::to_string(reference->id) +
         "'s floor";
  if (floor_tracking_since_ < 0) floor_tracking_since_ = t;
  ++stats_.floor_tracked_frames;
  return true;
}

void FrontEnd::TrackKlt(const std::vector<cv::Mat>& prev_pyramid, const std::vector<cv::Mat>& pyr, const cv::Mat& gray,
                        StageTimes* times) {
  const auto t0 = Clock::now();
  if (tracks_.empty() || prev_pyramid.empty()) return;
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
  cv::calcOpticalFlowPyrLK(prev_pyramid, pyr, p0, p1, st, err, win, o_.klt_levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  back = p0;
  cv::calcOpticalFlowPyrLK(pyr, prev_pyramid, p1, back, st_back, err, win, o_.klt_levels, crit,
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
  times->klt_ms += Ms(t0, Clock::now());
}

bool FrontEnd::LightStepped() const {
  if (!(o_.klt_photometric_retry > 0) || prev_gray_.empty()) return false;
  if (!(prev_stddev_ > 0 && frame_stddev_ > 0 && prev_mean_ > 0 && frame_mean_ > 0)) return false;
  const auto ratio = [](double a, double b) { return std::max(a / b, b / a); };
  return std::max(ratio(prev_stddev_, frame_stddev_), ratio(prev_mean_, frame_mean_)) >= o_.klt_photometric_step;
}

void FrontEnd::RetryKltMatchedInGrey(std::vector<FeatureTrack> before, const std::vector<cv::Mat>& pyramid,
                                     const cv::Mat& gray, const GreyMap& klt_map, StageTimes* times) {
  if (before.empty()) return;
  if (static_cast<double>(tracks_.size()) >= o_.klt_photometric_retry * static_cast<double>(before.size())) return;
  ++stats_.klt_photometric_retries;
  // This frame as KLT sees it (klt_map is linear; saturation aside).
  const GreyMap onto = MapOntoStatistics(prev_mean_, prev_stddev_, klt_map.gain * frame_mean_ + klt_map.offset,
                                         klt_map.gain * frame_stddev_);
  std::vector<cv::Mat> prev;
  cv::buildOpticalFlowPyramid(onto.Apply(prev_gray_), prev, cv::Size(o_.klt_window, o_.klt_window), o_.klt_levels);
  std::vector<FeatureTrack> first = std::move(tracks_);
  tracks_ = std::move(before);
  TrackKlt(prev, pyramid, gray, times);
  if (tracks_.size() > first.size()) {
    ++stats_.klt_photometric_recoveries;
  } else {
    tracks_ = std::move(first);
  }
}

Features FrontEnd::DetectInitializationFeatures() const {
  Features f = DetectGridOrb(feature_image_, o_.features);
  if (o_.init_floor_fast_threshold <= 0) return f;
  const double sparse = o_.init_sparse_fraction * FeatureBudget(feature_image_.size(), o_.features);
  if (static_cast<double>(f.keypoints.size()) >= sparse) return f;
  FeatureOptions floor = o_.features;
  floor.floor_fast_threshold = o_.init_floor_fast_threshold;
  return DetectGridOrb(feature_image_, floor);
}

void FrontEnd::StartInitialization(double t, Features features) {
  have_reference_ = true;
  ref_t_ = t;
  ref_frames_ = 0;
  ref_features_ = std::move(features);
  tracks_.clear();
  init_frames_.clear();
  for (size_t i = 0; i < ref_features_.keypoints.size(); ++i) {
    FeatureTrack tr;
    tr.uv = ref_features_.keypoints[i].pt;
    tr.origin_feature = static_cast<int>(i);
    tr.x_origin = Normalized(tr.uv);
    tr.uv_last_kf = tr.uv;
    tracks_.push_back(tr);
  }
}

std::optional<Eigen::Quaterniond> FrontEnd::OrientationBeforeMap() {
  if (o_.orientation_before_map_px <= 0 || stats_.initializations > 0 || !rotation_chain_) return std::nullopt;
  if (!have_reference_) return R_first_ref_;  // the first frame: it becomes the first reference
  std::vector<Eigen::Vector3d> b_ref, b_cur;
  b_ref.reserve(tracks_.size());
  b_cur.reserve(tracks_.size());
  for (const auto& tr : tracks_) {
    b_ref.push_back(tr.x_origin.homogeneous());
    b_cur.push_back(Normalized(tr.uv).homogeneous());
  }
  PureRotationOptions po;
  po.threshold_rad = o_.orientation_before_map_px / camera_.fx;
  const PureRotation turn = FitPureRotation(b_ref, b_cur, po);
  if (!turn.ok) {
    rotation_chain_ = false;  // parallax (or too few tracks): the orientation is the map's to find
    return std::nullopt;
  }
  return R_first_ref_ * turn.R_C_R.inverse();
}

bool FrontEnd::FloorPlaneKnown(const cv::Mat& mask) const {
  return o_.camera_mount_known && o_.camera_height_m > 0 && !mask.empty();
}

bool FrontEnd::MakesFloorPoints(int inliers, const cv::Mat& mask) const {
  return o_.floor_points_at_keyframes && metric_ && inliers < o_.floor_points_below_inliers && FloorPlaneKnown(mask);
}

std::vector<FloorPoint> FrontEnd::FloorCorners(const std::vector<cv::KeyPoint>& keypoints, const cv::Mat& mask) const {
  const int margin = std::max(1, static_cast<int>(std::lround(o_.floor_margin_px * mask.cols / 640.0)));
  return PointsOnFloor(keypoints, FloorInterior(mask, margin), camera_, o_.ground_motion.FloorNormalInCamera(),
                       o_.camera_height_m, o_.floor_max_range * o_.camera_height_m);
}

int FrontEnd::AddFloorPoint(Keyframe* kf, int feature, const Eigen::Vector3d& p_C) {
  const cv::KeyPoint& kp = kf->features.keypoints[feature];
  MapPoint p;
  p.p_W = kf->T_C_W.Inverse() * p_C;
  p.octave = kp.octave;
  p.reference_distance = p_C.norm();
  p.ground_votes = 1;
  p.placed_on_floor = true;
  const int pid = map_.AddPoint(std::move(p));
  map_.AddObservation(pid, kf->id, Normalized(kp.pt));
  kf->point_of_feature[feature] = pid;
  ++stats_.floor_points;
  ++stats_.points_created;
  return pid;
}

bool FrontEnd::InitializeOnFloor(const cv::Mat& gray, double t, const cv::Mat& mask, const Features& features,
                                 TrackResult* r) {
  const std::vector<FloorPoint> floor = FloorCorners(features.keypoints, mask);
  if (static_cast<int>(floor.size()) < o_.floor_init_min_points) return false;
  // The new map takes over from a lost one still kept (reacquire_seconds).
  GiveUpLostMap();
  r->segment = segment_;
  map_.Clear();
  floor_pairs_.clear();
  floor_views_.clear();
  ref_floor_view_ = FloorView{};
  have_reference_ = false;
  init_frames_.clear();
  tracks_.clear();
  // Keyframe 0 at the origin; its floor corners on the floor plane, in metres.
  Keyframe k0;
  k0.frame_index = frame_index_;
  k0.tracking_run = tracking_run_;
  k0.t = t;
  k0.features = features;
  k0.point_of_feature.assign(k0.features.keypoints.size(), -1);
  const int id0 = map_.AddKeyframe(std::move(k0));
  Keyframe* kf = map_.keyframe(id0);
  for (const FloorPoint& f : floor) tracks_.push_back(TrackFrom(*kf, f.keypoint, AddFloorPoint(kf, f.keypoint, f.p_C)));
  metric_ = true;
  scale_confirmed_ = false;  // the first check of its scale is free (UpdateScale)
  refused_correction_.reset();
  keyframes_since_scale_ = 0;
  // Place recognition, and the keyframe's job (its floor for the next pair, loops to older
  // segments), applied at once.
  std::optional<MappingJob::FloorTask> floor_task;
  if (FloorScaleUsable()) floor_task = FloorTaskFor(id0, gray, mask);
  BowVector bow = vocabulary_ ? vocabulary_->Transform(kf->features.descriptors) : BowVector{};
  std::vector<std::shared_ptr<const KeyframeView>> refs = EnterKeyframe(id0, -1, std::move(bow));
  r->references = static_cast<int>(refs.size());
  LaunchMappingJob(PrepareMappingJob(id0, std::move(refs), false, std::move(floor_task)), &r->times);
  CollectMappingJob(false, &r->times);
  T_C_W_last_ = SE3();
  t_last_pose_ = t;
  have_velocity_ = false;
  initialized_ = true;
  ++stats_.initializations;
  ++stats_.floor_initializations;
  ++stats_.keyframes;
  AddNewTracks(map_.keyframe(id0), cv::Mat());  // its floor corners are points already
  for (auto& tr : tracks_) tr.uv_last_kf = tr.uv;
  tracked_at_last_kf_ = LinkedTracks();
  r->state = TrackingState::kOk;
  r->initialized_now = true;
  r->keyframe = true;
  r->T_W_C = SE3();
  SetReference(r);
  r->inliers = r->tracked = tracked_at_last_kf_;
  r->reason = "floor initialisation, " + std::to_string(floor.size()) + " points on the floor of " +
              std::to_string(features.keypoints.size()) + " corners";
  return true;
}

TrackResult FrontEnd::Initialize(const cv::Mat& gray, double t, const cv::Mat& mask, TrackResult r) {
  const auto t0 = Clock::now();
  r.state = TrackingState::kInitializing;
  std::optional<Features> detected;
  if (o_.floor_initialisation && FloorPlaneKnown(mask)) {
    detected = DetectInitializationFeatures();
    if (InitializeOnFloor(gray, t, mask, *detected, &r)) {
      r.times.init_ms = Ms(t0, Clock::now());
      return r;
    }
  }
  r.R_first_C = OrientationBeforeMap();
  if (!have_reference_ || tracks_.size() < static_cast<size_t>(o_.two_view.min_points) ||
      ++ref_frames_ > o_.init_max_frames) {
    if (r.R_first_C) R_first_ref_ = *r.R_first_C;  // the chain goes on from the new reference
    StartInitialization(t, detected ? std::move(*detected) : DetectInitializationFeatures());
    ref_mask_ = mask.empty() ? cv::Mat() : mask.clone();
    ref_floor_view_ = FloorScaleUsable() ? PrepareFloorView(gray, mask, o_.floor_scale_options) : FloorView{};
    r.reason = "new initialisation reference (" + std::to_string(tracks_.size()) + " features)";
    r.times.init_ms = Ms(t0, Clock::now());
    return r;
  }
  std::vector<double> flow;
  for (const auto& tr : tracks_) flow.push_back(cv::norm(tr.uv - tr.uv_last_kf));
  r.flow_px = MedianOf(flow);
  // The frame's tracks, to localise it in the map once there is one.
  std::vector<std::pair<int, cv::Point2f>> seen;
  seen.reserve(tracks_.size());
  for (const auto& tr : tracks_) seen.push_back({tr.origin_feature, tr.uv});
  init_frames_.push_back({t, std::move(seen)});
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
  // The new map takes over from a lost one still kept (reacquire_seconds).
  GiveUpLostMap();
  r.segment = segment_;
  // The map: keyframe 0 at the origin, keyframe 1 at the two-view pose (unit baseline).
  map_.Clear();
  Keyframe k0;
  k0.frame_index = frame_index_ - ref_frames_;
  k0.tracking_run = tracking_run_;
  k0.t = ref_t_;
  k0.features = ref_features_;
  k0.point_of_feature.assign(k0.features.keypoints.size(), -1);
  const int id0 = map_.AddKeyframe(std::move(k0));
  Keyframe k1;
  k1.frame_index = frame_index_;
  k1.tracking_run = tracking_run_;
  k1.t = t;
  k1.T_C_W = init->T_C1_C0;
  const int id1 = map_.AddKeyframe(std::move(k1));
  floor_pairs_.clear();
  floor_views_.clear();
  if (!ref_floor_view_.empty()) {
    floor_views_[id0] = std::make_shared<const FloorView>(std::move(ref_floor_view_));
    ref_floor_view_ = FloorView{};
  }
  std::optional<MappingJob::FloorTask> floor;
  if (FloorScaleUsable()) floor = FloorTaskFor(id1, gray, mask);
  std::vector<FeatureTrack> kept;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    if (!init->good[i]) continue;
    FeatureTrack tr = tracks_[i];
    MapPoint p;
    p.p_W = init->points_C0[i];
    p.octave = ref_features_.keypoints[tr.origin_feature].octave;
    p.reference_distance = p.p_W.norm();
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
  // This frame's corners, detected already when the floor initialisation was tried on it.
  kf1->features = detected ? std::move(*detected) : DetectInitializationFeatures();
  kf1->point_of_feature.assign(kf1->features.keypoints.size(), -1);
  // Bags of words from the detected corners only, as for every frame layer 2 looks at.
  BowVector bow1 = vocabulary_ ? vocabulary_->Transform(kf1->features.descriptors) : BowVector{};
  AttachTracksToFeatures(kf1, feature_image_);
  // Both keyframes go to place recognition; keyframe 1's job (structure-only BA, the constraint
  // to keyframe 0, loops to older segments) is applied at once: tracking starts on its result.
  views_[id0] = MakeView(*map_.keyframe(id0));
  std::vector<std::shared_ptr<const KeyframeView>> refs = EnterKeyframe(id1, id0, std::move(bow1));
  if (vocabulary_) places_.Add(id0, vocabulary_->Transform(map_.keyframe(id0)->features.descriptors));
  r.references = static_cast<int>(refs.size()) - 1;
  LaunchMappingJob(PrepareMappingJob(id1, std::move(refs), true, std::move(floor)), &r.times);
  CollectMappingJob(false, &r.times);
  T_C_W_last_ = map_.keyframe(id1)->T_C_W;
  t_last_pose_ = t;
  have_velocity_ = false;
  initialized_ = true;
  ++stats_.initializations;
  stats_.keyframes += 2;
  AddNewTracks(map_.keyframe(id1), mask);
  for (auto& tr : tracks_) tr.uv_last_kf = tr.uv;
  tracked_at_last_kf_ = LinkedTracks();
  r.rescaled = UpdateScale();
  LocaliseInitialisationFrames(id0);
  r.state = TrackingState::kOk;
  r.initialized_now = true;
  r.keyframe = true;
  r.T_W_C = map_.keyframe(id1)->T_C_W.Inverse();
  SetReference(&r);
  r.inliers = r.tracked = tracked_at_last_kf_;
  r.reason = std::string(init->used_homography ? "homography" : "essential") + " initialisation, " +
             std::to_string(init->triangulated) + " points, parallax " + std::to_string(init->median_parallax_deg) +
             " deg, model inliers " + std::to_string(init->used_homography ? init->inliers_h : init->inliers_e) +
             " of " + std::to_string(x0.size()) + " tracks" +
             cv::format(", GRIC homography %.0f, essential %.0f, rotation %.0f", init->gric_h, init->gric_e,
                        init->gric_rotation);
  r.times.init_ms = Ms(t0, Clock::now());
  return r;
}

bool FrontEnd::EstimatePose(double t, SE3* T_C_W, int* inliers, std::string* reason) {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> xs;
  std::vector<int> idx;  // the track of each point
  for (size_t i = 0; i < tracks_.size(); ++i) {
    const FeatureTrack& tr = tracks_[i];
    if (tr.point < 0) continue;
    const MapPoint* p = map_.point(tr.point);
    if (!p || p->bad) continue;
    points.push_back(p->p_W);
    xs.push_back(Normalized(tr.uv));
    idx.push_back(static_cast<int>(i));
  }
  *inliers = 0;
  if (points.size() < 6) {
    *reason = std::to_string(points.size()) + " map points tracked";
    return false;
  }
  // RANSAC from minimal samples, without the motion prior (a prior seeding OpenCV's iterative
  // refinement was seen to converge to poses that put the inliers behind the camera), keeping
  // only inliers in front of the camera (pnp.h). AP3P first; EPnP when AP3P's pose fails that test.
  PnpOptions po = FramePnpOptions();
  SE3 T;
  std::vector<int> best;
  int ransac_inliers = 0;
  for (const int method : {cv::SOLVEPNP_AP3P, cv::SOLVEPNP_EPNP}) {
    po.method = method;
    PnpInFront r = SolvePnpInFront(points, xs, po);
    if (!r.ok) continue;
    ransac_inliers = std::max(ransac_inliers, r.ransac_inliers);
    if (r.inliers.size() > best.size()) {
      best.swap(r.inliers);
      T = r.T_C_W;
    }
    if (static_cast<int>(best.size()) >= o_.ok_inliers) break;
  }
  const BaOptions bo = PoseRefineOptions();
  // The ground robot's prior ties this frame to the previous one (ground_motion_prior.h).
  PreviousPose previous{T_C_W_last_, t - t_last_pose_, o_.ground_motion, metric_, MapUp()};
  const PreviousPose* prior = o_.ground_motion.enabled ? &previous : nullptr;
  if (static_cast<int>(best.size()) < o_.ok_inliers) {
    // RANSAC found no good pose with the points in front (a mirrored pose "explained" them, as
    // seen on near-planar structure while turning, and on a map begun on the floor alone, where
    // RANSAC's pose had 185 inliers and 16 of them in front): refine the motion model's
    // prediction too, as ORB-SLAM's tracking with the motion model does, and keep whichever
    // pose has more points in front that fit.
    SE3 guess = have_velocity_ ? velocity_ * T_C_W_last_ : T_C_W_last_;
    std::vector<double> residual;
    RefinePose(&guess, points, xs, bo, &residual, prior);
    std::vector<int> fit;
    for (size_t k = 0; k < points.size(); ++k) {
      if ((guess * points[k]).z() > 0 && residual[k] <= o_.pnp_threshold_px) fit.push_back(static_cast<int>(k));
    }
    if (fit.size() > best.size()) {
      best.swap(fit);
      T = guess;
    }
  }
  if (static_cast<int>(best.size()) < o_.weak_inliers) {
    *reason = "PnP: " + std::to_string(best.size()) + " inliers in front of the camera (RANSAC " +
              std::to_string(ransac_inliers) + " of " + std::to_string(points.size()) + ")";
    *inliers = static_cast<int>(best.size());
    return false;
  }
  std::vector<Eigen::Vector3d> in_points;
  std::vector<Eigen::Vector2d> in_xs;
  for (int k : best) {
    in_points.push_back(points[k]);
    in_xs.push_back(xs[k]);
  }
  RefinePose(&T, in_points, in_xs, bo, nullptr, prior);
  // Re-classify every tracked point against the refined pose; outliers lose their map link.
  int n = 0;
  std::vector<bool> drop(tracks_.size(), false);
  for (size_t k = 0; k < idx.size(); ++k) {
    const Eigen::Vector3d c = T * points[k];
    const double e = c.z() > 0 ? focal_ * (c.head<2>() / c.z() - xs[k]).norm() : 1e9;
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

FrontEnd::FeatureTrack FrontEnd::TrackFrom(const Keyframe& kf, int feature, int point) const {
  FeatureTrack tr;
  tr.uv = kf.features.keypoints[feature].pt;
  tr.point = point;
  tr.origin_kf = kf.id;
  tr.origin_feature = feature;
  tr.x_origin = Normalized(tr.uv);
  return tr;
}

void FrontEnd::AddNewTracks(Keyframe* k, const cv::Mat& floor_mask) {
  const Keyframe& kf = *k;
  // Floor corners start as points on the floor plane (floor_points_at_keyframes).
  std::map<int, Eigen::Vector3d> on_floor;
  if (o_.floor_points_at_keyframes && metric_ && FloorPlaneKnown(floor_mask)) {
    for (const FloorPoint& f : FloorCorners(kf.features.keypoints, floor_mask)) on_floor[f.keypoint] = f.p_C;
  }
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
    const auto floor = on_floor.find(i);
    tracks_.push_back(TrackFrom(kf, i, floor == on_floor.end() ? -1 : AddFloorPoint(k, i, floor->second)));
  }
}

void FrontEnd::AttachTracksToFeatures(Keyframe* k, const cv::Mat& gray) {
  // Every tracked map point gets a keypoint of this keyframe, at the pyramid level its distance
  // predicts: a detected corner within 2 px at that level if there is a free one, else a
  // descriptor of its own computed where the track is. Every map point the keyframe observes can
  // then be matched by descriptor (constraints, place recognition) at a comparable scale.
  const cv::Size size = gray.size();
  cv::Mat kp_index(size, CV_32S, cv::Scalar(-1));
  for (size_t i = 0; i < k->features.keypoints.size(); ++i) {
    const cv::Point2f p = k->features.keypoints[i].pt;
    kp_index.at<int>(std::clamp(cvRound(p.y), 0, size.height - 1), std::clamp(cvRound(p.x), 0, size.width - 1)) =
        static_cast<int>(i);
  }
  const Eigen::Vector3d centre = k->T_C_W.Inverse().translation();
  std::vector<cv::Point2f> undescribed;
  std::vector<int> undescribed_point, undescribed_octave;
  for (const auto& tr : tracks_) {
    if (tr.point < 0) continue;
    const MapPoint* mp = map_.point(tr.point);
    if (!mp) continue;
    const int octave = std::clamp(static_cast<int>(std::lround(PredictedLevel(*mp, (mp->p_W - centre).norm()))), 0,
                                  o_.features.levels - 1);
    bool found = false;
    for (int dy = -2; dy <= 2 && !found; ++dy) {
      for (int dx = -2; dx <= 2 && !found; ++dx) {
        const int x = cvRound(tr.uv.x) + dx, y = cvRound(tr.uv.y) + dy;
        if (x < 0 || y < 0 || x >= size.width || y >= size.height) continue;
        const int i = kp_index.at<int>(y, x);
        if (i >= 0 && k->point_of_feature[i] < 0 && k->features.keypoints[i].octave == octave) {
          k->point_of_feature[i] = tr.point;
          found = true;
        }
      }
    }
    if (!found) {
      undescribed.push_back(tr.uv);
      undescribed_point.push_back(tr.point);
      undescribed_octave.push_back(octave);
    }
  }
  Features extra = DescribeAt(gray, undescribed, o_.features, undescribed_octave);
  if (extra.keypoints.empty()) return;
  for (const cv::KeyPoint& kp : extra.keypoints) {
    k->features.keypoints.push_back(kp);
    k->point_of_feature.push_back(undescribed_point[kp.class_id]);
  }
  if (k->features.descriptors.empty()) {
    k->features.descriptors = extra.descriptors;
  } else {
    cv::vconcat(k->features.descriptors, extra.descriptors, k->features.descriptors);
  }
}

double FrontEnd::PredictedLevel(const MapPoint& p, double distance) const {
  return PredictedLevel(p.octave, p.reference_distance, distance);
}

double FrontEnd::PredictedLevel(int octave, double reference_distance, double distance) const {
  if (!(distance > 0) || !(reference_distance > 0)) return octave;
  return octave + std::log(reference_distance / distance) / std::log(static_cast<double>(o_.features.scale_factor));
}

std::optional<FrontEnd::SearchWindow> FrontEnd::WindowOf(const Eigen::Vector3d& p_C, double level) const {
  const std::optional<Eigen::Vector2d> projected = camera_.Project(p_C);
  if (!projected) return std::nullopt;
  const cv::Point2d uv(projected->x(), projected->y());
  if (uv.x < 0 || uv.y < 0 || uv.x >= camera_.width || uv.y >= camera_.height) return std::nullopt;
  if (level < -1.0 || level > o_.features.levels) return std::nullopt;  // a scale ORB's pyramid cannot match
  SearchWindow w;
  w.uv = uv;
  w.level = std::clamp(static_cast<int>(std::lround(level)), 0, o_.features.levels - 1);
  w.radius =
      o_.local_map_search_px * camera_.width / 640.0 * std::pow(static_cast<double>(o_.features.scale_factor), w.level);
  return w;
}

std::optional<double> FrontEnd::MedianDepth(const Keyframe& kf) const {
  std::vector<double> depth;
  for (int pid : kf.points) {
    if (const MapPoint* mp = map_.point(pid); mp && !mp->bad) {
      const double z = (kf.T_C_W * mp->p_W).z();
      if (z > 0) depth.push_back(z);
    }
  }
  if (depth.empty()) return std::nullopt;
  return MedianOf(std::move(depth));
}

std::vector<int> FrontEnd::LocalMapKeyframes(const Keyframe& kf, int previous, double median_depth) const {
  // The last keyframe's covisible ones (the map around the tracks) and the segment's keyframes
  // near this one in place and viewing direction (a place met again), nearest first.
  const SE3 T_W_C = kf.T_C_W.Inverse();
  const Eigen::Vector3d centre = T_W_C.translation(), axis = (T_W_C.rotation() * Eigen::Vector3d::UnitZ());
  const double radius = o_.local_map_radius * median_depth;
  const double min_cos = std::cos(o_.local_map_angle_deg * M_PI / 180.0);
  std::vector<std::pair<double, int>> near;
  for (const auto& [id, other] : map_.keyframes()) {
    if (id == kf.id) continue;
    const SE3 T_W_O = other.T_C_W.Inverse();
    const double d = (T_W_O.translation() - centre).norm();
    if (d <= radius && (T_W_O.rotation() * Eigen::Vector3d::UnitZ()).dot(axis) >= min_cos) near.emplace_back(d, id);
  }
  std::sort(near.begin(), near.end());
  std::vector<int> out;
  std::set<int> taken;
  auto take = [&](int id) {
    if (static_cast<int>(out.size()) < o_.local_map_keyframes && taken.insert(id).second) out.push_back(id);
  };
  if (previous >= 0) {
    take(previous);
    for (int k : map_.Covisible(previous, o_.loop_min_shared_points)) {
      if (static_cast<int>(out.size()) >= o_.local_map_keyframes / 2) break;
      take(k);
    }
  }
  for (const auto& [d, id] : near) take(id);
  return out;
}

int FrontEnd::SearchLocalMap(Keyframe* k, int previous, const cv::Mat& mask) {
  // The points the keyframe already observes (its tracks) and their scene depth.
  const std::set<int> seen(k->points.begin(), k->points.end());
  const std::optional<double> depth = MedianDepth(*k);
  if (!depth || k->features.keypoints.empty()) return 0;
  const double median_depth = *depth;
  // Every descriptor of each candidate point, from the local keyframes that see it (ordered by
  // point id, so that ties between points go the same way in every run).
  std::map<int, std::vector<const uchar*>> descriptors;
  for (int id : LocalMapKeyframes(*k, previous, median_depth)) {
    const Keyframe* o = map_.keyframe(id);
    for (size_t i = 0; i < o->point_of_feature.size(); ++i) {
      const int pid = o->point_of_feature[i];
      if (pid < 0 || seen.count(pid) || i >= static_cast<size_t>(o->features.descriptors.rows)) continue;
      const MapPoint* mp = map_.point(pid);
      if (!mp || mp->bad) continue;
      descriptors[pid].push_back(o->features.descriptors.ptr<uchar>(static_cast<int>(i)));
    }
  }
  if (descriptors.empty()) return 0;
  // The keyframe's free keypoints, for the radius search.
  const KeypointGrid grid(k->features.keypoints, camera_.width, camera_.height, 16.0,
                          [&](int i) { return k->point_of_feature[i] < 0; });
  const Eigen::Vector3d centre = k->T_C_W.Inverse().translation();
  // Each keypoint takes the point that describes it best.
  std::map<int, std::pair<int, int>> best_of_keypoint;  // keypoint -> (distance, point)
  for (const auto& [pid, point_descriptors] : descriptors) {
    const MapPoint* mp = map_.point(pid);
    const Eigen::Vector3d p_C = k->T_C_W * mp->p_W;
    if (p_C.z() <= 0.05 * median_depth) continue;
    const std::optional<SearchWindow> w = WindowOf(p_C, PredictedLevel(*mp, (mp->p_W - centre).norm()));
    if (!w) continue;
    NearestTwo nearest;
    grid.ForEachWithin(w->uv.x, w->uv.y, w->radius, [&](int i) {
      if (std::abs(k->features.keypoints[i].octave - w->level) > 1) return;
      int d = 256;
      for (const uchar* desc : point_descriptors)
        d = std::min(d, HammingDistance(desc, k->features.descriptors.ptr<uchar>(i)));
      nearest.Offer(d, i);
    });
    if (!nearest.Passes(o_.local_map_max_distance, o_.local_map_ratio)) continue;
    const int best = nearest.best, best_i = nearest.index;
    auto it = best_of_keypoint.find(best_i);
    if (it == best_of_keypoint.end() || best < it->second.first) best_of_keypoint[best_i] = {best, pid};
  }
  int found = 0;
  for (const auto& [i, match] : best_of_keypoint) {
    const int pid = match.second;
    const cv::Point2f uv = k->features.keypoints[i].pt;
    k->point_of_feature[i] = pid;
    map_.AddObservation(pid, k->id, Normalized(uv));
    if (MapPoint* p = map_.point(pid)) p->ground_votes += IsGround(mask, uv);
    if (static_cast<int>(tracks_.size()) < o_.max_tracks) tracks_.push_back(TrackFrom(*k, i, pid));
    ++found;
  }
  return found;
}

int FrontEnd::TriangulateWithNeighbours(Keyframe* k, const cv::Mat& mask) {
  if (o_.triangulation_neighbours <= 0 || k->features.descriptors.empty()) return 0;
  // One keyframe's side of the search: normalized coordinates, free keypoints (no map point, and
  // no candidate track started there, which may become one later) and, for a neighbour (where
  // points are looked for by projection), a grid of them.
  struct Side {
    Keyframe* kf = nullptr;
    Eigen::Vector3d centre;
    std::vector<Eigen::Vector2d> x;
    std::vector<uint8_t> free;
    std::unique_ptr<KeypointGrid> grid;
  };
  auto side_of = [&](Keyframe* kf, bool with_grid) {
    Side side;
    side.kf = kf;
    side.centre = kf->T_C_W.Inverse().translation();
    side.x.reserve(kf->features.keypoints.size());
    for (const cv::KeyPoint& kp : kf->features.keypoints) side.x.push_back(Normalized(kp.pt));
    side.free.resize(kf->point_of_feature.size());
    for (size_t i = 0; i < side.free.size(); ++i) side.free[i] = kf->point_of_feature[i] < 0;
    for (const FeatureTrack& tr : tracks_) {
      if (tr.point < 0 && tr.origin_kf == kf->id && tr.origin_feature >= 0 &&
          tr.origin_feature < static_cast<int>(side.free.size()))
        side.free[tr.origin_feature] = 0;
    }
    if (with_grid) {
      side.grid = std::make_unique<KeypointGrid>(kf->features.keypoints, camera_.width, camera_.height, 16.0,
                                                 [&](int i) { return side.free[i] != 0; });
    }
    return side;
  };
  Side self = side_of(k, false);
  // The neighbours: the most covisible keyframes with a baseline to this one.
  std::vector<Side> neighbours;
  for (int id : map_.Covisible(k->id, 1)) {
    if (static_cast<int>(neighbours.size()) >= o_.triangulation_neighbours) break;
    Keyframe* n = map_.keyframe(id);
    if (!n || n->features.descriptors.empty()) continue;
    const std::optional<double> depth_n = MedianDepth(*n);
    const Eigen::Vector3d c_n = n->T_C_W.Inverse().translation();
    if (!depth_n || (c_n - self.centre).norm() < o_.min_baseline_ratio * *depth_n) continue;
    neighbours.push_back(side_of(n, true));
  }
  const double min_parallax = o_.min_parallax_deg * M_PI / 180.0;
  const double scale = o_.features.scale_factor;
  // A point seen from this keyframe at `octave`, looked for in another neighbour: the free keypoint
  // near its projection, at the level its distance predicts (+-1), whose descriptor is within
  // the epipolar search's distance and ratio; -1 if none.
  auto find_in = [&](const Side& m, const Eigen::Vector3d& p_W, const uchar* descriptor, int octave,
                     double distance_k) {
    const Eigen::Vector3d p_C = m.kf->T_C_W * p_W;
    if (p_C.z() <= 0) return -1;
    const std::optional<SearchWindow> w = WindowOf(p_C, PredictedLevel(octave, distance_k, (p_W - m.centre).norm()));
    if (!w) return -1;
    NearestTwo nearest;
    m.grid->ForEachWithin(w->uv.x, w->uv.y, w->radius, [&](int i) {
      if (!m.free[i] || std::abs(m.kf->features.keypoints[i].octave - w->level) > 1) return;
      nearest.Offer(HammingDistance(descriptor, m.kf->features.descriptors.ptr<uchar>(i)), i);
    });
    return nearest.Passes(o_.epipolar.max_descriptor_distance, o_.epipolar.ratio) ? nearest.index : -1;
  };
  int created = 0;
  for (size_t ni = 0; ni < neighbours.size(); ++ni) {
    Side& n = neighbours[ni];
    const EpipolarView view_k{&k->features, &self.x, &self.free}, view_n{&n.kf->features, &n.x, &n.free};
    const SE3 T_N_K = n.kf->T_C_W * k->T_C_W.Inverse();
    for (const auto& [i, j] : MatchAlongEpipolarLines(view_k, view_n, T_N_K, focal_, scale, o_.epipolar)) {
      const Eigen::Vector3d p = TriangulateDlt(k->T_C_W, n.kf->T_C_W, self.x[i], n.x[j]);
      if (!p.allFinite() || ParallaxRad(p, self.centre, n.centre) < min_parallax) continue;
      const Eigen::Vector3d a = k->T_C_W * p, b = n.kf->T_C_W * p;
      if (a.z() <= 0 || b.z() <= 0) continue;
      const int octave_k = k->features.keypoints[i].octave, octave_n = n.kf->features.keypoints[j].octave;
      const double level_k = std::pow(scale, octave_k), level_n = std::pow(scale, octave_n);
      if (focal_ * (a.head<2>() / a.z() - self.x[i]).norm() > o_.max_reprojection_px * level_k) continue;
      if (focal_ * (b.head<2>() / b.z() - n.x[j]).norm() > o_.max_reprojection_px * level_n) continue;
      // The two distances must agree with the two pyramid levels (a corner seen twice as far is
      // detected one level of scale_factor^k finer), within 1.5 x scale_factor either way.
      const double distance_k = (p - self.centre).norm(), distance_n = (p - n.centre).norm();
      const double ratio_distance = distance_n / distance_k, ratio_octave = level_k / level_n;
      const double tolerance = 1.5 * scale;
      if (ratio_distance * tolerance < ratio_octave || ratio_distance > ratio_octave * tolerance) continue;
      // Two views always agree along the epipolar line, right or wrong: the point must be found
      // again in triangulation_confirmations other neighbours where it projects.
      std::vector<std::pair<size_t, int>> confirmed;  // (neighbour, keypoint)
      const uchar* descriptor = k->features.descriptors.ptr<uchar>(i);
      for (size_t mi = 0; mi < neighbours.size(); ++mi) {
        if (mi == ni) continue;
        const int found = find_in(neighbours[mi], p, descriptor, octave_k, distance_k);
        if (found >= 0) confirmed.push_back({mi, found});
      }
      if (static_cast<int>(confirmed.size()) < o_.triangulation_confirmations) continue;
      MapPoint mp;
      mp.p_W = p;
      mp.octave = octave_k;
      mp.reference_distance = distance_k;
      mp.ground_votes = IsGround(mask, k->features.keypoints[i].pt);
      const int pid = map_.AddPoint(std::move(mp));
      auto observe = [&](Side* side, int keypoint) {
        map_.AddObservation(pid, side->kf->id, side->x[keypoint]);
        side->kf->point_of_feature[keypoint] = pid;
        side->free[keypoint] = 0;
      };
      observe(&self, i);
      observe(&n, j);
      for (const auto& [mi, found] : confirmed) observe(&neighbours[mi], found);
      if (static_cast<int>(tracks_.size()) < o_.max_tracks) tracks_.push_back(TrackFrom(*k, i, pid));
      ++created;
    }
  }
  return created;
}

void FrontEnd::MakeKeyframe(const cv::Mat& gray, double t, const cv::Mat& mask, Features features, BowVector bow,
                            TrackResult* r) {
  // The previous keyframe's mapping job is applied first, then the scale, then this keyframe.
  CollectMappingJob(false, &r->times);
  r->rescaled = UpdateScale();
  const auto t0 = Clock::now();
  const int last_kf = map_.last_keyframe();
  Keyframe kf;
  kf.frame_index = frame_index_;
  kf.tracking_run = tracking_run_;
  kf.t = t;
  kf.T_C_W = T_C_W_last_;
  kf.features = std::move(features);
  kf.point_of_feature.assign(kf.features.keypoints.size(), -1);
  const int id = map_.AddKeyframe(std::move(kf));
  std::optional<MappingJob::FloorTask> floor;
  if (FloorScaleUsable() && !mask.empty()) floor = FloorTaskFor(id, gray, mask);
  Keyframe* k = map_.keyframe(id);
  const SE3 T_C_W = k->T_C_W;
  const Eigen::Vector3d c_now = T_C_W.Inverse().translation();
  int created = 0;
  for (auto& tr : tracks_) {
    const Eigen::Vector2d x = Normalized(tr.uv);
    if (tr.point >= 0) {
      map_.AddObservation(tr.point, id, x);
      if (MapPoint* p = map_.point(tr.point)) p->ground_votes += IsGround(mask, tr.uv);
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
    mp.octave = origin->features.keypoints[tr.origin_feature].octave;
    mp.reference_distance = (p - c_origin).norm();
    mp.ground_votes = IsGround(mask, tr.uv);
    const int pid = map_.AddPoint(std::move(mp));
    map_.AddObservation(pid, tr.origin_kf, tr.x_origin);
    map_.AddObservation(pid, id, x);
    map_.keyframe(tr.origin_kf)->point_of_feature[tr.origin_feature] = pid;
    tr.point = pid;
    ++created;
  }
  AttachTracksToFeatures(k, feature_image_);
  if (o_.search_local_map) stats_.points_refound += SearchLocalMap(k, last_kf, mask);
  const auto t_neighbours = Clock::now();
  const int from_neighbours = TriangulateWithNeighbours(k, mask);
  stats_.neighbour_triangulation_ms_total += Ms(t_neighbours, Clock::now());
  stats_.points_from_neighbours += from_neighbours;
  stats_.points_created += created + from_neighbours;
  // Floor points only while the map's points run out: in steady tracking the floor's corners
  // are triangulated as before (floor points at every keyframe cost the walks' scale, docs/VLM.md).
  AddNewTracks(k, MakesFloorPoints(r->inliers, mask) ? mask : cv::Mat());
  // Snapshot, place recognition, and the mapping job: the constraint to the last keyframe and
  // loop constraints to the reference keyframes, with the local bundle adjustment.
  const bool sequential = view(last_kf) != nullptr;
  std::vector<std::shared_ptr<const KeyframeView>> refs = EnterKeyframe(id, last_kf, std::move(bow));
  r->references = static_cast<int>(refs.size()) - (sequential ? 1 : 0);
  auto job = PrepareMappingJob(id, std::move(refs), sequential, std::move(floor));
  r->times.keyframe_ms = Ms(t0, Clock::now());
  job->apply_at_frame = frame_index_ + o_.mapping_delay_frames;
  LaunchMappingJob(std::move(job), &r->times);
  if (o_.mapping_delay_frames <= 0) CollectMappingJob(false, &r->times);
  for (auto& tr : tracks_) tr.uv_last_kf = tr.uv;
  tracked_at_last_kf_ = LinkedTracks();
  ++stats_.keyframes;
  ++keyframes_since_scale_;
  r->keyframe = true;
}

std::vector<std::shared_ptr<const KeyframeView>> FrontEnd::EnterKeyframe(int keyframe, int previous, BowVector bow) {
  views_[keyframe] = MakeView(*map_.keyframe(keyframe));
  std::vector<std::shared_ptr<const KeyframeView>> refs;
  if (auto p = view(previous)) refs.push_back(p);
  for (auto& v : ReferenceKeyframes(keyframe, bow)) refs.push_back(v);
  if (vocabulary_) places_.Add(keyframe, std::move(bow));
  return refs;
}

std::shared_ptr<const KeyframeView> FrontEnd::MakeView(const Keyframe& kf) const {
  auto v = std::make_shared<KeyframeView>();
  v->id = kf.id;
  v->segment = segment_;
  v->t = kf.t;
  v->T_C_W = kf.T_C_W;
  v->keypoints = kf.features.keypoints;
  v->descriptors = kf.features.descriptors.clone();
  v->point_of_feature = kf.point_of_feature;
  v->p_C.assign(kf.point_of_feature.size(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < kf.point_of_feature.size(); ++i) {
    const MapPoint* p = kf.point_of_feature[i] >= 0 ? map_.point(kf.point_of_feature[i]) : nullptr;
    if (!p || p->bad) {
      v->point_of_feature[i] = -1;
      continue;
    }
    v->p_C[i] = kf.T_C_W * p->p_W;
  }
  return v;
}

std::shared_ptr<const KeyframeView> FrontEnd::LoopReferenceView(std::shared_ptr<const KeyframeView> own) const {
  const int w = o_.loop_local_map_keyframes;
  if (w <= 0) return own;
  std::vector<std::shared_ptr<const KeyframeView>> neighbours;
  for (auto it = views_.lower_bound(own->id - w); it != views_.end() && it->first <= own->id + w; ++it) {
    neighbours.push_back(it->second);
  }
  return std::make_shared<const KeyframeView>(WithNeighbourPoints(*own, neighbours));
}

std::vector<Constraint> FrontEnd::SearchMergeLoops(int keyframe, const std::function<bool(int)>& candidate) const {
  std::vector<Constraint> loops;
  const std::shared_ptr<const KeyframeView> current = view(keyframe);
  const BowVector* bow = places_.bow(keyframe);
  if (!current || !bow || o_.reference_keyframes <= 0) return loops;
  std::vector<std::shared_ptr<const KeyframeView>> refs;
  for (const PlaceMatch& h : places_.Query(*bow, o_.reference_keyframes,
                                           [&](int k) { return k != keyframe && candidate(k); })) {
    if (auto v = view(h.keyframe)) refs.push_back(LoopReferenceView(v));
  }
  if (refs.empty()) return loops;
  for (Constraint& c : BuildConstraints(camera_, *current, refs, false, o_.constraints, o_.mode == ExecutionMode::kPmc)) {
    if (c.verified && c.kind == ConstraintKind::kLoop) loops.push_back(std::move(c));
  }
  return loops;
}

std::vector<std::shared_ptr<const KeyframeView>> FrontEnd::ReferenceKeyframes(int keyframe, const BowVector& bow) const {
  std::vector<std::shared_ptr<const KeyframeView>> refs;
  if (!vocabulary_ || bow.empty() || o_.reference_keyframes <= 0) return refs;
  // The keyframes of the local window (this segment's latest) are the new keyframe's neighbours,
  // not places to recognise; as in ORB-SLAM, a candidate must score at least as well as the least
  // similar of them (an adaptive threshold, so no absolute score is tuned).
  const std::vector<int> latest = map_.LatestKeyframes(o_.local_ba_keyframes + 1);
  const std::set<int> recent(latest.begin(), latest.end());
  double min_score = 1.0;
  for (int k : latest) {
    if (k == keyframe) continue;
    if (const BowVector* b = places_.bow(k)) min_score = std::min(min_score, Vocabulary::Score(bow, *b));
  }
  // A segment's first keyframes have no neighbours to compare with (the first is not in the
  // database yet when the second queries): geometric verification alone decides.
  if (recent.size() <= 2) min_score = 0.0;
  // Keyframes that share map points with this one are its neighbours too (the sequential chain
  // and the bundle adjustment already tie them): a loop is a place met again, not a neighbour.
  std::set<int> neighbours(recent);
  for (int k : map_.Covisible(keyframe, o_.loop_min_shared_points)) neighbours.insert(k);
  const auto hits =
      places_.Query(bow, o_.reference_keyframes, [&](int k) { return !neighbours.count(k) && k != keyframe; });
  for (const PlaceMatch& h : hits) {
    if (h.score < min_score) continue;
    // Another map's keyframe (a merge candidate) with its local map; one of this map as it is.
    if (auto v = view(h.keyframe)) refs.push_back(v->segment != segment_ ? LoopReferenceView(v) : v);
  }
  return refs;
}

std::unique_ptr<FrontEnd::MappingJob> FrontEnd::PrepareMappingJob(int keyframe,
                                                                  std::vector<std::shared_ptr<const KeyframeView>> refs,
                                                                  bool first_is_sequential,
                                                                  std::optional<MappingJob::FloorTask> floor) const {
  auto job = std::make_unique<MappingJob>();
  job->floor = std::move(floor);
  job->current = view(keyframe);
  job->references = std::move(refs);
  job->first_is_sequential = first_is_sequential;
  // The bundle adjustment window: the latest local_ba_keyframes keyframes; keyframes outside it
  // that see the window's points are held fixed, and so is the map's first keyframe (the gauge).
  const auto& kfs = map_.keyframes();
  const std::vector<int> window = map_.LatestKeyframes(o_.local_ba_keyframes);
  if (window.size() < 2) return job;
  const int first_kf = kfs.begin()->first;
  std::set<int> in_window(window.begin(), window.end());
  std::set<int> point_ids;
  for (int k : window) {
    for (int p : map_.keyframe(k)->points) {
      const MapPoint* mp = map_.point(p);
      if (mp && !mp->bad) point_ids.insert(p);
    }
  }
  BaProblem& pb = job->ba;
  std::map<int, int> pose_index;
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
  for (int p : point_ids) {
    const MapPoint* mp = map_.point(p);
    const int j = static_cast<int>(pb.points.size());
    pb.points.push_back(mp->p_W);
    job->points.push_back({p, j});
    for (const auto& o : mp->observations) {
      const bool local = in_window.count(o.keyframe) > 0;
      const int i = add_pose(o.keyframe, !local || o.keyframe == first_kf);
      pb.observations.push_back({i, j, o.x});
      job->obs_ids.push_back({p, o.keyframe});
    }
  }
  if (o_.ground_motion.enabled) {
    // The ground robot's prior between each window keyframe and the one before it: its tilt, and
    // once the floor's baselines hold the map's metres (ba_ground_lengths) its rise and slide.
    // Before that they are lengths in units that shrink with the map: where few keyframes held the
    // window's scale they pulled a young map to nothing (docs/BENCHMARKS.md, session 16).
    pb.ground = o_.ground_motion;
    pb.metric = o_.ba_ground_lengths && metric_ && FloorScaleUsable();
    pb.up_W = MapUp();
    for (int k : window) {
      auto it = kfs.find(k);
      if (it == kfs.begin()) continue;
      const auto before = std::prev(it);
      const int a = add_pose(before->first, in_window.count(before->first) == 0 || before->first == first_kf);
      pb.motion_pairs.push_back({a, pose_index.at(k), it->second.t - before->second.t});
    }
  }
  if (metric_ && FloorScaleUsable() && o_.floor_baseline_sigma > 0) {
    // The floor's metric baselines between window keyframes and their predecessors hold the
    // window's scale where its points cannot (facing a bare wall it collapses between scale
    // checks: docs/BENCHMARKS.md, session 17).
    for (int k : window) {
      auto it = floor_pairs_.find(k);
      if (it == floor_pairs_.end() || !map_.keyframe(it->second.from)) continue;
      const int before = it->second.from;
      const double length = it->second.baseline_m;
      const int a = add_pose(before, in_window.count(before) == 0 || before == first_kf);
      pb.baselines.push_back({a, pose_index.at(k), length, o_.floor_baseline_sigma * length});
    }
    // The new keyframe's own pair is aligned by the job itself, just before its BA.
    if (job->floor && job->floor->previous && in_window.count(keyframe) && map_.keyframe(job->floor->from)) {
      const int before = job->floor->from;
      job->floor->ba_pair = {add_pose(before, in_window.count(before) == 0 || before == first_kf),
                             pose_index.at(keyframe)};
    }
  }
  if (kfs.size() == 2) {
    // Two views, both fixed: only the points move (structure-only refinement); monocular BA
    // would otherwise shrink the young map.
    pb.pose_fixed.assign(pb.poses.size(), true);
  }
  for (const auto& [k, i] : pose_index) {
    if (!pb.pose_fixed[i]) job->free_poses.push_back({k, i});
  }
  return job;
}

void FrontEnd::RunMappingJob(MappingJob* job, const PinholeCamera& camera, const FrontEndOptions& o, double focal,
                             tbb::task_arena* arena) {
  auto bundle_adjust = [&] {
    if (job->floor) RunFloorTask(job, camera, o);
    const auto t0 = Clock::now();
    if (!job->ba.observations.empty()) {
      BaOptions bo;
      bo.focal_px = focal;
      bo.huber_px = o.max_reprojection_px;
      bo.max_iterations = o.ba_iterations;
      SolveBundleAdjustment(&job->ba, bo);
    }
    job->ba_ms = Ms(t0, Clock::now());
  };
  auto build_constraints = [&] {
    const auto t0 = Clock::now();
    if (job->current && !job->references.empty()) {
      job->constraints = BuildConstraints(camera, *job->current, job->references, job->first_is_sequential,
                                          o.constraints, o.mode == ExecutionMode::kPmc);
    }
    job->constraints_ms = Ms(t0, Clock::now());
  };
  if (o.mode == ExecutionMode::kPmc && arena) {
    arena->execute([&] { tbb::parallel_invoke(bundle_adjust, build_constraints); });
  } else {
    bundle_adjust();
    build_constraints();
  }
}

void FrontEnd::LaunchMappingJob(std::unique_ptr<MappingJob> job, StageTimes* times) {
  CollectMappingJob(false, times);
  job_ = std::move(job);
  MappingJob* j = job_.get();
  if (o_.mode == ExecutionMode::kSerial) {
    const auto t0 = Clock::now();
    RunMappingJob(j, camera_, o_, focal_, nullptr);
    if (times) times->mapping_ms += Ms(t0, Clock::now());
    return;
  }
  job_done_ = std::async(std::launch::async, [this, j] { RunMappingJob(j, camera_, o_, focal_, arena_.get()); });
}

void FrontEnd::CollectMappingJob(bool discard, StageTimes* times) {
  if (!job_) return;
  if (job_done_.valid()) {
    const auto t0 = Clock::now();
    job_done_.get();
    if (times) times->mapping_ms += Ms(t0, Clock::now());
  }
  std::unique_ptr<MappingJob> job = std::move(job_);
  ++stats_.jobs;
  stats_.ba_ms_total += job->ba_ms;
  stats_.constraints_ms_total += job->constraints_ms;
  for (const Constraint& c : job->constraints) {
    if (c.kind == ConstraintKind::kSequential) {
      ++stats_.sequential;
      stats_.sequential_verified += c.verified;
    } else {
      ++stats_.loop_candidates;
      stats_.loops_verified += c.verified;
    }
    constraints_.push_back(c);
  }
  if (job->current) job_constraints_[job->current->id] = job->constraints;
  if (const auto& f = job->floor) {
    stats_.floor_pairs_tried += f->tried;
    stats_.floor_scale_ms_total += f->ms;
    if (f->baseline_m) {
      ++stats_.floor_pairs_measured;
      floor_pairs_[f->to] = {f->from, *f->baseline_m};
      // Only the latest pairs are ever looked at.
      while (floor_pairs_.size() > static_cast<size_t>(4 * o_.scale_keyframes))
        floor_pairs_.erase(floor_pairs_.begin());
    }
    // The new floor is kept, and floors too old to pair with any later keyframe are let go.
    const Keyframe* to = map_.keyframe(f->to);
    if (to && f->view && !f->view->empty()) floor_views_[f->to] = f->view;
    for (auto it = floor_views_.begin(); it != floor_views_.end();) {
      const Keyframe* k = map_.keyframe(it->first);
      const bool old = !k || (to && to->t - k->t > 3.0 * o_.floor_pair_min_s);
      it = old ? floor_views_.erase(it) : std::next(it);
    }
  }
  if (discard) return;
  if (job->ba.residual_px.size() != job->ba.observations.size()) {
    HandOver(false);
    return;
  }
  const BaProblem& pb = job->ba;
  for (const auto& [k, i] : job->free_poses) {
    Keyframe* kf = map_.keyframe(k);
    if (!kf) continue;
    // The live pose keeps its place relative to the job's keyframe, which the BA moved.
    if (job->current && k == job->current->id) T_C_W_last_ = T_C_W_last_ * kf->T_C_W.Inverse() * pb.poses[i];
    kf->T_C_W = pb.poses[i];
  }
  for (const auto& [p, j] : job->points) {
    if (MapPoint* mp = map_.point(p)) mp->p_W = pb.points[j];
  }
  // Observations that no longer fit are removed; points left with fewer than two are culled.
  int culled = 0;
  for (size_t k = 0; k < pb.observations.size(); ++k) {
    if (pb.residual_px[k] > 2.0 * o_.max_reprojection_px) {
      MapPoint* mp = map_.point(job->obs_ids[k].first);
      if (!mp) continue;
      const bool was_bad = mp->bad;
      map_.RemoveObservation(job->obs_ids[k].first, job->obs_ids[k].second);
      culled += !was_bad && mp->bad;
    }
  }
  stats_.points_culled += culled;
  DropBadTracks();
  // The window's keyframes are seen again as they are now (refined poses and points) by later
  // constraints; the old snapshots stay valid for any job still holding them.
  for (const auto& [k, i] : job->free_poses) {
    if (const Keyframe* kf = map_.keyframe(k)) views_[k] = MakeView(*kf);
  }
  HandOver(false);
}

void FrontEnd::Finish() {
  CollectMappingJob(false, nullptr);
  HandOver(true);
}

void FrontEnd::HandOver(bool all) {
  // A metric map whose scale is not known yet may still be rescaled as a whole.
  if (!all && o_.camera_height_m > 0 && !metric_) return;
  const std::vector<int> latest = map_.LatestKeyframes(std::max(o_.local_ba_keyframes, o_.scale_keyframes) + 1);
  const std::set<int> moving(latest.begin(), latest.end());
  int previous = -1;
  for (const auto& [id, kf] : map_.keyframes()) {
    if (id <= handed_over_) {
      previous = id;
      continue;
    }
    if (!all && moving.count(id)) break;
    BackEndKeyframe b;
    b.id = id;
    const auto v = view(id);
    b.segment = v ? v->segment : segment_;
    b.t = kf.t;
    b.tracking_run = kf.tracking_run;
    b.T_C_W = kf.T_C_W;
    b.metric = metric_;
    if (const auto blind = blind_after_.find(b.segment); blind != blind_after_.end())
      b.blind_after_segment = blind->second;
    if (const Keyframe* prev = previous >= 0 ? map_.keyframe(previous) : nullptr) {
      b.previous = previous;
      b.T_Cprev_W = prev->T_C_W;
    }
    for (int p : kf.points) {
      const MapPoint* mp = map_.point(p);
      if (mp && !mp->bad) b.points.emplace_back(p, kf.T_C_W * mp->p_W);
    }
    b.median_depth = MedianDepth(kf).value_or(1.0);
    for (int other : map_.Covisible(id, o_.loop_min_shared_points)) b.covisible_older += other < id;
    b.keypoints = kf.features.keypoints;
    b.descriptors = kf.features.descriptors;
    b.point_of_feature.reserve(kf.point_of_feature.size());
    for (int p : kf.point_of_feature) {
      const MapPoint* mp = p >= 0 ? map_.point(p) : nullptr;
      b.point_of_feature.push_back(mp && !mp->bad ? p : -1);
    }
    if (auto it = job_constraints_.find(id); it != job_constraints_.end()) {
      b.constraints = std::move(it->second);
      job_constraints_.erase(it);
    }
    completed_.push_back(std::move(b));
    handed_over_ = id;
    previous = id;
  }
}

std::vector<BackEndKeyframe> FrontEnd::TakeCompletedKeyframes() {
  std::vector<BackEndKeyframe> out;
  out.swap(completed_);
  return out;
}

std::vector<FrontEnd::LateFrame> FrontEnd::TakeLateFrames() {
  std::vector<LateFrame> out;
  out.swap(late_);
  return out;
}

void FrontEnd::SetReference(TrackResult* r) const {
  if (!r->T_W_C) return;
  const int k = map_.last_keyframe();
  const Keyframe* kf = map_.keyframe(k);
  if (!kf) return;
  r->reference_keyframe = k;
  r->T_K_C = kf->T_C_W * *r->T_W_C;
  r->unit_factor = unit_factor(k);
}

double FrontEnd::unit_factor(int keyframe) const {
  auto it = unit_factor_.find(keyframe);
  return it == unit_factor_.end() ? 1.0 : it->second;
}

void FrontEnd::LocaliseInitialisationFrames(int keyframe0) {
  // The frames between the initialisation's two views followed the same tracks; the tracks that
  // became map points locate them in the new map (PnP in front of the camera, then refinement).
  std::map<int, int> point_of_reference_feature;
  for (const auto& tr : tracks_) {
    if (tr.point >= 0 && tr.origin_feature >= 0 && tr.origin_kf < 0)
      point_of_reference_feature[tr.origin_feature] = tr.point;
  }
  const Keyframe* k0 = map_.keyframe(keyframe0);
  if (!k0) return;
  PnpOptions po = FramePnpOptions();
  const BaOptions bo = PoseRefineOptions();
  // The last stored frame is the one that initialised (its pose is keyframe 1's).
  for (size_t f = 0; f + 1 < init_frames_.size(); ++f) {
    std::vector<Eigen::Vector3d> points;
    std::vector<Eigen::Vector2d> xs;
    for (const auto& [feature, uv] : init_frames_[f].second) {
      auto it = point_of_reference_feature.find(feature);
      if (it == point_of_reference_feature.end()) continue;
      const MapPoint* mp = map_.point(it->second);
      if (!mp || mp->bad) continue;
      points.push_back(mp->p_W);
      xs.push_back(Normalized(uv));
    }
    if (static_cast<int>(points.size()) < o_.weak_inliers) continue;
    po.method = cv::SOLVEPNP_AP3P;
    PnpInFront pnp = SolvePnpInFront(points, xs, po);
    if (!pnp.ok || static_cast<int>(pnp.inliers.size()) < o_.weak_inliers) continue;
    std::vector<Eigen::Vector3d> in_points;
    std::vector<Eigen::Vector2d> in_xs;
    for (int k : pnp.inliers) {
      in_points.push_back(points[k]);
      in_xs.push_back(xs[k]);
    }
    SE3 T = pnp.T_C_W;
    RefinePose(&T, in_points, in_xs, bo);
    LateFrame lf;
    lf.t = init_frames_[f].first;
    lf.segment = segment_;
    lf.reference_keyframe = keyframe0;
    lf.T_W_C = T.Inverse();
    lf.T_K_C = k0->T_C_W * lf.T_W_C;
    lf.unit_factor = unit_factor(keyframe0);
    late_.push_back(lf);
    ++stats_.late_frames;
  }
  init_frames_.clear();
}

bool FrontEnd::Relocalize(TrackResult* r) {
  ++stats_.relocalization_attempts;
  r->state = TrackingState::kLost;
  if (!vocabulary_) {
    r->reason = "lost; relocalisation needs a vocabulary";
    return false;
  }
  // The frame, matched by descriptor to the map's keyframes that place recognition proposes.
  Features f = DetectGridOrb(feature_image_, o_.features);
  const BowVector bow = vocabulary_->Transform(f.descriptors);
  const auto hits =
      places_.Query(bow, o_.relocalization_candidates, [&](int k) { return map_.keyframe(k) != nullptr; });
  std::vector<std::shared_ptr<const KeyframeView>> candidates;
  for (const PlaceMatch& h : hits) {
    if (auto v = view(h.keyframe)) candidates.push_back(std::move(v));
  }
  std::string why;
  const std::optional<VerifiedMatch> match = BestVerifiedMatch(f, candidates, 0, &why);
  if (!match) {
    r->reason = "lost; relocalisation: " + why;
    return false;
  }
  ResumeFrom(*match, f, r);
  ++stats_.relocalizations;
  r->relocalized = true;
  r->reason = "relocalised against keyframe " + std::to_string(match->view->id) + " (" + std::to_string(r->inliers) +
              " inliers)";
  return true;
}

std::vector<std::shared_ptr<const KeyframeView>> FrontEnd::LastKeyframeViews(int n) const {
  std::vector<std::shared_ptr<const KeyframeView>> views;
  for (auto it = map_.keyframes().rbegin(); it != map_.keyframes().rend() && static_cast<int>(views.size()) < n; ++it) {
    if (auto v = view(it->first)) views.push_back(std::move(v));
  }
  return views;
}

bool FrontEnd::Reacquire(TrackResult* r) {
  // The camera is most likely still where the map's last keyframes saw it (a blackout lasts a
  // second, a change of light leaves the view as it was): those keyframes are the candidates,
  // and no place recognition is needed.
  const std::vector<std::shared_ptr<const KeyframeView>> candidates = LastKeyframeViews(o_.reacquire_keyframes);
  if (candidates.empty()) return false;
  ++stats_.reacquisition_attempts;
  const Features f = DetectGridOrb(feature_image_, o_.features);
  std::string why;
  const std::string failure = r->reason;
  const std::optional<VerifiedMatch> match = BestVerifiedMatch(f, candidates, o_.reacquire_min_inliers, &why);
  if (!match) {
    r->reason = failure + "; not found again in the map's last keyframes: " + why;
    return false;
  }
  if (auto rival = RivalElsewhere(f, RivalQuery(f), *match, MatchRadii())) {
    r->reason = failure + "; not found again in the map's last keyframes: " + *rival;
    r->ambiguous_match = std::move(*rival);
    return false;
  }
  ResumeFrom(*match, f, r);
  ++stats_.reacquisitions;
  r->reacquired = true;
  r->reason = failure + "; found again against keyframe " + std::to_string(match->view->id) + " (" +
              std::to_string(r->inliers) + " inliers)";
  return true;
}

FrontEnd::Radii FrontEnd::MatchRadii() const {
  const Keyframe* last = map_.keyframe(map_.last_keyframe());
  const double depth = last ? MedianDepth(*last).value_or(1.0) : 1.0;
  // T_C_W_last_ is the last pose tracked: nothing sets it until tracking resumes.
  return {T_C_W_last_.Inverse().translation(), o_.reacquire_radius_depths * depth,
          o_.reacquire_rival_agreement_depths * depth};
}

bool FrontEnd::Radii::Near(const Keyframe& kf) const {
  return (kf.T_C_W.Inverse().translation() - c_last).norm() <= near;
}

BowVector FrontEnd::RivalQuery(const Features& f) const {
  return vocabulary_ && o_.reacquire_rival_candidates > 0 ? vocabulary_->Transform(f.descriptors) : BowVector{};
}

std::optional<std::string> FrontEnd::RivalElsewhere(const Features& f, const BowVector& bow, const VerifiedMatch& match,
                                                    const Radii& radii) {
  // A rival: a keyframe far from the last pose that verifies as well as a resumption must and
  // puts the camera elsewhere. The camera may then be at either place, and a map resumed at the
  // wrong one cannot be undone.
  if (!vocabulary_ || o_.reacquire_rival_candidates <= 0) return std::nullopt;
  const auto hits = places_.Query(bow, o_.reacquire_rival_candidates, [&](int k) {
    const Keyframe* kf = map_.keyframe(k);
    return kf && k != match.view->id && !radii.Near(*kf);
  });
  const Eigen::Vector3d c_matched = CameraPoseOf(match).Inverse().translation();
  for (const PlaceMatch& h : hits) {
    auto v = view(h.keyframe);
    if (!v) continue;
    std::string why;
    const std::optional<VerifiedMatch> rival = BestVerifiedMatch(f, {v}, o_.reacquire_min_inliers, &why);
    if (!rival) continue;
    const double apart = (CameraPoseOf(*rival).Inverse().translation() - c_matched).norm();
    if (apart <= radii.agreement) continue;
    ++stats_.rivals;
    std::ostringstream out;
    out << "keyframe " << match.view->id << " near the last pose (" << match.constraint.inliers
        << " inliers) and keyframe " << v->id << " far from it (" << rival->constraint.inliers
        << " inliers) put the camera " << std::fixed << std::setprecision(2) << apart << " apart";
    return out.str();
  }
  return std::nullopt;
}

bool FrontEnd::ReacquireLostMap(double t, TrackResult* r) {
  // The camera is most likely near where the lost map last saw it: its last keyframes, and
  // those place recognition proposes among its keyframes near the lost pose (a turn since the
  // loss faces keyframes of the same place made earlier). Far ones are not candidates: a
  // look-alike place elsewhere in the map would carry tracking there, with no switch to undo it.
  std::vector<std::shared_ptr<const KeyframeView>> candidates = LastKeyframeViews(o_.reacquire_keyframes);
  if (candidates.empty()) return false;
  std::set<int> chosen;
  for (const auto& v : candidates) chosen.insert(v->id);
  ++stats_.lost_map_attempts;
  const Features f = DetectGridOrb(feature_image_, o_.features);
  const Radii radii = MatchRadii();
  // The frame's bag of words, once for the place candidates and the rivals.
  const bool by_place = vocabulary_ && o_.reacquire_place_candidates > 0;
  const BowVector bow = by_place ? vocabulary_->Transform(f.descriptors) : RivalQuery(f);
  if (by_place) {
    const auto hits = places_.Query(bow, o_.reacquire_place_candidates, [&](int k) {
      const Keyframe* kf = map_.keyframe(k);
      return kf && !chosen.count(k) && radii.Near(*kf);
    });
    for (const PlaceMatch& h : hits) {
      if (auto v = view(h.keyframe)) candidates.push_back(std::move(v));
    }
  }
  std::string why;
  const std::optional<VerifiedMatch> match = BestVerifiedMatch(f, candidates, o_.reacquire_min_inliers, &why);
  if (!match) return false;
  if (auto rival = RivalElsewhere(f, bow, *match, radii)) {
    // Evidence that the camera may be elsewhere: the new map's merge decides.
    r->ambiguous_match = std::move(*rival);
    GiveUpLostMap();
    return false;
  }
  ResumeFrom(*match, f, r);
  ++stats_.lost_map_reacquisitions;
  recently_lost_ = false;
  blind_lost_segment_ = -1;
  initialized_ = true;
  have_reference_ = false;
  init_frames_.clear();
  r->reacquired = true;
  r->reason = "found again in the lost map " + std::to_string(t - t_lost_) + " s after the loss, against keyframe " +
              std::to_string(match->view->id) + " (" + std::to_string(r->inliers) + " inliers)";
  return true;
}

std::optional<FrontEnd::VerifiedMatch> FrontEnd::BestVerifiedMatch(
    const Features& frame, const std::vector<std::shared_ptr<const KeyframeView>>& candidates, int min_inliers,
    std::string* why) const {
  // The frame as a keyframe view without points, verified against each candidate as a loop
  // constraint is.
  KeyframeView query;
  query.keypoints = frame.keypoints;
  query.descriptors = frame.descriptors;
  query.point_of_feature.assign(frame.keypoints.size(), -1);
  query.p_C.assign(frame.keypoints.size(), Eigen::Vector3d::Zero());
  VerifiedMatch best;
  for (const auto& v : candidates) {
    Constraint c = BuildConstraint(camera_, query, *v, ConstraintKind::kLoop, o_.constraints);
    if (c.verified && c.inliers > best.constraint.inliers) {
      best.constraint = std::move(c);
      best.view = v;
    }
  }
  if (!best.view) {
    *why = "none of " + std::to_string(candidates.size()) + " candidate keyframes verified";
    return std::nullopt;
  }
  if (best.constraint.inliers < min_inliers) {
    *why = "best keyframe " + std::to_string(best.view->id) + " verified with " +
           std::to_string(best.constraint.inliers) + " inliers (< " + std::to_string(min_inliers) + ")";
    return std::nullopt;
  }
  return best;
}

SE3 FrontEnd::CameraPoseOf(const VerifiedMatch& match) const {
  return match.constraint.T_to_from.Inverse() * map_.keyframe(match.view->id)->T_C_W;
}

void FrontEnd::ResumeFrom(const VerifiedMatch& match, const Features& frame, TrackResult* r) {
  const SE3 T_C_W = CameraPoseOf(match);
  tracks_.clear();
  for (const auto& [from, to] : match.constraint.inlier_features) {
    const int pid = match.view->point_of_feature[to];
    const MapPoint* mp = pid >= 0 ? map_.point(pid) : nullptr;
    if (!mp || mp->bad) continue;
    FeatureTrack tr;
    tr.uv = tr.uv_last_kf = frame.keypoints[from].pt;
    tr.point = pid;
    tracks_.push_back(tr);
  }
  T_C_W_last_ = T_C_W;
  have_velocity_ = false;
  lost_ = false;
  ++tracking_run_;
  relocalized_from_keyframe_ = map_.last_keyframe() + 1;
  tracked_at_last_kf_ = static_cast<int>(tracks_.size());
  r->state = match.constraint.inliers >= o_.ok_inliers ? TrackingState::kOk : TrackingState::kWeak;
  r->inliers = match.constraint.inliers;
  r->tracked = static_cast<int>(tracks_.size());
  r->T_W_C = T_C_W.Inverse();
  SetReference(r);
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
  // Until the map is metric, try at every keyframe with the whole (young) map, and scale it all.
  // Then correct drift every scale_every keyframes, locally: monocular scale drifts slowly, so the
  // old part of a metric map stays right and only the latest keyframes are off. Their scale is
  // seen in the floor points made since the oldest of them (points triangulated at the drifted
  // scale lie s times too far below the cameras); the correction scales those keyframes and
  // points about the oldest one's centre, so the trajectory stays continuous there.
  if (metric_ && keyframes_since_scale_ < o_.scale_every) return false;
  keyframes_since_scale_ = 0;
  // Only keyframes since the last relocalisation: the correction scales about the oldest of them,
  // and one from before the gap (anywhere in the map) would carry the new ones far away.
  std::vector<int> recent = map_.LatestKeyframes(o_.scale_keyframes);
  recent.erase(std::remove_if(recent.begin(), recent.end(), [&](int k) { return k < relocalized_from_keyframe_; }),
               recent.end());
  if (recent.empty() || (metric_ && recent.size() < 2)) return false;
  const int pivot = metric_ ? recent.back() : map_.keyframes().begin()->first;
  auto first_seen = [](const MapPoint& p) {
    int k = std::numeric_limits<int>::max();
    for (const auto& o : p.observations) k = std::min(k, o.keyframe);
    return k;
  };
  std::vector<Eigen::Vector3d> ground, centres;
  std::vector<int> moved_points;
  for (const auto& [id, p] : map_.points()) {
    if (p.bad || first_seen(p) < pivot) continue;
    moved_points.push_back(id);
    // A point placed on the floor lies the camera height below its keyframe in whatever units the
    // map has drifted to: counted, it would pull every check towards "no correction".
    if (!p.placed_on_floor && p.ground_votes * 2 > static_cast<int>(p.observations.size())) ground.push_back(p.p_W);
  }
  for (int k : recent) centres.push_back(map_.keyframe(k)->T_C_W.Inverse().translation());
  // The floor's motion when enough pairs measured it, else the floor points' plane.
  const auto floor = FloorScaleUsable() ? FloorMotionScale(recent) : std::nullopt;
  Result<GroundScale> s = [&]() -> Result<GroundScale> {
    if (!floor) return EstimateGroundScale(ground, centres, o_.camera_height_m, o_.min_ground_points);
    GroundScale g;
    g.scale = floor->first;
    g.height_map = o_.camera_height_m / floor->first;
    g.inliers = floor->second;
    return g;
  }();
  if (floor) ++stats_.scale_checks_from_floor_motion;
  if (!s) return false;
  std::vector<int> renewed;  // keyframes whose snapshots must be seen in the new units
  if (!metric_) {
    map_.Scale(s->scale);
    T_C_W_last_ = SE3(T_C_W_last_.rotation(), T_C_W_last_.translation() * s->scale);
    for (const auto& [id, kf] : map_.keyframes()) renewed.push_back(id);
  } else {
    // A metric map is corrected only when its latest keyframes moved enough for their points to
    // show the scale: while the robot turns on the spot their baselines are a few centimetres,
    // of the order of their pose error, and the points made from them are at no particular
    // scale (corrections of 1.24 and then 2.47 were measured in such a turn).
    // The span is compared with the camera height as the same floor plane measures it: a map
    // whose scale collapsed (to a fifth and less, facing a bare wall: docs/BENCHMARKS.md, session
    // 16) would otherwise look as if it never moved again and never be checked.
    const Eigen::Vector3d c = map_.keyframe(pivot)->T_C_W.Inverse().translation();
    double span = 0.0;
    for (const Eigen::Vector3d& centre : centres) span = std::max(span, (centre - c).norm());
    if (span < o_.min_scale_span_ratio * s->height_map) {
      ++stats_.scale_checks_without_translation;
      refused_correction_.reset();
      return false;
    }
    // Monocular drift over scale_every keyframes is a few per cent to some tens: once a check
    // has confirmed the segment's scale, a correction beyond a factor max_scale_correction was
    // measured only from a wrong plane (one of 8.8 came from floor points near the horizon; the
    // right ones measured reached 1.64). Before that, the first fit of a young map may be far
    // off and the next check must be free to correct it (by 3.4 after a re-initialisation in
    // the corridor).
    // A wrong plane does not come back the same from the next keyframes; a collapsed scale does:
    // a large correction that the check before asked for too (within the tolerance) is applied.
    if (!MayApplyScaleCorrection(s->scale, scale_confirmed_, refused_correction_, o_.max_scale_correction,
                                 o_.repeated_correction_tolerance)) {
      ++stats_.scale_checks_implausible;
      refused_correction_ = s->scale;
      return false;
    }
    refused_correction_.reset();
    scale_confirmed_ = scale_confirmed_ || std::abs(std::log(s->scale)) <= std::log(o_.max_scale_correction);
    // It is corrected when the latest part drifted by more than 2 %.
    if (std::abs(s->scale - 1.0) < 0.02) return false;
    auto rescale_pose = [&](const SE3& T_C_W) {
      const Eigen::Vector3d centre = c + s->scale * (T_C_W.Inverse().translation() - c);
      return SE3(T_C_W.rotation(), -(T_C_W.rotation() * centre));
    };
    for (int k : recent) {
      if (k == pivot) continue;
      Keyframe* kf = map_.keyframe(k);
      kf->T_C_W = rescale_pose(kf->T_C_W);
    }
    for (int id : moved_points) {
      MapPoint* p = map_.point(id);
      p->p_W = c + s->scale * (p->p_W - c);
      p->reference_distance *= s->scale;
    }
    T_C_W_last_ = rescale_pose(T_C_W_last_);
    renewed = recent;
  }
  // The moved keyframes' units changed: the scale ratio their constraints measured (their units
  // -> the reference map's) changes with them; later constraints see the renewed snapshots.
  std::set<int> rescaled;
  for (int k : renewed) {
    if (views_.count(k)) views_[k] = MakeView(*map_.keyframe(k));
    if (!(metric_ && k == pivot)) rescaled.insert(k);
  }
  for (int k : rescaled) {
    auto [it, fresh] = unit_factor_.emplace(k, 1.0);
    it->second *= s->scale;
  }
  for (Constraint& c : constraints_) {
    if (rescaled.count(c.from)) c.scale /= s->scale;
  }
  for (auto& [k, list] : job_constraints_) {
    if (!rescaled.count(k)) continue;
    for (Constraint& c : list) c.scale /= s->scale;
  }
  velocity_ = SE3(velocity_.rotation(), velocity_.translation() * s->scale);
  metric_ = true;
  ++stats_.rescales;
  stats_.last_scale_factor = s->scale;
  return true;
}

TrackResult FrontEnd::Track(const cv::Mat& input, double t, const cv::Mat& ground_mask) {
  TrackResult r;
  r.segment = segment_;
  ++stats_.frames;
  const cv::Mat& gray = input;
  double mean = 0.0, stddev = 0.0;
  if (auto bad = CheckFrame(gray, t, &mean, &stddev)) {
    // A bad frame is skipped: the tracks wait for the next good one.
    ++stats_.bad_frames;
    t_last_bad_frame_ = t;
    r.state = TrackingState::kLost;
    r.unusable = true;
    r.reason = "bad frame: " + *bad;
    if (gray.empty() || gray.type() != CV_8UC1 || (camera_.width > 0 && gray.cols != camera_.width)) return r;
    if (t > last_t_) last_t_ = t;
    return r;
  }
  last_t_ = t;
  frame_mean_ = mean;
  frame_stddev_ = stddev;
  stretch_ = ContrastStretchFor(mean, stddev, o_.stretch);
  feature_image_ = stretch_.Apply(input);
  return TrackUsable(input, t, ground_mask, r);
}

TrackResult FrontEnd::TrackUsable(const cv::Mat& gray, double t, const cv::Mat& ground_mask, TrackResult r) {
  // KLT compares this frame with the previous one through one grey map (this frame's stretch),
  // so that their brightness agrees; the previous pyramid is rebuilt when its map was another.
  const cv::Size window(o_.klt_window, o_.klt_window);
  const GreyMap klt_map = o_.klt_stretch ? stretch_ : GreyMap{};
  std::vector<cv::Mat> pyramid, prev_rebuilt;
  cv::buildOpticalFlowPyramid(o_.klt_stretch ? feature_image_ : gray, pyramid, window, o_.klt_levels);
  const bool rebuild = !(klt_map == prev_klt_map_) && !prev_gray_.empty() && !prev_pyramid_.empty();
  if (rebuild) cv::buildOpticalFlowPyramid(klt_map.Apply(prev_gray_), prev_rebuilt, window, o_.klt_levels);
  // The tracks as they were are kept for a retry matched in grey only across a step of light.
  const bool light_stepped = LightStepped();
  std::vector<FeatureTrack> before;
  if (light_stepped) before = tracks_;
  TrackKlt(rebuild ? prev_rebuilt : prev_pyramid_, pyramid, gray, &r.times);
  if (light_stepped) RetryKltMatchedInGrey(std::move(before), pyramid, gray, klt_map, &r.times);
  prev_pyramid_ = std::move(pyramid);
  prev_klt_map_ = klt_map;
  gray.copyTo(prev_gray_);  // the caller may reuse its buffer
  prev_mean_ = frame_mean_;
  prev_stddev_ = frame_stddev_;
  if (!initialized_) {
    if (recently_lost_ && t - t_lost_ > o_.reacquire_seconds) GiveUpLostMap();
    if (recently_lost_ && ReacquireLostMap(t, &r)) {
      t_last_pose_ = t;
      ++frame_index_;
      return r;
    }
    r = Initialize(gray, t, ground_mask, r);
    ++frame_index_;
    return r;
  }
  if (lost_) {
    if (Relocalize(&r)) t_last_pose_ = t;
    ++frame_index_;
    return r;
  }
  // The last keyframe's mapping job is applied at a fixed frame after it (see ExecutionMode).
  if (job_ && frame_index_ >= job_->apply_at_frame) CollectMappingJob(false, &r.times);
  const auto t0 = Clock::now();
  SE3 T;
  std::string why;
  int inliers = 0;
  r.tracked = LinkedTracks();
  const bool posed = EstimatePose(t, &T, &inliers, &why);
  r.times.pose_ms = Ms(t0, Clock::now());
  r.inliers = inliers;
  const bool not_posed = !posed || inliers < o_.weak_inliers;
  std::optional<std::string> on_floor;  // floor_tracking: why the floor posed this frame
  if (not_posed) {
    r.state = TrackingState::kLost;
    r.reason = posed ? std::to_string(inliers) + " inliers" : why;
    if (o_.reacquire_keyframes > 0 && Reacquire(&r)) {
      t_last_pose_ = t;
      ++frame_index_;
      return r;
    }
    std::string floor_why;
    if (TrackOnFloor(gray, t, ground_mask, &T, &floor_why)) on_floor = r.reason + "; " + floor_why;
    if (!floor_why.empty() && !on_floor) r.reason += "; " + floor_why;
  }
  if (!on_floor) floor_tracking_since_ = -1.0;
  if (not_posed && !on_floor) {
    ++stats_.losses;
    // Blind: the camera saw only bad frames since the map's last pose.
    blind_lost_segment_ = t_last_bad_frame_ > t_last_pose_ ? segment_ : -1;
    if (o_.relocalize_only) {
      // One map: keep it and look for this place in it from the next frame on.
      CollectMappingJob(false, &r.times);
      tracks_.clear();
      have_velocity_ = false;
      lost_ = true;
    } else if (o_.reacquire_seconds > 0 && o_.reacquire_keyframes > 0 && map_.last_keyframe() >= 0) {
      // Keep the lost map for a while (reacquire_seconds) and begin the next one's initialisation.
      CollectMappingJob(false, &r.times);
      recently_lost_ = true;
      t_lost_ = t;
      ClearTracking();
    } else {
      NextSegment();
      Reset();
    }
    ++frame_index_;
    return r;
  }
  velocity_ = T * T_C_W_last_.Inverse();
  have_velocity_ = true;
  T_C_W_last_ = T;
  t_last_pose_ = t;
  r.state = inliers >= o_.ok_inliers && !on_floor ? TrackingState::kOk : TrackingState::kWeak;
  if (on_floor) {
    r.reason = *on_floor;
  } else if (r.state == TrackingState::kWeak) {
    r.reason = std::to_string(inliers) + " inliers (< " + std::to_string(o_.ok_inliers) + ")";
  }

  // Keyframe selection, layer 1: the optical-flow distance since the last keyframe.
  std::vector<double> flow;
  int linked = 0;
  for (const auto& tr : tracks_) {
    flow.push_back(cv::norm(tr.uv - tr.uv_last_kf));
    linked += tr.point >= 0;
  }
  r.flow_px = MedianOf(flow);
  const bool needed = linked < o_.keyframe_tracked_ratio * tracked_at_last_kf_ || r.state == TrackingState::kWeak;
  const bool layer1 = r.flow_px > o_.keyframe_flow * gray.cols || needed;
  if (layer1) {
    ++stats_.layer1_passed;
    // Layer 2: the frame's global descriptor (bag of words) against every keyframe.
    const auto t1 = Clock::now();
    // A keyframe that will make floor points finds corners as an initialisation frame does (a
    // faint floor's too).
    const bool faint = o_.weak_keyframe_corners_like_initialisation && MakesFloorPoints(inliers, ground_mask);
    Features features = faint ? DetectInitializationFeatures() : DetectGridOrb(feature_image_, o_.features);
    BowVector bow = vocabulary_ ? vocabulary_->Transform(features.descriptors) : BowVector{};
    bool novel = true;
    if (vocabulary_ && !needed) {
      const auto best = places_.Query(bow, 1);
      novel = best.empty() || best.front().score < o_.layer2_max_similarity;
    }
    r.times.descriptor_ms = Ms(t1, Clock::now());
    stats_.descriptor_ms_total += r.times.descriptor_ms;
    if (novel) {
      MakeKeyframe(gray, t, ground_mask, std::move(features), std::move(bow), &r);
    } else {
      ++stats_.layer2_rejected;
      r.layer2_rejected = true;
      for (auto& tr : tracks_) tr.uv_last_kf = tr.uv;  // the flow test restarts from this frame
    }
  } else {
    ++stats_.layer1_rejected;
  }
  r.T_W_C = T_C_W_last_.Inverse();
  r.segment = segment_;
  SetReference(&r);
  ++frame_index_;
  return r;
}

}  // namespace tenax
