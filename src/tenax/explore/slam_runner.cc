#include "tenax/explore/slam_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <thread>

#include <Eigen/Eigenvalues>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tenax/common/atomic_file.h"
#include "tenax/common/event_log.h"
#include "tenax/common/progress.h"
#include "tenax/common/shipped_file.h"
#include "tenax/common/yaml_fields.h"
#include "tenax/explore/submap_revisits.h"
#include "tenax/geometry/alignment.h"
#include "tenax/geometry/trajectory.h"
#include "tenax/report/plot.h"
#include "tenax/report/png_file.h"
#include "tenax/termination/completeness_plots.h"
#include "tenax/vlm/leftover_merges.h"
#include "tenax/vlm/map_file.h"

namespace tenax {
namespace {

struct Sample {
  double t;
  int segment;  // the group aligned on its own: a segment, or a final submap
  bool metric;  // the segment's map was metric at this frame
  SE3 T_est, T_truth;
};

// A localised frame as the front-end saw it.
struct FrameRecord {
  double t = 0.0;
  int segment = 0;
  int reference_keyframe = -1;
  SE3 T_K_C, T_W_C;
  double unit_factor = 1.0;  // the reference keyframe's unit factor when the frame was tracked
  std::optional<SE3> truth;
  bool metric = false;
  bool after_init = false;  // counted in mapping_availability (after the first initialisation)
};

struct Evaluation {
  double ate_sim3 = 0, ate_se3 = 0, rpe_trans = 0, scale = 1, scale_error = 0, path = 0;
  int evaluated = 0, segments_aligned = 0, metric_evaluated = 0;
  bool have_se3 = false;
  std::vector<Eigen::Vector3d> aligned, truth;  // for the picture
  std::vector<double> times;
  struct Group {
    int id = 0, frames = 0;
    double ate = 0.0, path = 0.0;
  };
  std::vector<Group> groups;
};

// RPE's terms for one aligned group (time-ordered): the translation error of the motion over about
// one second, the estimate's in the aligned scale; added to *sum, counted in *n.
void AddRelativeErrors(const std::vector<const Sample*>& list, double scale, double* sum, int* n) {
  size_t j = 0;
  for (size_t i = 0; i < list.size(); ++i) {
    while (j < list.size() && list[j]->t < list[i]->t + 1.0) ++j;
    if (j >= list.size()) break;
    const SE3 d_est = list[i]->T_est.Inverse() * list[j]->T_est;
    const SE3 d_true = list[i]->T_truth.Inverse() * list[j]->T_truth;
    *sum += (scale * d_est.translation() - d_true.translation()).squaredNorm();
    ++*n;
  }
}

// Aligns each segment on its own (Sim(3), and SE(3) when metric) and pools the squared errors.
Evaluation Evaluate(const std::vector<Sample>& samples, bool metric) {
  Evaluation ev;
  std::map<int, std::vector<const Sample*>> by_segment;
  for (const auto& s : samples) by_segment[s.segment].push_back(&s);
  double sum_sim3 = 0, sum_se3 = 0, sum_rpe = 0, scale_weighted = 0, scale_error_weighted = 0;
  int n_rpe = 0, metric_frames = 0;
  for (const auto& [seg, list] : by_segment) {
    if (list.size() < 10) continue;
    std::vector<Eigen::Vector3d> est, truth;
    for (const Sample* s : list) {
      est.push_back(s->T_est.translation());
      truth.push_back(s->T_truth.translation());
    }
    auto S = AlignUmeyama(est, truth, true);
    if (!S) continue;
    ++ev.segments_aligned;
    Evaluation::Group g;
    g.id = seg;
    g.frames = static_cast<int>(est.size());
    double group_sum = 0.0;
    for (size_t i = 0; i < est.size(); ++i) {
      const Eigen::Vector3d a = *S * est[i];
      sum_sim3 += (a - truth[i]).squaredNorm();
      group_sum += (a - truth[i]).squaredNorm();
      ev.aligned.push_back(a);
      ev.truth.push_back(truth[i]);
      ev.times.push_back(list[i]->t);
      if (i > 0) g.path += (truth[i] - truth[i - 1]).norm();
    }
    g.ate = std::sqrt(group_sum / static_cast<double>(est.size()));
    ev.path += g.path;
    ev.groups.push_back(g);
    // Metric figures from the frames where this segment's map was metric: their Sim(3) scale (the
    // scale error) and their SE(3) alignment.
    std::vector<Eigen::Vector3d> est_m, truth_m;
    for (const Sample* s : list) {
      if (!s->metric) continue;
      est_m.push_back(s->T_est.translation());
      truth_m.push_back(s->T_truth.translation());
    }
    if (metric && est_m.size() >= 10) {
      auto Sm = AlignUmeyama(est_m, truth_m, true);
      auto R = AlignUmeyama(est_m, truth_m, false);
      if (Sm && R) {
        ev.have_se3 = true;
        scale_weighted += Sm->scale() * static_cast<double>(est_m.size());
        scale_error_weighted += std::abs(Sm->scale() - 1.0) * static_cast<double>(est_m.size());
        metric_frames += static_cast<int>(est_m.size());
        const double rmse = AlignedRmse(est_m, truth_m, *R);
        sum_se3 += rmse * rmse * static_cast<double>(est_m.size());
      }
    }
    AddRelativeErrors(list, S->scale(), &sum_rpe, &n_rpe);
    ev.evaluated += static_cast<int>(est.size());
  }
  if (ev.evaluated > 0) {
    ev.ate_sim3 = std::sqrt(sum_sim3 / ev.evaluated);
  }
  if (metric_frames > 0) {
    ev.ate_se3 = std::sqrt(sum_se3 / metric_frames);
    ev.scale = scale_weighted / metric_frames;
    ev.scale_error = scale_error_weighted / metric_frames;
    ev.metric_evaluated = metric_frames;
  }
  if (n_rpe > 0) ev.rpe_trans = std::sqrt(sum_rpe / n_rpe);
  return ev;
}

// A sequence that never gave a map, whose frames had orientations only (FrontEnd's rotation
// chain: a camera that stood still or turned in place): the estimate puts every frame at the first
// one's centre. The orientations are aligned to the truth's by their chordal mean (no positions
// to align by), the centre to the true centres' mean; the errors are the true centres' spread
// about it (the motion the estimate says did not happen) and each orientation's angle.
Evaluation EvaluateOrientationsOnly(const std::vector<Sample>& samples, double* rotation_rmse_deg) {
  Evaluation ev;
  if (samples.size() < 2) return ev;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Sample& s : samples) {
    M += s.T_truth.rotation().toRotationMatrix() * s.T_est.rotation().toRotationMatrix().transpose();
    centre += s.T_truth.translation();
  }
  centre /= static_cast<double>(samples.size());
  const Eigen::Quaterniond R_truth_est(NearestRotation(M));
  double sum = 0.0, sum_rot = 0.0;
  Evaluation::Group g;
  for (size_t i = 0; i < samples.size(); ++i) {
    const Eigen::Vector3d truth = samples[i].T_truth.translation();
    sum += (truth - centre).squaredNorm();
    const Eigen::Quaterniond err =
        (R_truth_est * samples[i].T_est.rotation()).inverse() * samples[i].T_truth.rotation();
    sum_rot += std::pow(Eigen::AngleAxisd(err).angle() * 180.0 / M_PI, 2);
    ev.aligned.push_back(centre);
    ev.truth.push_back(truth);
    ev.times.push_back(samples[i].t);
    if (i > 0) g.path += (truth - samples[i - 1].T_truth.translation()).norm();
  }
  ev.evaluated = g.frames = static_cast<int>(samples.size());
  ev.ate_sim3 = g.ate = std::sqrt(sum / ev.evaluated);
  ev.path = g.path;
  ev.segments_aligned = 1;
  ev.groups.push_back(g);
  *rotation_rmse_deg = std::sqrt(sum_rot / ev.evaluated);
  // RPE: the estimate did not move, so the true motion is the error.
  std::vector<const Sample*> list;
  for (const Sample& s : samples) list.push_back(&s);
  double sum_rpe = 0.0;
  int n_rpe = 0;
  AddRelativeErrors(list, 1.0, &sum_rpe, &n_rpe);
  if (n_rpe > 0) ev.rpe_trans = std::sqrt(sum_rpe / n_rpe);
  return ev;
}

// The two main axes of the true path (a top view for a ground robot whatever the dataset's world
// frame), with the aligned estimate over it.
cv::Mat DrawTopView(const Evaluation& ev, const std::string& title, const std::string& aligned_how) {
  cv::Mat img(600, 600, CV_8UC3, cv::Scalar(255, 255, 255));
  if (ev.truth.size() < 2) {
    cv::putText(img, "no aligned trajectory", {20, 300}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {0, 0, 0}, 1, cv::LINE_AA);
    return img;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : ev.truth) mean += p;
  mean /= static_cast<double>(ev.truth.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : ev.truth) C += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Eigen::Vector3d a = es.eigenvectors().col(2), b = es.eigenvectors().col(1);
  auto uv = [&](const Eigen::Vector3d& p) { return Eigen::Vector2d((p - mean).dot(a), (p - mean).dot(b)); };
  double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
  for (const auto* set : {&ev.truth, &ev.aligned}) {
    for (const auto& p : *set) {
      const Eigen::Vector2d q = uv(p);
      lo_x = std::min(lo_x, q.x()), hi_x = std::max(hi_x, q.x()), lo_y = std::min(lo_y, q.y()),
      hi_y = std::max(hi_y, q.y());
    }
  }
  const double span = std::max({hi_x - lo_x, hi_y - lo_y, 1e-3});
  const double scale = 500.0 / span;
  // Centred in the 500 x 500 drawing area below the title.
  const double off_x = 50 + 0.5 * (500 - (hi_x - lo_x) * scale), off_y = 70 + 0.5 * (500 - (hi_y - lo_y) * scale);
  auto px = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d q = uv(p);
    return cv::Point(static_cast<int>(off_x + (q.x() - lo_x) * scale),
                     static_cast<int>(570 - off_y + 70 - (q.y() - lo_y) * scale));
  };
  // Lines within each aligned group only (consecutive groups are different submaps).
  std::vector<bool> starts_group(ev.truth.size(), false);
  size_t at = 0;
  for (const auto& g : ev.groups) {
    if (at < starts_group.size()) starts_group[at] = true;
    at += static_cast<size_t>(g.frames);
  }
  for (size_t i = 1; i < ev.truth.size(); ++i) {
    if (starts_group[i]) continue;
    cv::line(img, px(ev.truth[i - 1]), px(ev.truth[i]), {60, 160, 60}, 2, cv::LINE_AA);
    cv::line(img, px(ev.aligned[i - 1]), px(ev.aligned[i]), {200, 80, 20}, 1, cv::LINE_AA);
  }
  // Each group's estimate starts at a ring (an estimate that stood still is that ring alone).
  for (size_t i = 0; i < ev.aligned.size(); ++i) {
    if (starts_group[i]) cv::circle(img, px(ev.aligned[i]), 5, {200, 80, 20}, 1, cv::LINE_AA);
  }
  cv::putText(img, title, {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "green: ground truth  blue: estimate (" + aligned_how + ")", {10, 590}, cv::FONT_HERSHEY_SIMPLEX,
              0.45, {0, 0, 0}, 1, cv::LINE_AA);
  const double bar = std::pow(10.0, std::floor(std::log10(span / 3)));
  cv::line(img, {450, 55}, {450 + static_cast<int>(bar * scale), 55}, {0, 0, 0}, 2);
  cv::putText(img, cv::format("%g m", bar), {450, 47}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  return img;
}

}  // namespace

std::optional<CameraMount> RecordedCameraMount(const std::filesystem::path& dir) {
  const auto file = dir / "options.yaml";
  if (!std::filesystem::exists(file)) return std::nullopt;
  auto node = LoadYamlFile(file);
  if (!node) return std::nullopt;
  const YAML::Node cam = (*node)["camera"];
  if (!cam || !cam["height_m"]) return std::nullopt;
  try {
    CameraMount m;
    m.height_m = cam["height_m"].as<double>();
    if (cam["forward_m"] && cam["pitch_deg"]) {
      m.forward_m = cam["forward_m"].as<double>();
      m.pitch_deg = cam["pitch_deg"].as<double>();
      m.has_pose = true;
    }
    return m;
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
}

CameraMount MountOf(const SimCameraOptions& camera) {
  return {camera.height_m, true, camera.forward_m, camera.pitch_deg};
}

void ApplyCameraMount(const CameraMount& mount, bool prior, bool floor_scale, FrontEndOptions* front_end) {
  front_end->camera_height_m = mount.height_m;
  front_end->camera_mount_known = mount.has_pose && mount.height_m > 0;
  GroundMotionPrior& g = front_end->ground_motion;
  g.enabled = prior && mount.has_pose && mount.height_m > 0;
  g.height_m = mount.height_m;
  g.forward_m = mount.forward_m;
  g.pitch_deg = mount.pitch_deg;
  front_end->floor_scale = floor_scale && mount.has_pose && mount.height_m > 0;
}

Result<nlohmann::json> RunSlam(FrameSource& source, const SlamOptions& o, const std::filesystem::path& out,
                               const SlamHooks& hooks) {
  std::shared_ptr<const Vocabulary> vocabulary;
  std::string vocabulary_path;
  if (!o.vocabulary.empty()) {
    vocabulary_path = FindShippedFile(o.vocabulary).string();
    auto v = Vocabulary::Load(vocabulary_path);
    if (!v) return v.error();
    vocabulary = std::make_shared<const Vocabulary>(std::move(*v));
  }
  if (auto s = EnsureDirectory(out / "plots"); !s) return s.error();
  EventLog own_events;
  if (!hooks.events) {
    if (auto s = own_events.Open(out / "events.jsonl"); !s) return s.error();
  }
  EventLog& events = hooks.events ? *hooks.events : own_events;
  // The floor masks: the caller's, a segmenter's, or the dataset's own.
  std::unique_ptr<GroundSegmenter> segmenter;
  if (!hooks.ground_mask && o.ground_masks != "dataset") {
    auto s = MakeGroundSegmenter(o.ground_masks, o.segmenter);
    if (!s) return Error{"--ground-masks " + o.ground_masks + ": " + s.error().message};
    segmenter = std::move(*s);
  }
  int segmenter_failures = 0;
  auto ground_mask_of = [&](const Frame& f) -> cv::Mat {
    if (hooks.ground_mask) return hooks.ground_mask(f);
    if (!segmenter) return f.ground_mask;
    auto m = segmenter->Segment({f.image, f.ground_mask});
    if (m) return *m;
    // A frame the segmenter cannot take has no floor for the scale; the run goes on.
    if (segmenter_failures++ == 0) {
      events.Write(f.t, "segmenter_failed", {{"frame", f.index}, {"reason", m.error().message}});
    }
    return cv::Mat();
  };
  const char* mode = ExecutionModeName(o.front_end.mode);
  FrontEndOptions fo = o.front_end;
  fo.relocalize_only = !o.submaps;
  FrontEnd fe(source.camera(), fo, vocabulary);
  BackEnd be(o.back_end, source.camera());
  events.Write(0.0, hooks.events ? "vlm_start" : "run_start",
               {{"command", "slam"},
                {"dataset", o.dataset_name},
                {"mode", mode},
                {"vocabulary", vocabulary_path},
                {"camera_height_m", o.front_end.camera_height_m},
                {"ground_motion_prior", o.front_end.ground_motion.enabled},
                {"floor_scale", o.front_end.floor_scale},
                {"ground_masks", o.ground_masks},
                {"submaps", o.submaps},
                {"loop_robustness", LoopRobustnessName(o.back_end.graph.loops)}});
  size_t constraints_seen = 0;
  // Verified loop constraints become events when the front-end has applied their job.
  auto write_new_loops = [&](double t) {
    for (; constraints_seen < fe.constraints().size(); ++constraints_seen) {
      const Constraint& c = fe.constraints()[constraints_seen];
      if (c.kind != ConstraintKind::kLoop || !c.verified) continue;
      const auto from = fe.view(c.from), to = fe.view(c.to);
      events.Write(t, "loop_constraint",
                   {{"from", c.from},
                    {"to", c.to},
                    {"inliers", c.inliers},
                    {"from_segment", from ? from->segment : -1},
                    {"to_segment", to ? to->segment : -1},
                    {"scale", c.scale}});
    }
  };
  // Keyframes the front-end will not move again go to the back-end (with planted wrong loops in
  // the robustness experiment); the back-end's events are logged as they come.
  std::mt19937_64 plant_rng(o.false_loop_seed);
  std::vector<int> handed;
  std::set<std::pair<int, int>> planted;
  int verified_loops = 0;  // real ones, handed to the back-end so far
  std::vector<double> merge_times, loop_times, lost_times;
  CompletenessEvaluator completeness(o.completeness);
  // The fine test grades the largest submap's keyframes as the back-end holds them now.
  auto evaluate_completeness = [&](double t) {
    // On the graph with every keyframe handed over so far (a function of the input, so the run
    // stays deterministic); paced by the wall clock, on whatever the back-end has done.
    if (!hooks.realtime) be.WaitIdle();
    std::map<int, CompletenessEvaluator::SubmapKeyframes> by_submap;
    for (const auto& [id, kf] : be.keyframes()) {
      CompletenessEvaluator::SubmapKeyframes& submap = by_submap[kf.submap];
      submap.ids.push_back(id);
      submap.S_M_C.push_back(kf.S_M_K);
    }
    const bool was_complete = completeness.complete();
    const DistributionResult& g = completeness.EvaluateLargest(t, by_submap);
    if (!was_complete && completeness.complete()) {
      events.Write(t, "completeness_reached",
                   {{"keyframes", completeness.samples().back().keyframes},
                    {"n_grid", g.n_grid},
                    {"sigma_grid", g.sigma_grid},
                    {"cells", g.cells_scored},
                    {"reason", g.reason}});
    }
  };
  auto feed_back_end = [&] {
    for (BackEndKeyframe& k : fe.TakeCompletedKeyframes()) {
      // Its edges for the density test: covisibility edges to older keyframes (the overlap Alg. 3
      // measures; the loop search skips covisible keyframes) and verified loops beyond them.
      int edges = k.covisible_older;
      for (const Constraint& c : k.constraints) {
        const bool loop = c.kind == ConstraintKind::kLoop && c.verified;
        verified_loops += loop;
        edges += loop;
      }
      const bool coarse_before = completeness.density().satisfied();
      completeness.AddKeyframe(k.t, edges);
      if (!coarse_before && completeness.density().satisfied()) {
        events.Write(k.t, "completeness_coarse",
                     {{"windows", static_cast<int>(completeness.density().windows().size())}});
      }
      const double f = std::clamp(o.false_loop_fraction, 0.0, 0.9);
      const int wanted = static_cast<int>(std::floor(f / (1.0 - f) * verified_loops + 1e-9));
      if (static_cast<int>(planted.size()) < wanted && handed.size() > 30) {
        std::uniform_int_distribution<size_t> pick(0, handed.size() - 31);
        const int to = handed[pick(plant_rng)];
        Constraint fake;
        fake.kind = ConstraintKind::kLoop;
        fake.from = k.id;
        fake.to = to;
        fake.verified = true;
        fake.inliers = 60;
        fake.scale_known = true;
        // What a place-recognition mistake claims: the camera is close to the wrong keyframe.
        std::uniform_real_distribution<double> small(-0.1, 0.1);
        const Eigen::Vector3d axis(small(plant_rng), small(plant_rng), small(plant_rng));
        fake.T_to_from = SE3(Eigen::Quaterniond(Eigen::AngleAxisd(axis.norm(), axis.normalized())),
                             Eigen::Vector3d(small(plant_rng), small(plant_rng), small(plant_rng)) * k.median_depth);
        fake.information = Eigen::Matrix<double, 6, 6>::Identity();
        k.constraints.push_back(fake);
        planted.insert({fake.from, fake.to});
      }
      handed.push_back(k.id);
      const double t = k.t;
      be.AddKeyframe(std::move(k));
      if (completeness.ShouldEvaluate()) evaluate_completeness(t);
    }
    for (const BackEndEvent& e : be.TakeEvents()) {
      if (e.type == "submaps_merged") merge_times.push_back(e.t);
      if (e.type == "loop_accepted") loop_times.push_back(e.t);
      events.Write(e.t, e.type, e.fields);
    }
  };
  auto wall0 = std::chrono::steady_clock::now(), vlm_free_at = wall0;
  int frames_dropped = 0;
  std::map<double, SE3> truth_at;        // ground truth by frame time (late frames, loop checks)
  std::set<double> truth_position_only;  // ... of which only the position is known
  std::vector<FrameRecord> records;
  // Before the first map: the frames' orientations (TrackResult::R_first_C), for a sequence that
  // never gives one; with their truth where known.
  Trajectory oriented_before_map;
  std::vector<Sample> oriented_samples;
  StageTimes sum;
  int n_frames = 0, localized = 0, ok_frames = 0, weak_frames = 0, with_truth = 0;
  int frames_after_init = 0, localized_after_init = 0, usable_after_init = 0;
  double track_s = 0.0, first_t = 0.0, last_t = 0.0, first_init_t = -1.0;
  TrackingState last_state = TrackingState::kInitializing;
  std::string last_init_reason;  // why the latest frame still initialising was not the first pose
  ProgressLine progress("slam", 5.0);
  const int total = source.size();
  cv::Mat gray;
  auto add_late_frames = [&] {
    for (const FrontEnd::LateFrame& lf : fe.TakeLateFrames()) {
      FrameRecord rec{lf.t,     lf.segment,     lf.reference_keyframe, lf.T_K_C,
                      lf.T_W_C, lf.unit_factor, std::nullopt,          fe.metric()};
      if (auto it = truth_at.find(lf.t); it != truth_at.end()) rec.truth = it->second;
      rec.after_init = first_init_t >= 0 && lf.t > first_init_t;
      records.push_back(rec);
      ++localized;
      localized_after_init += rec.after_init;
    }
  };
  while (true) {
    auto next = source.Next();
    if (!next) return next.error();
    if (!*next) break;
    const Frame& f = **next;
    if (n_frames == 0) {
      first_t = f.t;
      wall0 = std::chrono::steady_clock::now();
    }
    last_t = f.t;
    if (hooks.realtime) {
      // The simulator runs at wall-clock speed: wait for the frame's time; a VLM still busy with
      // older frames (its work ended after this frame's time) misses it.
      const auto due = wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>(f.t - first_t));
      const auto now = std::chrono::steady_clock::now();
      if (now < due) std::this_thread::sleep_until(due);
      if (n_frames > 0 && vlm_free_at > due) {
        ++frames_dropped;
        events.Write(f.t, "frame_dropped", {{"reason", "the VLM was busy"}, {"frame", f.index}});
        if (hooks.after_frame && hooks.after_frame(f, nullptr, completeness)) break;
        continue;
      }
    }
    if (f.image.channels() == 3) {
      cv::cvtColor(f.image, gray, cv::COLOR_BGR2GRAY);
    } else {
      gray = f.image;
    }
    if (f.T_W_C) truth_at[f.t] = *f.T_W_C;
    if (f.T_W_C && f.gt_position_only) truth_position_only.insert(f.t);
    const auto t0 = std::chrono::steady_clock::now();
    const TrackResult r = fe.Track(gray, f.t, ground_mask_of(f));
    track_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++n_frames;
    sum.klt_ms += r.times.klt_ms;
    sum.pose_ms += r.times.pose_ms;
    sum.keyframe_ms += r.times.keyframe_ms;
    sum.mapping_ms += r.times.mapping_ms;
    sum.descriptor_ms += r.times.descriptor_ms;
    sum.init_ms += r.times.init_ms;
    write_new_loops(f.t);
    ok_frames += r.state == TrackingState::kOk;
    weak_frames += r.state == TrackingState::kWeak;
    if (r.initialized_now) {
      events.Write(f.t, "initialized", {{"segment", r.segment}, {"reason", r.reason}, {"frame", f.index}});
      if (first_init_t < 0) first_init_t = f.t;
    }
    if (r.relocalized) events.Write(f.t, "relocalized", {{"reason", r.reason}, {"frame", f.index}});
    if (r.reacquired)
      events.Write(f.t, "tracking_reacquired", {{"reason", r.reason}, {"frame", f.index}, {"segment", r.segment}});
    if (!r.ambiguous_match.empty())
      events.Write(f.t, "match_ambiguous", {{"reason", r.ambiguous_match}, {"frame", f.index}, {"segment", r.segment}});
    if (r.rescaled)
      events.Write(f.t, "metric_scale", {{"factor", fe.stats().last_scale_factor}, {"segment", r.segment}});
    if (r.state != last_state && (r.state == TrackingState::kWeak || r.state == TrackingState::kLost)) {
      events.Write(f.t, r.state == TrackingState::kLost ? "tracking_lost" : "tracking_weak",
                   {{"reason", r.reason}, {"frame", f.index}, {"segment", r.segment}, {"inliers", r.inliers}});
      if (r.state == TrackingState::kLost) lost_times.push_back(f.t);
    }
    last_state = r.state;
    if (r.state == TrackingState::kInitializing && !r.reason.empty()) last_init_reason = r.reason;
    if (first_init_t >= 0) {
      ++frames_after_init;
      usable_after_init += !r.unusable;
    }
    if (r.R_first_C) {
      const SE3 T_first_C(*r.R_first_C, Eigen::Vector3d::Zero());
      oriented_before_map.push_back({f.t, T_first_C});
      if (f.T_W_C && !f.gt_position_only) oriented_samples.push_back({f.t, 0, false, T_first_C, *f.T_W_C});
    }
    if (r.T_W_C) {
      ++localized;
      if (first_init_t >= 0) ++localized_after_init;
      records.push_back({f.t, r.segment, r.reference_keyframe, r.T_K_C, *r.T_W_C, r.unit_factor, f.T_W_C, fe.metric(),
                         first_init_t >= 0});
      with_truth += f.T_W_C.has_value();
    }
    add_late_frames();
    feed_back_end();
    if (o.progress)
      progress.Update(cv::format("frame %d/%d  %s  kf %d  segment %d", n_frames, total, TrackingStateName(r.state),
                                 fe.stats().keyframes, r.segment));
    vlm_free_at = std::chrono::steady_clock::now();
    if (hooks.after_frame && hooks.after_frame(f, &r, completeness)) break;
  }
  fe.Finish();
  write_new_loops(last_t);
  add_late_frames();
  feed_back_end();
  be.Finish();
  feed_back_end();
  LeftoverMergeStats leftovers;
  if (o.submaps && o.back_end.leftover_merge_search) {
    leftovers = MergeLeftoverSubmaps(fe, be, last_t);
    feed_back_end();
    events.Write(last_t, "leftover_merge_search",
                 {{"submaps_searched", leftovers.submaps_searched},
                  {"keyframes_searched", leftovers.keyframes_searched},
                  {"loops_found", leftovers.loops_found},
                  {"submaps_merged", leftovers.submaps_merged},
                  {"ms", leftovers.ms}});
  }
  if (!completeness.complete()) evaluate_completeness(last_t);  // the final map's grid
  const bool never_initialised = fe.stats().initializations == 0;
  // A camera that never gave a map (it stood still or turned in place) still has its
  // orientations: they are its trajectory, every frame at the first one's centre.
  const bool orientations_only = never_initialised && !oriented_before_map.empty();
  if (o.progress)
    progress.Finish(cv::format("done: %d frames, %d localized, %d keyframes, %d losses, %.1f fps", n_frames, localized,
                               fe.stats().keyframes, fe.stats().losses, track_s > 0 ? n_frames / track_s : 0.0) +
                    (never_initialised ? "; never initialised: " + last_init_reason : std::string()) +
                    (orientations_only
                         ? cv::format(" (%zu frames with an orientation only)", oriented_before_map.size())
                         : std::string()));
  std::sort(records.begin(), records.end(), [](const FrameRecord& a, const FrameRecord& b) { return a.t < b.t; });
  // Each frame placed on its reference keyframe's final pose, in that keyframe's final submap.
  const std::map<int, BackEndKeyframeState> final_keyframes = be.keyframes();
  Trajectory trajectory, front_end_trajectory;
  std::vector<Sample> samples, samples_merged;
  std::map<int, int> frames_per_submap;
  int frames_discarded = 0, discarded_after_init = 0;
  for (const FrameRecord& rec : records) {
    front_end_trajectory.push_back({rec.t, rec.T_W_C});
    if (rec.truth) samples.push_back({rec.t, rec.segment, rec.metric, rec.T_W_C, *rec.truth});
    auto it = final_keyframes.find(rec.reference_keyframe);
    if (it == final_keyframes.end()) {
      // Its keyframe's submap was discarded (BackEndOptions::min_submap_keyframes): not in the map.
      ++frames_discarded;
      discarded_after_init += rec.after_init;
      continue;
    }
    // The relative pose in the keyframe's units of today (a scale correction since may have
    // changed them: the first metric scaling of a young map, or a local correction).
    const SE3 T_K_C(rec.T_K_C.rotation(),
                    rec.T_K_C.translation() * (fe.unit_factor(rec.reference_keyframe) / rec.unit_factor));
    const Sim3 S_M_C = it->second.S_M_K * Sim3(T_K_C);
    const SE3 T_M_C(S_M_C.rotation(), S_M_C.translation());
    trajectory.push_back({rec.t, T_M_C});
    ++frames_per_submap[it->second.submap];
    if (rec.truth) samples_merged.push_back({rec.t, it->second.submap, rec.metric, T_M_C, *rec.truth});
  }
  if (orientations_only) trajectory = front_end_trajectory = oriented_before_map;
  if (auto s = WriteTumTrajectory(out / "trajectory.txt", trajectory); !s) return s.error();
  if (auto s = WriteTumTrajectory(out / "trajectory_front_end.txt", front_end_trajectory); !s) return s.error();
  Trajectory keyframes;
  for (const auto& [id, kf] : final_keyframes) {
    keyframes.push_back({kf.t, SE3(kf.S_M_K.rotation(), kf.S_M_K.translation())});
  }
  std::sort(keyframes.begin(), keyframes.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  if (auto s = WriteTumTrajectory(out / "keyframes.txt", keyframes); !s) return s.error();
  // The map's points in their final submaps' frames (fused points once), as an ASCII PLY.
  {
    const std::vector<BackEnd::MapPointState> points = be.points();
    std::string ply = "ply\nformat ascii 1.0\ncomment tenax map points, each in its submap's frame\nelement vertex " +
                      std::to_string(points.size()) +
                      "\nproperty float x\nproperty float y\nproperty float z\nproperty int submap\nend_header\n";
    for (const auto& p : points) ply += cv::format("%.4f %.4f %.4f %d\n", p.p_M.x(), p.p_M.y(), p.p_M.z(), p.submap);
    if (auto s = WriteFileAtomically(out / "map_points.ply", ply); !s) return s.error();
  }
  std::string constraint_lines;
  for (const Constraint& c : fe.constraints()) {
    const auto from = fe.view(c.from), to = fe.view(c.to);
    nlohmann::json j = {{"kind", ConstraintKindName(c.kind)},
                        {"from", c.from},
                        {"to", c.to},
                        {"t_from", from ? from->t : 0.0},
                        {"t_to", to ? to->t : 0.0},
                        {"verified", c.verified},
                        {"matches", c.matches},
                        {"inliers", c.inliers},
                        {"projected", c.projected},
                        {"rmse_px", c.rmse_px},
                        {"build_ms", c.build_ms}};
    if (c.verified) {
      const Eigen::Vector3d t = c.T_to_from.translation();
      const Eigen::Quaterniond q = c.T_to_from.rotation();
      j["T_to_from"] = {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
      j["scale"] = c.scale_known ? nlohmann::json(c.scale) : nlohmann::json(nullptr);
      std::vector<double> info(c.information.data(), c.information.data() + 36);
      j["information"] = info;
    } else {
      j["reason"] = c.reason;
    }
    constraint_lines += j.dump() + "\n";
  }
  if (auto s = WriteFileAtomically(out / "constraints.jsonl", constraint_lines); !s) return s.error();

  const bool metric_run = o.front_end.camera_height_m > 0;
  const Evaluation ev_segments = Evaluate(samples, metric_run);  // before merging: each segment alone
  double rotation_rmse_deg = 0.0;
  const Evaluation ev = orientations_only ? EvaluateOrientationsOnly(oriented_samples, &rotation_rmse_deg)
                                          : Evaluate(samples_merged, metric_run);  // the final submaps
  const FrontEndStats& st = fe.stats();
  nlohmann::json m;
  m["command"] = "slam";
  m["dataset"] = o.dataset_name;
  m["mode"] = mode;
  m["vocabulary"] = vocabulary_path;
  m["frames"] = n_frames;
  m["frames_localized"] = localized;
  m["frames_ok"] = ok_frames;
  m["frames_weak"] = weak_frames;
  m["bad_frames"] = st.bad_frames;
  m["frames_dropped_vlm"] = frames_dropped;
  m["keyframes"] = st.keyframes;
  m["keyframes_final_map"] = static_cast<int>(fe.map().keyframes().size());
  m["map_points_final"] = fe.map().good_points();
  m["points_created"] = st.points_created;
  m["points_culled"] = st.points_culled;
  m["initializations"] = st.initializations;
  m["floor_initializations"] = st.floor_initializations;
  m["floor_points"] = st.floor_points;
  m["tracking_lost_count"] = st.losses;
  m["segments"] = st.initializations;
  // A sequence that never gave a first map (a camera standing still has no parallax): the last
  // reason the initialisation gave says why; its frames' orientations, if any, are its trajectory.
  if (never_initialised) m["never_initialised_reason"] = last_init_reason;
  // Its frames with an orientation only, and how its trajectory was aligned for the ATE.
  m["frames_orientation_only"] = orientations_only ? static_cast<int>(oriented_before_map.size()) : 0;
  m["ate_alignment"] =
      orientations_only ? "orientations only (no map: every frame at the first one's centre)" : "sim3 per final submap";
  if (orientations_only && ev.evaluated > 0) m["rotation_rmse_deg"] = rotation_rmse_deg;
  m["fps"] = track_s > 0 ? n_frames / track_s : 0.0;
  m["sequence_seconds"] = last_t - first_t;
  const double nf = std::max(1, n_frames);
  m["klt_ms_mean"] = sum.klt_ms / nf;
  m["pose_ms_mean"] = sum.pose_ms / nf;
  m["descriptor_ms_mean"] = sum.descriptor_ms / nf;
  m["keyframe_ms_mean"] = sum.keyframe_ms / nf;
  m["mapping_ms_mean"] = sum.mapping_ms / nf;  // on the tracking thread: the job (serial) or the wait
  m["init_ms_mean"] = sum.init_ms / nf;
  const double jobs = std::max(1, st.jobs);
  m["mapping_jobs"] = st.jobs;
  m["local_ba_ms_per_job"] = st.ba_ms_total / jobs;
  m["constraints_ms_per_job"] = st.constraints_ms_total / jobs;
  m["layer1_passed"] = st.layer1_passed;
  m["layer1_rejected"] = st.layer1_rejected;
  m["layer2_passed"] = st.layer1_passed - st.layer2_rejected;
  m["layer2_rejected"] = st.layer2_rejected;
  // What each layer saves, from the mean costs measured in this run: a frame layer 1 turns away
  // skips the descriptors (ORB + bag of words, the paper's point); a frame layer 2 turns away
  // skips a keyframe's triangulation, snapshot and mapping job.
  const double descriptor_ms = st.layer1_passed > 0 ? st.descriptor_ms_total / st.layer1_passed : 0.0;
  const int made = std::max(1, st.layer1_passed - st.layer2_rejected);
  const double keyframe_cost_ms = (sum.keyframe_ms + st.ba_ms_total + st.constraints_ms_total) / made;
  m["descriptor_ms_per_layer1_pass"] = descriptor_ms;
  m["keyframe_ms_per_keyframe"] = keyframe_cost_ms;
  m["layer1_saved_ms_estimate"] = st.layer1_rejected * descriptor_ms;
  m["layer2_saved_ms_estimate"] = st.layer2_rejected * keyframe_cost_ms;
  m["constraints_sequential"] = st.sequential;
  m["constraints_sequential_verified"] = st.sequential_verified;
  m["loop_candidates"] = st.loop_candidates;
  m["loop_constraints_verified"] = st.loops_verified;
  // Verified loops checked against the ground truth: the relative rotation (scale-free) within
  // 5 degrees of the true one and, in a metric run, the relative translation within
  // max(0.3 m, 20 % of its length) (a place seen again from a pose 2 m away is a wrong loop even
  // when the rotation fits, as repeated structure gives).
  int loops_checked = 0, loops_correct = 0;
  std::set<std::pair<int, int>> correct_loops, checked_loops;
  for (const Constraint& c : fe.constraints()) {
    if (c.kind != ConstraintKind::kLoop || !c.verified) continue;
    const auto from = fe.view(c.from), to = fe.view(c.to);
    auto full = [&](double t) { return truth_at.count(t) && !truth_position_only.count(t); };
    if (!from || !to || !full(from->t) || !full(to->t)) continue;
    const SE3 truth = truth_at.at(to->t).Inverse() * truth_at.at(from->t);
    const double err = Eigen::AngleAxisd(truth.rotation().inverse() * c.T_to_from.rotation()).angle();
    const double err_t = (truth.translation() - c.T_to_from.translation()).norm();
    const bool ok =
        err < 5.0 * M_PI / 180.0 && (!metric_run || err_t < std::max(0.3, 0.2 * truth.translation().norm()));
    ++loops_checked;
    checked_loops.insert({c.from, c.to});
    loops_correct += ok;
    if (ok) correct_loops.insert({c.from, c.to});
  }
  m["loop_constraints_checked"] = loops_checked;
  // How well the switches judged the loops the ground truth could check; loops.jsonl: every loop
  // edge of the final graph, its switch's verdict and (when the truth could check it) whether it
  // was right.
  int correct_off = 0, wrong_on = 0;
  std::string loop_lines;
  for (const BackEnd::LoopEdge& e : be.loop_edges()) {
    nlohmann::json line = {{"from", e.from},
                           {"to", e.to},
                           {"switched_off", e.switched_off},
                           {"planted", planted.count({e.from, e.to}) > 0},
                           {"correct", nullptr}};
    if (!planted.count({e.from, e.to}) && checked_loops.count({e.from, e.to})) {
      const bool correct = correct_loops.count({e.from, e.to}) > 0;
      line["correct"] = correct;
      correct_off += correct && e.switched_off;
      wrong_on += !correct && !e.switched_off;
    }
    loop_lines += line.dump() + "\n";
  }
  if (auto s = WriteFileAtomically(out / "loops.jsonl", loop_lines); !s) return s.error();
  m["correct_loops_switched_off"] = correct_off;
  m["wrong_loops_kept"] = wrong_on;
  m["loop_constraints_correct"] = loops_correct;
  m["metric"] = fe.metric();
  m["camera_height_m"] = o.front_end.camera_height_m;
  m["ground_motion_prior"] = o.front_end.ground_motion.enabled;
  m["floor_scale"] = o.front_end.floor_scale;
  m["ground_masks"] = o.ground_masks;
  if (segmenter) m["segmenter_failures"] = segmenter_failures;
  if (o.front_end.floor_scale) {
    m["floor_pairs_tried"] = st.floor_pairs_tried;
    m["floor_pairs_measured"] = st.floor_pairs_measured;
    m["floor_tracked_frames"] = st.floor_tracked_frames;
    m["scale_checks_from_floor_motion"] = st.scale_checks_from_floor_motion;
    m["floor_scale_ms_mean"] = st.floor_pairs_tried > 0 ? st.floor_scale_ms_total / st.floor_pairs_tried : 0.0;
  }
  if (o.front_end.ground_motion.enabled) {
    m["camera_forward_m"] = o.front_end.ground_motion.forward_m;
    m["camera_pitch_deg"] = o.front_end.ground_motion.pitch_deg;
  }
  m["rescales"] = st.rescales;
  m["points_refound"] = st.points_refound;
  m["points_from_neighbours"] = st.points_from_neighbours;
  m["scale_checks_without_translation"] = st.scale_checks_without_translation;
  m["scale_checks_implausible"] = st.scale_checks_implausible;
  m["neighbour_triangulation_ms_per_keyframe"] =
      st.keyframes > 0 ? st.neighbour_triangulation_ms_total / st.keyframes : 0.0;
  m["frames_with_truth"] = with_truth;
  m["frames_evaluated"] = ev.evaluated;
  m["segments_evaluated"] = ev_segments.segments_aligned;
  m["submaps_evaluated"] = ev.segments_aligned;
  // The back-end (submaps, pose graph).
  const BackEndStats bs = be.stats();
  m["submaps"] = o.submaps;
  m["loop_robustness"] = LoopRobustnessName(o.back_end.graph.loops);
  m["submaps_created"] = bs.submaps_created;
  m["submaps_merged"] = bs.submaps_merged;
  m["submaps_discarded"] = bs.submaps_discarded;
  m["keyframes_discarded"] = bs.keyframes_discarded;
  m["submaps_final"] = static_cast<int>(be.submaps().size());
  m["leftover_merge_search"] = o.submaps && o.back_end.leftover_merge_search;
  m["leftover_submaps_searched"] = leftovers.submaps_searched;
  m["leftover_keyframes_searched"] = leftovers.keyframes_searched;
  m["leftover_loops_found"] = leftovers.loops_found;
  m["leftover_merges"] = leftovers.submaps_merged;
  m["leftover_merge_ms"] = leftovers.ms;
  m["frames_largest_submap"] = 0;
  for (const auto& [id, n] : frames_per_submap)
    m["frames_largest_submap"] = std::max(m["frames_largest_submap"].get<int>(), n);
  // Final submaps the truth says the camera saw from nearly the same pose (submap_revisits.h):
  // a pair that is here was seen again and not merged (recognition or the merge rules missed it);
  // a pair that is not was never seen again from a pose recognition could bridge.
  {
    std::vector<KeyframeTruth> truths;
    for (const auto& [id, kf] : final_keyframes) {
      auto it = truth_at.find(kf.t);
      if (it != truth_at.end() && !truth_position_only.count(kf.t)) truths.push_back({kf.submap, it->second});
    }
    nlohmann::json revisits = nlohmann::json::array();
    for (const SubmapRevisit& r : SubmapRevisits(truths, RevisitOptions{})) {
      revisits.push_back({{"submaps", {r.a, r.b}}, {"keyframes_near", r.keyframes}, {"closest_offset", r.closest}});
    }
    m["submap_pairs_revisited"] = revisits.size();
    m["submap_revisits"] = revisits;
  }
  m["akf"] = static_cast<double>(st.keyframes) / (st.losses + 1);  // keyframes per stretch between failures
  m["frames_after_first_init"] = frames_after_init;
  // Localised in a submap of the final map: frames of a discarded submap do not count.
  const int in_map_after_init = localized_after_init - discarded_after_init;
  m["mapping_availability"] = frames_after_init > 0 ? static_cast<double>(in_map_after_init) / frames_after_init : 0.0;
  m["mapping_availability_usable_frames"] =
      usable_after_init > 0 ? std::min(1.0, static_cast<double>(in_map_after_init) / usable_after_init) : 0.0;
  m["frames_in_discarded_submaps"] = frames_discarded;
  m["frames_localized_late"] = st.late_frames;
  m["relocalizations"] = st.relocalizations;
  m["reacquisitions"] = st.reacquisitions;
  m["reacquisition_attempts"] = st.reacquisition_attempts;
  m["klt_photometric_retries"] = st.klt_photometric_retries;
  m["klt_photometric_recoveries"] = st.klt_photometric_recoveries;
  m["lost_map_reacquisitions"] = st.lost_map_reacquisitions;
  m["lost_map_attempts"] = st.lost_map_attempts;
  m["lost_maps_given_up"] = st.lost_maps_given_up;
  m["reacquisition_rivals"] = st.rivals;
  m["relocalization_attempts"] = st.relocalization_attempts;
  m["map_points"] = bs.points - bs.points_fused;
  m["points_fused"] = bs.points_fused;
  m["loops_received"] = bs.loops_received;
  m["loops_in_graph"] = bs.loops_in_graph;
  m["loops_accepted"] = bs.loops_in_graph - bs.loops_switched_off;
  m["loops_switched_off"] = bs.loops_switched_off;
  m["merge_candidates"] = bs.merge_candidates;
  m["merge_disagreements"] = bs.merge_disagreements;
  m["merges_waiting_off_plane"] = bs.merges_waiting_off_plane;
  m["merges_held_by_rival"] = bs.merges_held_by_rival;
  m["merges_rejected_blind_jump"] = bs.merges_rejected_blind_jump;
  m["merges_held_unconfirmed"] = bs.merges_held_unconfirmed;
  m["pose_graph_optimisations"] = bs.optimisations;
  m["pose_graph_ms_mean"] = bs.optimisations > 0 ? bs.optimise_ms_total / bs.optimisations : 0.0;
  m["pose_graph_ms_max"] = bs.optimise_ms_max;
  m["back_end_queue_max"] = bs.max_queue;
  int planted_in_graph = 0, planted_off = 0, unplanted_off = 0;
  for (const BackEnd::LoopEdge& e : be.loop_edges()) {
    const bool fake = planted.count({e.from, e.to}) > 0;
    planted_in_graph += fake;
    (fake ? planted_off : unplanted_off) += e.switched_off;
  }
  m["false_loops_planted"] = static_cast<int>(planted.size());
  m["false_loops_in_graph"] = planted_in_graph;
  m["false_loops_switched_off"] = planted_off;
  m["unplanted_loops_switched_off"] = unplanted_off;
  if (ev_segments.evaluated > 0) {
    m["ate_rmse_m_before_merging"] = ev_segments.ate_sim3;
    m["ate_percent_before_merging"] = ev_segments.path > 0 ? 100.0 * ev_segments.ate_sim3 / ev_segments.path : 0.0;
  }
  nlohmann::json per_submap = nlohmann::json::array();
  for (const auto& g : ev.groups) {
    per_submap.push_back({{"submap", g.id}, {"frames", g.frames}, {"ate_rmse_m", g.ate}, {"path_length_m", g.path}});
  }
  m["ate_per_submap"] = per_submap;
  nlohmann::json per_segment = nlohmann::json::array();
  for (const auto& g : ev_segments.groups) {
    per_segment.push_back({{"segment", g.id}, {"frames", g.frames}, {"ate_rmse_m", g.ate}, {"path_length_m", g.path}});
  }
  m["ate_per_segment"] = per_segment;
  if (ev.evaluated > 0) {
    m["path_length_m"] = ev.path;
    m["ate_rmse_m"] = ev.ate_sim3;
    m["ate_percent_of_path"] = ev.path > 0 ? 100.0 * ev.ate_sim3 / ev.path : 0.0;
    m["rpe_trans"] = ev.rpe_trans;
    m["alignment_scale"] = ev.scale;
    m["frames_evaluated_metric"] = ev.metric_evaluated;
    if (ev.have_se3) {
      m["ate_rmse_se3_m"] = ev.ate_se3;
      m["scale_error"] = ev.scale_error;  // |Sim(3) scale - 1| per metric segment, frame-weighted
    } else {
      m["ate_rmse_se3_m"] = nullptr;
      m["scale_error"] = nullptr;
    }
  } else {
    m["path_length_m"] = nullptr;
    m["ate_rmse_m"] = nullptr;
  }
  const std::string title =
      cv::format("%s  ATE %.3f m over %.1f m, %d losses", o.dataset_name.c_str(), ev.ate_sim3, ev.path, st.losses);
  const cv::Mat top = DrawTopView(ev, title,
                                  orientations_only ? "orientations only, at the mean true centre"
                                                    : "Sim(3)-aligned per final submap, rings at their starts");
  if (auto s = WritePng(out / "plots" / "top_view.png", top); !s) return s.error();
  // Fig. 14 of the paper: the localisation error over time (each final submap aligned on its own)
  // with the tracking failures and loop closures marked.
  {
    // One curve per final submap (each aligned on its own), the largest ones labelled.
    const cv::Scalar colours[] = {{200, 90, 20}, {30, 140, 230}, {150, 60, 170}, {40, 160, 110}, {90, 90, 90}};
    std::vector<Series> curves;
    size_t at = 0;
    for (size_t g = 0; g < ev.groups.size(); ++g) {
      Series c{g < 4 ? cv::format("submap %d", ev.groups[g].id) : "", {}, {}, colours[std::min<size_t>(g, 4)], 1.0};
      for (int i = 0; i < ev.groups[g].frames && at < ev.times.size(); ++i, ++at) {
        c.x.push_back(ev.times[at] - first_t);
        c.y.push_back((ev.aligned[at] - ev.truth[at]).norm());
      }
      curves.push_back(std::move(c));
    }
    std::vector<Marker> marks;
    for (double t : lost_times) marks.push_back({t - first_t, {40, 40, 220}, "tracking lost"});
    // Loop closures come by the hundred: ticks along the top, so that the curves stay visible.
    for (double t : loop_times) marks.push_back({t - first_t, {200, 200, 60}, "loop closure", 0.06});
    for (double t : merge_times) marks.push_back({t - first_t, {40, 170, 40}, "submaps merged"});
    double worst = 0.0;
    for (const Series& c : curves) {
      for (double y : c.y) worst = std::max(worst, y);
    }
    const cv::Mat fig = PlotSeries(curves, o.dataset_name + ": localisation error after merging", "time (s)",
                                   "error (m)", 0.0, std::max(1e-3, 1.1 * worst), {900, 360}, marks);
    if (auto s = WritePng(out / "plots" / "error_over_time.png", fig); !s) return s.error();
  }
  if (auto s = WriteCompletenessPlots(completeness, first_t, o.dataset_name, out / "plots"); !s) return s.error();
  m.update(completeness.Metrics());
  if (completeness.complete()) m["completeness_complete_after_s"] = completeness.complete_at() - first_t;
  if (!o.save_map.empty()) {
    VisualMap map = be.ExportMap();
    map.camera = source.camera();
    if (vocabulary) {
      map.vocabulary_checksum = vocabulary->checksum();
      map.vocabulary_words = vocabulary->words();
    }
    for (VisualMapKeyframe& k : map.keyframes) {
      if (auto it = truth_at.find(k.t); it != truth_at.end() && !truth_position_only.count(k.t))
        k.T_W_C_truth = it->second;
    }
    if (auto s = SaveVisualMap(map, o.save_map); !s) return s.error();
    m["map_file"] = o.save_map;
    m["map_keyframes"] = static_cast<int>(map.keyframes.size());
    events.Write(last_t, "map_saved",
                 {{"file", o.save_map},
                  {"keyframes", static_cast<int>(map.keyframes.size())},
                  {"points", static_cast<int>(map.points.size())}});
  }
  events.Write(last_t, hooks.events ? "vlm_end" : "run_end", {{"frames", n_frames}, {"losses", st.losses}});
  if (auto s = WriteJsonAtomically(out / "metrics.json", m); !s) return s.error();
  return m;
}

}  // namespace tenax
