#include "tenax/vlm/front_end.h"

#include <cmath>
#include <functional>
#include <optional>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "tenax/common/shipped_file.h"
#include "tenax/geometry/alignment.h"
#include "tenax/sim/sim_frame_source.h"

namespace tenax {
namespace {

// Turns a rendered grey frame into the one the front-end is given (a camera's view of it).
using ImageChange = std::function<cv::Mat(const cv::Mat&)>;

// Feeds every frame of `source` to `fe` (grey, through `change` if given, with its ground mask);
// `each` sees the frame and its result. False if the source failed.
bool TrackAll(SimulatorFrameSource& source, FrontEnd& fe,
              const std::function<void(const Frame&, const TrackResult&)>& each = nullptr,
              const ImageChange& change = nullptr) {
  while (true) {
    auto f = source.Next();
    if (!f) return false;
    if (!*f) return true;
    cv::Mat gray;
    cv::cvtColor((*f)->image, gray, cv::COLOR_BGR2GRAY);
    if (change) gray = change(gray);
    const TrackResult r = fe.Track(gray, (*f)->t, (*f)->ground_mask);
    if (each) each(**f, r);
  }
}

// Every frame of `source` through `fe` (TrackAll): the estimated and true camera centres of the
// frames localised once the map is metric (of the first segment only, when asked) and their
// estimated poses, the true path along them, and the frames ok and lost. Empty if the source failed.
struct Tracked {
  std::vector<Eigen::Vector3d> est, truth;
  std::vector<SE3> T_C_W;
  double path = 0.0;
  int ok = 0, lost = 0;
  // The estimate's RMSE after Sim(3) alignment to the truth, or nothing if it cannot be aligned.
  std::optional<double> Ate() const {
    const auto S = AlignUmeyama(est, truth, true);
    if (!S) return std::nullopt;
    return AlignedRmse(est, truth, *S);
  }
};
std::optional<Tracked> TrackAgainstTruth(SimulatorFrameSource& source, FrontEnd& fe, bool first_segment_only,
                                         const ImageChange& change = nullptr) {
  Tracked t;
  const bool read = TrackAll(
      source, fe,
      [&](const Frame& f, const TrackResult& r) {
        t.lost += r.state == TrackingState::kLost;
        t.ok += r.state == TrackingState::kOk;
        if (r.T_W_C && fe.metric() && (!first_segment_only || r.segment == 0)) {
          if (!t.truth.empty()) t.path += (f.T_W_C->translation() - t.truth.back()).norm();
          t.est.push_back(r.T_W_C->translation());
          t.truth.push_back(f.T_W_C->translation());
          t.T_C_W.push_back(r.T_W_C->Inverse());
        }
      },
      change);
  if (!read) return std::nullopt;
  return t;
}

// The default world at 320 x 240, driven by `script` for `seconds` with `faults` (the camera this
// far ahead of the wheel axle); null (and a test failure) if the simulator cannot start.
std::unique_ptr<SimulatorFrameSource> ScriptedDrive(std::vector<DriveSegment> script, double seconds,
                                                    FaultSchedule faults = FaultSchedule(),
                                                    double camera_forward_m = SimOptions().camera.forward_m) {
  SimOptions o;
  o.camera.width = 320;
  o.camera.height = 240;
  o.camera.forward_m = camera_forward_m;
  auto sim = Simulator::Create(*ResolveWorld("default"), o);
  EXPECT_TRUE(sim) << (sim ? "" : sim.error().message);
  if (!sim) return nullptr;
  return std::make_unique<SimulatorFrameSource>(std::move(*sim), std::make_unique<ScriptDriver>(std::move(script)),
                                                std::move(faults), seconds, nullptr);
}

// The front-end as a simulator recording configures it: the camera's mount on the robot known
// (height, forward offset, pitch), so the floor plane, the ground motion prior and metric floor
// points are available.
FrontEndOptions MountKnownOptions() {
  const SimCameraOptions camera = SimOptions().camera;
  FrontEndOptions fo;
  fo.camera_height_m = camera.height_m;
  fo.camera_mount_known = true;
  fo.ground_motion.enabled = true;
  fo.ground_motion.height_m = camera.height_m;
  fo.ground_motion.forward_m = camera.forward_m;
  fo.ground_motion.pitch_deg = camera.pitch_deg;
  return fo;
}

// A short drive in the default world (a forward arc), tracked frame by frame; the estimate is
// compared with the truth after Sim(3) alignment, and the map's metric scale with 1.
TEST(FrontEnd, TracksASimulatedDriveWithinItsErrorBoundAndMetricScale) {
  auto source = ScriptedDrive({{0.25, -0.1, 10.0}}, 10.0);
  ASSERT_TRUE(source);
  FrontEndOptions fo;
  fo.camera_height_m = SimOptions().camera.height_m;
  FrontEnd fe(source->camera(), fo);
  const std::optional<Tracked> t = TrackAgainstTruth(*source, fe, false);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->lost, 0);
  EXPECT_GT(t->ok, 120);
  ASSERT_GT(t->est.size(), 100u);
  EXPECT_GT(fe.stats().keyframes, 5);
  EXPECT_GT(fe.stats().layer1_rejected, fe.stats().layer1_passed);  // most frames are not keyframes
  auto S = AlignUmeyama(t->est, t->truth, true);
  ASSERT_TRUE(S);
  const double ate = AlignedRmse(t->est, t->truth, *S);
  EXPECT_LT(ate, 0.02 * t->path) << "ATE " << ate << " m over " << t->path << " m";
  EXPECT_NEAR(S->scale(), 1.0, 0.05);  // the map is metric from the floor
}

// The drive above at night: each frame at 1/25 of its contrast in the dark (mean grey ~8, spread
// ~1-2 grey levels, as a third of a generated room's frames at night; the frame check is relaxed
// to take them all). With each pair of frames stretched alike for KLT the drive is tracked
// through; KLT on the frames as they are follows too little to keep the map.
TEST(FrontEnd, ADimDriveIsTrackedWhenKltSeesThePairStretched) {
  const ImageChange dim = [](const cv::Mat& gray) {
    cv::Mat out;
    gray.convertTo(out, CV_8U, 1.0 / 25.0, 4.0);
    return out;
  };
  std::optional<Tracked> stretched, plain;
  for (const bool stretch : {true, false}) {
    auto source = ScriptedDrive({{0.25, -0.1, 10.0}}, 10.0);
    ASSERT_TRUE(source);
    FrontEndOptions fo;
    fo.camera_height_m = SimOptions().camera.height_m;
    fo.klt_stretch = stretch;
    fo.min_stddev = 0.3;
    FrontEnd fe(source->camera(), fo);
    (stretch ? stretched : plain) = TrackAgainstTruth(*source, fe, false, dim);
    EXPECT_EQ(fe.stats().bad_frames, 0);
  }
  ASSERT_TRUE(stretched && plain);
  EXPECT_EQ(stretched->lost, 0);
  EXPECT_GT(stretched->ok, 120);
  ASSERT_GT(stretched->est.size(), 50u);  // once metric, which comes later than by day
  // At 1-2 grey levels the poses are noisier than by day (2 % there).
  EXPECT_LT(stretched->Ate().value_or(1e9), 0.05 * stretched->path);
  EXPECT_LT(plain->ok, stretched->ok / 3) << plain->lost << " lost without the stretch";
}

// The drive above with and without the triangulation between keyframes (epipolar search plus a
// third view): with it, each keyframe sees more map points, and the drive is tracked as well.
TEST(FrontEnd, KeyframesTriangulateNewPointsWithTheirCovisibleKeyframes) {
  struct Drive {
    FrontEndStats stats;
    double points_per_keyframe = 0.0, ate = 0.0, path = 0.0, scale = 0.0;
    int lost = 0;
  };
  auto run = [](int neighbours, Drive* d) {
    auto source = ScriptedDrive({{0.25, -0.1, 10.0}}, 10.0);
    ASSERT_TRUE(source);
    FrontEndOptions fo;
    fo.camera_height_m = SimOptions().camera.height_m;
    fo.triangulation_neighbours = neighbours;
    FrontEnd fe(source->camera(), fo);
    const std::optional<Tracked> t = TrackAgainstTruth(*source, fe, false);
    ASSERT_TRUE(t);
    d->lost = t->lost;
    d->path = t->path;
    fe.Finish();
    d->stats = fe.stats();
    int observed = 0;
    for (const auto& [id, kf] : fe.map().keyframes()) {
      for (int p : kf.points) {
        const MapPoint* mp = fe.map().point(p);
        observed += mp && !mp->bad;
      }
    }
    ASSERT_GT(fe.map().keyframes().size(), 5u);
    d->points_per_keyframe = static_cast<double>(observed) / fe.map().keyframes().size();
    auto S = AlignUmeyama(t->est, t->truth, true);
    ASSERT_TRUE(S);
    d->ate = AlignedRmse(t->est, t->truth, *S);
    d->scale = S->scale();
  };
  Drive with, without;
  run(5, &with);
  run(0, &without);
  EXPECT_EQ(without.stats.points_from_neighbours, 0);
  EXPECT_GT(with.stats.points_from_neighbours, 100);
  EXPECT_GT(with.points_per_keyframe, 1.1 * without.points_per_keyframe)
      << with.points_per_keyframe << " against " << without.points_per_keyframe;
  EXPECT_EQ(with.lost, 0);
  EXPECT_LT(with.ate, 0.02 * with.path) << "ATE " << with.ate << " m over " << with.path << " m";
  EXPECT_NEAR(with.scale, 1.0, 0.05);
}

// Turning on the spot between two straight stretches: the keyframes of the turn hardly move,
// so their floor points show no scale, and the scale checks then are skipped instead of
// rescaling the map by whatever they measured. The map stays metric through the turn.
TEST(FrontEnd, TurningOnTheSpotLeavesTheScaleAlone) {
  auto source = ScriptedDrive({{0.25, 0.0, 3.0}, {0.0, 0.6, 8.0}, {0.25, 0.0, 3.0}}, 14.0);
  ASSERT_TRUE(source);
  FrontEndOptions fo;
  fo.camera_height_m = SimOptions().camera.height_m;
  FrontEnd fe(source->camera(), fo);
  const std::optional<Tracked> t = TrackAgainstTruth(*source, fe, true);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->lost, 0);
  EXPECT_GT(fe.stats().scale_checks_without_translation, 0)
      << fe.stats().rescales << " rescales, " << fe.stats().scale_checks_implausible << " implausible";
  auto S = AlignUmeyama(t->est, t->truth, true);
  ASSERT_TRUE(S);
  EXPECT_NEAR(S->scale(), 1.0, 0.08);
}

// A camera on the wheel axle that stands still for a second and then turns slowly on the spot:
// no parallax, so no map (the mount is not given: two-view initialisation only), but every frame
// keeps its orientation relative to the first from its tracks' pure rotation, chained across the
// initialisation references (replaced every 5 frames here, so that the chain is long).
TEST(FrontEnd, BeforeAMapACameraTurningAboutItsCentreKeepsItsOrientation) {
  auto source = ScriptedDrive({{0.0, 0.0, 1.0}, {0.0, 0.1, 8.0}}, 9.0, FaultSchedule(), 0.0);  // the camera on the axle
  ASSERT_TRUE(source);
  FrontEndOptions fo;
  fo.init_max_frames = 5;
  FrontEnd fe(source->camera(), fo);
  std::optional<SE3> T_W_C0;
  int oriented = 0, frames = 0;
  double worst_deg = 0.0, turned_deg = 0.0;
  ASSERT_TRUE(TrackAll(*source, fe, [&](const Frame& f, const TrackResult& r) {
    ++frames;
    if (!T_W_C0) T_W_C0 = *f.T_W_C;
    if (!r.R_first_C) return;
    ++oriented;
    const Eigen::Quaterniond truth = T_W_C0->rotation().inverse() * f.T_W_C->rotation();
    turned_deg = Eigen::AngleAxisd(truth).angle() * 180.0 / M_PI;
    worst_deg = std::max(worst_deg, Eigen::AngleAxisd(truth.inverse() * *r.R_first_C).angle() * 180.0 / M_PI);
  }));
  EXPECT_EQ(fe.stats().initializations, 0);
  EXPECT_EQ(oriented, frames);
  EXPECT_GT(turned_deg, 40.0);
  EXPECT_LT(worst_deg, 1.5) << "over " << turned_deg << " deg of turn";
}

// The same camera turning faster (0.5 rad/s, 90 degrees): its tracks move enough for a two-view
// initialisation to be tried, and a homography "found" 1.5 degrees of median parallax in them
// (noise, fitted by its 5 parameters beyond a rotation's) and began a map at 1.9 s. GRIC prefers
// the pure rotation (two_view.h), so no map begins and every frame keeps its orientation.
TEST(FrontEnd, AFastTurnAboutTheCameraBeginsNoMap) {
  auto source = ScriptedDrive({{0.0, 0.0, 1.0}, {0.0, 0.5, 3.2}}, 4.2, FaultSchedule(), 0.0);  // the camera on the axle
  ASSERT_TRUE(source);
  FrontEnd fe(source->camera(), FrontEndOptions{});
  int oriented = 0, frames = 0;
  std::string refused;
  ASSERT_TRUE(TrackAll(*source, fe, [&](const Frame&, const TrackResult& r) {
    ++frames;
    oriented += r.R_first_C.has_value();
    if (r.reason.find("pure rotation") != std::string::npos) refused = r.reason;
  }));
  EXPECT_EQ(fe.stats().initializations, 0);
  EXPECT_FALSE(refused.empty());  // the test was made, not skipped
  EXPECT_EQ(oriented, frames);
}

// Turning on the spot from the first frame: the camera, 0.1 m ahead of the axle, swings on a
// circle of 0.1 m, and its views hold little parallax. With the camera's mount known, the first
// frame's floor corners placed on the floor plane begin the map at once, in metres: every frame is
// localised, and over the first two seconds the camera's path is found at its true size without
// any alignment (the map's frame is the first camera's). With floor_points_at_keyframes, keyframes
// whose frames are short of points place their new floor corners on the plane too. Two-view
// initialisation must wait for parallax, and its map has no metric scale until a scale check.
TEST(FrontEnd, WithTheMountKnownAMapBeginsOnTheFloorOfTheFirstFrame) {
  const std::vector<DriveSegment> turn = {{0.0, 0.6, 3.0}};
  const FrontEndOptions fo = MountKnownOptions();
  struct Run {
    int frames = 0, first_localised = -1;
    double worst_first_2s = 0.0;  // metres, unaligned
    FrontEndStats stats;
  };
  auto run = [&](const FrontEndOptions& options) {
    Run out;
    auto source = ScriptedDrive(turn, 3.0);
    if (!source) return out;
    FrontEnd fe(source->camera(), options);
    SE3 T_W_C0;
    TrackAll(*source, fe, [&](const Frame& f, const TrackResult& r) {
      if (out.frames == 0) T_W_C0 = *f.T_W_C;
      if (r.T_W_C && out.first_localised < 0) out.first_localised = out.frames;
      if (r.T_W_C && out.frames < 30) {
        const Eigen::Vector3d truth = (T_W_C0.Inverse() * *f.T_W_C).translation();  // in the first camera
        out.worst_first_2s = std::max(out.worst_first_2s, (r.T_W_C->translation() - truth).norm());
      }
      ++out.frames;
    });
    out.stats = fe.stats();
    return out;
  };
  const Run floor = run(fo);
  ASSERT_EQ(floor.frames, 46);
  EXPECT_EQ(floor.first_localised, 0);
  EXPECT_EQ(floor.stats.floor_initializations, 1);
  EXPECT_EQ(floor.stats.losses, 0);
  EXPECT_GE(floor.stats.floor_points, fo.floor_init_min_points);
  EXPECT_LT(floor.worst_first_2s, 0.015);

  // Every frame short of points (the threshold above any frame's inliers): with
  // floor_points_at_keyframes (on by default) each keyframe's new floor corners become points on
  // the floor plane too.
  FrontEndOptions weak = fo;
  weak.floor_points_at_keyframes = true;
  weak.floor_points_below_inliers = 100000;
  const Run weak_floor = run(weak);
  weak.floor_points_at_keyframes = false;
  const Run weak_candidates = run(weak);
  EXPECT_EQ(weak_floor.stats.losses, 0);
  EXPECT_EQ(weak_candidates.stats.losses, 0);
  EXPECT_GT(weak_floor.stats.floor_points, weak_candidates.stats.floor_points + 100);
  EXPECT_EQ(weak_candidates.stats.floor_points, floor.stats.floor_points) << "the first frame's only";
  // Looser: a floor point inherits its keyframe's pose error, and from keyframe to keyframe the
  // errors add up as a visual odometry's do.
  EXPECT_LT(weak_floor.worst_first_2s, 0.05);

  FrontEndOptions two_view = fo;
  two_view.camera_mount_known = false;
  const Run parallax = run(two_view);
  EXPECT_EQ(parallax.stats.floor_initializations, 0);
  EXPECT_EQ(parallax.stats.floor_points, 0);
  EXPECT_GT(parallax.first_localised, 0) << "two views need parallax first";
}

// A faint floor (the contrast cut to a quarter, and not stretched back): a keyframe whose frame is
// short of points looks for corners as an initialisation frame does (at init_floor_fast_threshold
// in the cells short of them), and its floor corners become floor points. The first frame's floor
// initialisation looks that way in both runs, so the difference is the keyframes'.
TEST(FrontEnd, AKeyframeShortOfPointsLooksForFaintFloorCornersAsAnInitialisationFrameDoes) {
  const ImageChange faint = [](const cv::Mat& gray) {
    cv::Mat out;
    gray.convertTo(out, CV_8U, 1.0 / 4.0, 96.0);
    return out;
  };
  FrontEndOptions fo = MountKnownOptions();
  fo.floor_points_below_inliers = 100000;  // every keyframe short of points
  fo.stretch.below_stddev = 0.0;
  auto run = [&](bool like_initialisation) {
    auto source = ScriptedDrive({{0.2, 0.4, 4.0}}, 4.0);
    FrontEndStats stats;
    if (!source) return stats;
    FrontEndOptions o = fo;
    o.weak_keyframe_corners_like_initialisation = like_initialisation;
    FrontEnd fe(source->camera(), o);
    EXPECT_TRUE(TrackAll(*source, fe, nullptr, faint));
    EXPECT_TRUE(fe.metric());
    return fe.stats();
  };
  const FrontEndStats low = run(true), usual = run(false);
  EXPECT_EQ(low.floor_initializations, 1);
  EXPECT_EQ(usual.floor_initializations, 1);
  // 236 against 151 when written, 53 of them the first frame's in both.
  EXPECT_GT(low.floor_points, usual.floor_points + 50) << low.floor_points << " against " << usual.floor_points;
  EXPECT_EQ(low.losses, 0);
}

// A place met again: one lap and a bit of a circle. Without the local-map search no point seen
// at the start is seen again after the lap (no track lives that long): the lap's end maps the
// start's views again with new points. With it, the keyframes after the lap find some of the
// start's points (the lap's drift moves the rest beyond the search window), and the lap is
// tracked no worse.
TEST(FrontEnd, ALapFindsTheMapPointsOfItsStartAgain) {
  struct Lap {
    FrontEndStats stats;
    int shared_with_start = 0;  // map points seen in the lap's first seconds and again after it
    double ate = 0.0, path = 0.0;
  };
  auto run = [](bool search, Lap* lap) {
    auto source = ScriptedDrive({{0.3, 0.4, 18.0}}, 18.0);
    ASSERT_TRUE(source);
    FrontEndOptions fo;
    fo.camera_height_m = SimOptions().camera.height_m;
    fo.search_local_map = search;
    FrontEnd fe(source->camera(), fo);
    const std::optional<Tracked> t = TrackAgainstTruth(*source, fe, true);
    ASSERT_TRUE(t);
    lap->path = t->path;
    fe.Finish();
    lap->stats = fe.stats();
    const auto& kfs = fe.map().keyframes();
    ASSERT_GT(kfs.size(), 20u);
    // Points seen in the lap's first 4 s and again after the lap (15.7 s).
    std::set<int> start_points, shared;
    for (const auto& [id, kf] : kfs) {
      if (kf.t < 4.0) start_points.insert(kf.points.begin(), kf.points.end());
    }
    for (const auto& [id, kf] : kfs) {
      if (kf.t < 2.0 * M_PI / 0.4) continue;
      for (int p : kf.points) {
        const MapPoint* mp = fe.map().point(p);
        if (mp && !mp->bad && start_points.count(p)) shared.insert(p);
      }
    }
    lap->shared_with_start = static_cast<int>(shared.size());
    const std::optional<double> ate = t->Ate();
    ASSERT_TRUE(ate);
    lap->ate = *ate;
  };
  Lap with, without;
  run(true, &with);
  run(false, &without);
  EXPECT_EQ(without.stats.points_refound, 0);
  EXPECT_EQ(without.shared_with_start, 0);  // tracks do not live a whole lap
  EXPECT_GT(with.stats.points_refound, 40);
  EXPECT_GE(with.shared_with_start, 6);
  EXPECT_LT(with.ate, 0.02 * with.path);
  EXPECT_LT(with.ate, 1.25 * without.ate) << "without the search: " << without.ate << " m";
}

// A drive of straight stretches, a turn on the spot and an arc, with and without the ground
// robot's motion prior (ground_motion_prior.h, the simulated robot's camera mount). With it the
// estimate moves as the robot does — from frame to frame, less tilt and less sideways slide of
// the base — and the drive is tracked within the same bound.
TEST(FrontEnd, TheGroundMotionPriorMakesTheEstimateMoveAsAGroundRobot) {
  struct Drive {
    double ate = 0.0, path = 0.0, tilt_deg = 0.0, slide_mm = 0.0;  // tilt, slide: mean per frame
    int lost = 0;
  };
  const SimOptions sim;
  GroundMotionPrior mount;
  mount.height_m = sim.camera.height_m;
  mount.forward_m = sim.camera.forward_m;
  mount.pitch_deg = sim.camera.pitch_deg;
  auto run = [&](bool prior, Drive* d) {
    auto source = ScriptedDrive({{0.25, 0.0, 3.0}, {0.0, 0.8, 3.0}, {0.25, 0.3, 5.0}}, 11.0);
    ASSERT_TRUE(source);
    FrontEndOptions fo;
    fo.camera_height_m = sim.camera.height_m;
    fo.ground_motion = mount;
    fo.ground_motion.enabled = prior;
    FrontEnd fe(source->camera(), fo);
    const std::optional<Tracked> t = TrackAgainstTruth(*source, fe, true);
    ASSERT_TRUE(t);
    const std::vector<SE3>& T_C_W = t->T_C_W;
    ASSERT_GT(T_C_W.size(), 100u);
    d->lost = t->lost;
    d->path = t->path;
    const std::optional<double> ate = t->Ate();
    ASSERT_TRUE(ate);
    d->ate = *ate;
    for (size_t i = 1; i < T_C_W.size(); ++i) {
      const Eigen::Vector4d e = GroundMotionError(T_C_W[i - 1], T_C_W[i], mount.T_B_C());
      d->tilt_deg += std::hypot(e[0], e[1]) * 180.0 / M_PI;
      d->slide_mm += std::abs(e[3]) * 1000.0;
    }
    d->tilt_deg /= static_cast<double>(T_C_W.size() - 1);
    d->slide_mm /= static_cast<double>(T_C_W.size() - 1);
  };
  Drive with, without;
  run(true, &with);
  run(false, &without);
  EXPECT_EQ(with.lost, 0);
  EXPECT_LT(with.ate, 0.02 * with.path) << "ATE " << with.ate << " m over " << with.path << " m";
  EXPECT_LT(with.tilt_deg, 0.5 * without.tilt_deg) << with.tilt_deg << " against " << without.tilt_deg << " deg";
  EXPECT_LT(with.slide_mm, 0.75 * without.slide_mm) << with.slide_mm << " against " << without.slide_mm << " mm";
}

// A fast turn on the spot (44 deg/s) between two straight stretches, with the floor's scale and
// the prior between frames. The camera, 0.1 m ahead of the axle, swings 5 mm sideways a frame;
// taken for a turn about the camera's own centre, the turn comes out too large. Two things hold
// the keyframes on the arc, and the options before session 30 had neither: the prior's rise and
// slide in the local bundle adjustment (ba_ground_lengths), and floor baselines long enough to
// measure the arc's chord (floor_pair_min_s 0.6: a predecessor 3 frames back is 1.5 cm away, too
// close for the floor to give a length). With them: less sideways slide of the base, and less
// heading lost through the turn.
TEST(FrontEnd, ATurnOnTheSpotKeepsItsArc) {
  struct Turn {
    double slide_mm = 0.0, heading_error_deg = 0.0;  // slide: mean per frame over the turn
    int lost = 0;
  };
  const SimCameraOptions camera = SimOptions().camera;
  auto run = [&](bool before, Turn* out) {
    auto source = ScriptedDrive({{0.25, 0.0, 3.0}, {0.0, 0.77, 4.0}, {0.25, 0.0, 1.0}}, 8.0);
    ASSERT_TRUE(source);
    FrontEndOptions fo;
    fo.camera_height_m = camera.height_m;
    fo.camera_mount_known = true;
    fo.floor_scale = true;
    fo.ground_motion.enabled = true;
    fo.ground_motion.height_m = camera.height_m;
    fo.ground_motion.forward_m = camera.forward_m;
    fo.ground_motion.pitch_deg = camera.pitch_deg;
    if (before) {
      fo.ba_ground_lengths = false;
      fo.floor_pair_min_s = 0.0;
    }
    FrontEnd fe(source->camera(), fo);
    std::vector<SE3> est, truth;  // T_C_W of the turn's frames, once metric
    TrackAll(*source, fe, [&](const Frame& f, const TrackResult& r) {
      out->lost += r.state == TrackingState::kLost;
      if (f.t < 3.1 || f.t > 6.9 || !r.T_W_C || !fe.metric() || r.segment != 0) return;
      est.push_back(r.T_W_C->Inverse());
      truth.push_back(f.T_W_C->Inverse());
    });
    ASSERT_GT(est.size(), 40u);
    for (size_t i = 1; i < est.size(); ++i) {
      out->slide_mm += std::abs(GroundMotionError(est[i - 1], est[i], fo.ground_motion.T_B_C())[3]) * 1000.0;
    }
    out->slide_mm /= static_cast<double>(est.size() - 1);
    const Eigen::Quaterniond turn_est = est.back().rotation() * est.front().rotation().conjugate();
    const Eigen::Quaterniond turn_true = truth.back().rotation() * truth.front().rotation().conjugate();
    out->heading_error_deg = Eigen::AngleAxisd(turn_est * turn_true.conjugate()).angle() * 180.0 / M_PI;
  };
  Turn with, without;
  run(false, &with);
  run(true, &without);
  EXPECT_EQ(with.lost, 0);
  // Measured: 1.05 against 1.55 mm, 2.0 against 3.3 deg over the 176 deg turn (each alone: the
  // lengths 1.0 mm, 1.9 deg; the pairs 0.97 mm, 2.3 deg).
  EXPECT_LT(with.slide_mm, 0.75 * without.slide_mm) << with.slide_mm << " against " << without.slide_mm << " mm";
  EXPECT_LT(with.heading_error_deg, 0.75 * without.heading_error_deg)
      << with.heading_error_deg << " against " << without.heading_error_deg << " deg";
}

// Keyframe layers: forward, then back over the same stretch with the same heading. The way back
// repeats views that are keyframes already, so layer 2 (with the shipped vocabulary) turns some
// of the frames that layer 1 sent away, and fewer keyframes are made than without it.
TEST(FrontEnd, Layer2TurnsAwayFramesThatRepeatAKeyframesView) {
  auto run = [](bool with_vocabulary, FrontEndStats* stats) {
    auto source = ScriptedDrive({{0.25, 0.0, 4.0}, {-0.25, 0.0, 4.0}}, 8.0);
    ASSERT_TRUE(source);
    std::shared_ptr<const Vocabulary> vocabulary;
    if (with_vocabulary) {
      auto v = Vocabulary::Load(FindShippedFile("models/orb_vocabulary.tnxv"));
      ASSERT_TRUE(v) << v.error().message;
      vocabulary = std::make_shared<const Vocabulary>(std::move(*v));
    }
    FrontEndOptions fo;
    fo.camera_height_m = SimOptions().camera.height_m;
    FrontEnd fe(source->camera(), fo, vocabulary);
    ASSERT_TRUE(TrackAll(*source, fe));
    fe.Finish();
    *stats = fe.stats();
  };
  FrontEndStats with, without;
  run(true, &with);
  run(false, &without);
  EXPECT_EQ(without.layer2_rejected, 0);
  EXPECT_GT(with.layer2_rejected, 0);
  EXPECT_LT(with.keyframes, without.keyframes);
  EXPECT_EQ(with.layer1_passed, with.keyframes - with.initializations * 2 + with.layer2_rejected);
  EXPECT_GT(with.sequential_verified, 0);
}

// The forward arc of the tests above (10 s at 15 fps, the camera's height known) tracked with
// `fo`, frame i given as change(i, rendered grey frame): the tracking against the truth and the
// front-end's stats (no tracking if the simulator cannot start: ScriptedDrive fails the test).
struct DriveRun {
  std::optional<Tracked> tracked;
  FrontEndStats stats;
};
DriveRun TrackChangedDrive(FrontEndOptions fo, const std::function<cv::Mat(int, const cv::Mat&)>& change,
                           bool first_segment_only, const std::function<void(FrontEnd&)>& after = nullptr,
                           std::shared_ptr<const Vocabulary> vocabulary = nullptr) {
  DriveRun run;
  auto source = ScriptedDrive({{0.25, -0.1, 10.0}}, 10.0);
  if (!source) return run;
  fo.camera_height_m = SimOptions().camera.height_m;
  FrontEnd fe(source->camera(), fo, std::move(vocabulary));
  int frame = 0;
  run.tracked = TrackAgainstTruth(*source, fe, first_segment_only,
                                  [&](const cv::Mat& gray) { return change(frame++, gray); });
  run.stats = fe.stats();
  if (after) after(fe);
  return run;
}

// The drive above with the light dimmed to a fifth from 5 s on (the fault schedule's exposure
// fault is such a step): KLT through the pair's common grey map cannot follow a step of
// brightness (the retry matched in grey is off here). With the re-acquisition, the step's frame
// is found again by descriptor in the map's last keyframes and the drive stays in one map, as
// accurate as by day; without it, the step is a loss and a new map.
TEST(FrontEnd, AStepOfLightIsFoundAgainInTheSameMap) {
  const auto dimmed = [](int frame, const cv::Mat& gray) {
    if (frame < 75) return gray;  // from 5 s on (15 fps)
    cv::Mat out;
    gray.convertTo(out, CV_8U, 0.2);
    return out;
  };
  FrontEndOptions on;
  on.klt_photometric_retry = 0.0;
  FrontEndOptions off = on;
  off.reacquire_keyframes = 0;
  const DriveRun with = TrackChangedDrive(on, dimmed, true);
  const DriveRun without = TrackChangedDrive(off, dimmed, true);
  ASSERT_TRUE(with.tracked && without.tracked);
  EXPECT_GE(without.stats.losses, 1);
  EXPECT_GE(without.stats.initializations, 2);  // a new map after the loss
  EXPECT_EQ(with.stats.losses, 0);
  EXPECT_EQ(with.stats.initializations, 1);
  EXPECT_GE(with.stats.reacquisitions, 1);
  EXPECT_LE(with.stats.reacquisitions, with.stats.reacquisition_attempts);
  ASSERT_GT(with.tracked->est.size(), 100u);
  EXPECT_LT(with.tracked->Ate().value_or(1e9), 0.02 * with.tracked->path);
}

// The drive with the contrast fading from 4 s on to 6 % at 6 s (a spread of 1-2 grey levels:
// stretched, still usable) and back at once, as a textureless approach of the fault schedule
// ends. KLT through the pair's common grey map (the full-contrast frame's: none) sees the last
// faded frame flat and keeps no track; the retry with the previous frame matched in grey follows
// the step and the drive stays in one map. The re-acquisition is off, so that a failure of KLT
// is a loss.
TEST(FrontEnd, AContrastThatComesBackAtOnceIsFollowedByKlt) {
  const auto fading = [](int frame, const cv::Mat& gray) {
    if (frame < 60 || frame >= 90) return gray;
    const double residual = 1.0 - (frame - 59) * (1.0 - 0.06) / 30.0;
    const double mean = cv::mean(gray)[0];
    cv::Mat out;
    gray.convertTo(out, CV_8U, residual, (1.0 - residual) * mean);
    return out;
  };
  FrontEndOptions with_retry;
  with_retry.reacquire_keyframes = 0;
  with_retry.reacquire_seconds = 0.0;
  FrontEndOptions without_retry = with_retry;
  without_retry.klt_photometric_retry = 0.0;
  const DriveRun with = TrackChangedDrive(with_retry, fading, true);
  const DriveRun without = TrackChangedDrive(without_retry, fading, true);
  ASSERT_TRUE(with.tracked && without.tracked);
  EXPECT_EQ(with.stats.bad_frames, 0);
  EXPECT_GE(without.stats.losses, 1);
  EXPECT_EQ(without.stats.klt_photometric_retries, 0);
  EXPECT_EQ(with.stats.losses, 0);
  EXPECT_EQ(with.stats.initializations, 1);
  EXPECT_GE(with.stats.klt_photometric_recoveries, 1);
  EXPECT_LE(with.stats.klt_photometric_recoveries, with.stats.klt_photometric_retries);
  ASSERT_GT(with.tracked->est.size(), 100u);
  // The faded frames' poses are as noisy as the dim drive's (5 %; 2 % by day).
  EXPECT_LT(with.tracked->Ate().value_or(1e9), 0.05 * with.tracked->path);
}

// A glitch for TrackChangedDrive: from 5 s on (15 fps), three frames of one image of the scene
// turned upside down.
std::function<cv::Mat(int, const cv::Mat&)> UpsideDownGlitch() {
  return [frozen = cv::Mat()](int frame, const cv::Mat& gray) mutable {
    if (frame < 75 || frame >= 78) return gray;
    if (frozen.empty()) cv::flip(gray, frozen, -1);
    return frozen;
  };
}

// The same drive with a glitch from 5 s on: three frames of one image of the scene turned upside
// down (they pass the frame check, but KLT cannot follow them and they hold no parallax). The
// first of them is a loss; with the lost map kept (reacquire_seconds), the first real frame after
// the glitch is found again in it and the drive stays in one map; without, the loss begins a new
// map.
TEST(FrontEnd, ALossIsFoundAgainInTheLostMapWhileTheNextOneInitialises) {
  FrontEndOptions off;
  off.reacquire_seconds = 0.0;
  const DriveRun kept = TrackChangedDrive(FrontEndOptions{}, UpsideDownGlitch(), /*first_segment_only=*/true);
  const DriveRun given_up = TrackChangedDrive(off, UpsideDownGlitch(), /*first_segment_only=*/false);
  ASSERT_TRUE(kept.tracked && given_up.tracked);
  EXPECT_GE(given_up.stats.losses, 1);
  EXPECT_GE(given_up.stats.initializations, 2);
  EXPECT_EQ(given_up.stats.lost_map_reacquisitions, 0);
  EXPECT_EQ(kept.stats.losses, 1);
  EXPECT_EQ(kept.stats.initializations, 1);
  EXPECT_EQ(kept.stats.lost_map_reacquisitions, 1);
  EXPECT_EQ(kept.stats.lost_maps_given_up, 0);
  EXPECT_LE(kept.stats.lost_map_attempts, 6);
  ASSERT_GT(kept.tracked->est.size(), 100u);
  EXPECT_LT(kept.tracked->Ate().value_or(1e9), 0.02 * kept.tracked->path);
}

// The drive of TrackChangedDrive, kidnapped back to its start at 9 s (2.2 m from there), each
// frame after it showing two places at once: its left half the start as the camera sees it, its
// right half the view of 1 s before the kidnap, near the lost pose. What the front-end did, and
// the farthest from the truth that a frame after the kidnap was localised in the lost map.
struct KidnapRun {
  FrontEndStats stats;
  int resumed_frames = 0;
  double worst_resumed_error = 0.0;
  std::string ambiguity;
};
KidnapRun TrackKidnapToTwoPlaces(FrontEndOptions fo, std::shared_ptr<const Vocabulary> vocabulary) {
  constexpr double kKidnapAt = 9.0;
  KidnapRun run;
  Fault kidnap;
  kidnap.type = Fault::Type::kKidnap;
  kidnap.at = kKidnapAt;
  kidnap.to_spawn = true;
  auto source = ScriptedDrive({{0.25, -0.1, 20.0}}, kKidnapAt + 3.0, FaultSchedule({kidnap}));
  if (!source) return run;
  fo.camera_height_m = SimOptions().camera.height_m;
  FrontEnd fe(source->camera(), fo, std::move(vocabulary));
  std::vector<Eigen::Vector3d> est, truth, est_after, truth_after;
  cv::Mat view_before;
  while (true) {
    auto f = source->Next();
    EXPECT_TRUE(f) << (f ? "" : f.error().message);
    if (!f || !*f) break;
    const Frame& frame = **f;
    cv::Mat gray;
    cv::cvtColor(frame.image, gray, cv::COLOR_BGR2GRAY);
    if (frame.t <= kKidnapAt - 1.0) view_before = gray.clone();
    if (frame.t >= kKidnapAt) {
      const cv::Range right(gray.cols / 2, gray.cols);
      view_before.colRange(right).copyTo(gray.colRange(right));
    }
    const TrackResult r = fe.Track(gray, frame.t, frame.ground_mask);
    if (!r.ambiguous_match.empty()) run.ambiguity = r.ambiguous_match;
    if (!r.T_W_C || r.segment != 0 || !fe.metric()) continue;
    (frame.t < kKidnapAt ? est : est_after).push_back(r.T_W_C->translation());
    (frame.t < kKidnapAt ? truth : truth_after).push_back(frame.T_W_C->translation());
  }
  run.stats = fe.stats();
  run.resumed_frames = static_cast<int>(est_after.size());
  const auto S = AlignUmeyama(est, truth, true);
  EXPECT_TRUE(S);
  if (!S) return run;
  for (size_t i = 0; i < est_after.size(); ++i) {
    run.worst_resumed_error = std::max(run.worst_resumed_error, ((*S) * est_after[i] - truth_after[i]).norm());
  }
  return run;
}

// The kidnap to two places: the first frame after it matches the map's last keyframes, near the
// lost pose, and as well its first keyframes, which put the camera 1.9 m elsewhere. Without the
// rival check tracking goes on in the map at the lost pose, 1.9 m from the truth, for good; with
// it, the frame is a loss, and the lost map is given up at its next such frame (the new map's
// merge would decide).
TEST(FrontEnd, AFrameThatMatchesTwoPlacesDoesNotResumeTheLostMap) {
  auto vocabulary = Vocabulary::Load(FindShippedFile("models/orb_vocabulary.tnxv"));
  ASSERT_TRUE(vocabulary) << vocabulary.error().message;
  const std::shared_ptr<const Vocabulary> shared = std::make_shared<Vocabulary>(std::move(*vocabulary));
  FrontEndOptions without_rivals;
  without_rivals.reacquire_rival_candidates = 0;
  const KidnapRun with = TrackKidnapToTwoPlaces(FrontEndOptions{}, shared);
  const KidnapRun without = TrackKidnapToTwoPlaces(without_rivals, shared);
  EXPECT_EQ(without.stats.reacquisitions + without.stats.lost_map_reacquisitions, 1);
  EXPECT_GT(without.resumed_frames, 10);
  EXPECT_GT(without.worst_resumed_error, 1.0);
  EXPECT_EQ(with.stats.losses, 1);
  EXPECT_GE(with.stats.rivals, 1);
  EXPECT_EQ(with.stats.lost_map_reacquisitions, 0);
  EXPECT_EQ(with.stats.lost_maps_given_up, 1);
  EXPECT_EQ(with.resumed_frames, 0);
  EXPECT_NE(with.ambiguity.find("apart"), std::string::npos) << with.ambiguity;
}

// The glitch again, the lost map given up at once: the drive ends in two maps of one stretch.
// After the run, the second map's keyframes look for their place among the first map's keyframes
// alone (SearchMergeLoops, the end-of-run search of leftover_merges.h): the first of them, which
// sees what the first map's last keyframe saw, verifies a loop to it (the later ones, driven on
// towards the wall, see it too near to match); among no candidates none is found.
TEST(FrontEnd, AfterTheRunAKeyframeFindsItsPlaceInAnotherMap) {
  auto vocabulary = Vocabulary::Load(FindShippedFile("models/orb_vocabulary.tnxv"));
  ASSERT_TRUE(vocabulary) << vocabulary.error().message;
  FrontEndOptions fo;
  fo.reacquire_seconds = 0.0;
  int second_map_keyframes = 0, with_loops = 0, loops = 0, without_candidates = 0;
  const DriveRun run = TrackChangedDrive(fo, UpsideDownGlitch(), false, [&](FrontEnd& fe) {
    fe.Finish();
    const auto segment_of = [&](int k) {
      const auto v = fe.view(k);
      return v ? v->segment : -1;
    };
    const auto in_first_map = [&](int k) { return segment_of(k) == 0; };
    for (int id = 0; fe.view(id); ++id) {
      if (segment_of(id) != 1) continue;
      ++second_map_keyframes;
      const std::vector<Constraint> found = fe.SearchMergeLoops(id, in_first_map);
      for (const Constraint& c : found) {
        EXPECT_TRUE(c.verified);
        EXPECT_EQ(c.kind, ConstraintKind::kLoop);
        EXPECT_EQ(c.from, id);
        EXPECT_EQ(segment_of(c.to), 0);
      }
      with_loops += !found.empty();
      loops += static_cast<int>(found.size());
      without_candidates += static_cast<int>(fe.SearchMergeLoops(id, [](int) { return false; }).size());
    }
  }, std::make_shared<const Vocabulary>(std::move(*vocabulary)));
  ASSERT_TRUE(run.tracked);
  EXPECT_GE(run.stats.initializations, 2);
  EXPECT_GE(second_map_keyframes, 5);
  EXPECT_GE(with_loops, 1) << loops << " loops from " << second_map_keyframes << " keyframes";
  EXPECT_EQ(without_candidates, 0);
}

// The drive with 3 s of black frames from 5 s on (a blackout; through 1 s it tracks on), or with
// the glitch above (frames seen, which could be a kidnap), each a loss and a new map at once: the
// new map's keyframes tell the back-end that it began after a blind loss of segment 0 only after
// the blackout (BackEndKeyframe::blind_after_segment), so that no merge may make the robot jump
// there.
TEST(FrontEnd, AMapBegunAfterABlackoutSaysItsLossWasBlind) {
  FrontEndOptions fo;
  fo.reacquire_keyframes = 0;  // every failure a loss ...
  fo.reacquire_seconds = 0.0;  // ... and a new map at once
  const auto blackout = [](int frame, const cv::Mat& gray) {
    return frame >= 75 && frame < 120 ? cv::Mat(gray.size(), gray.type(), cv::Scalar(0)) : gray;
  };
  for (const bool blind : {true, false}) {
    std::vector<BackEndKeyframe> keyframes;
    const auto take = [&](FrontEnd& fe) {
      fe.Finish();
      keyframes = fe.TakeCompletedKeyframes();
    };
    const std::function<cv::Mat(int, const cv::Mat&)> change = blind ? blackout : UpsideDownGlitch();
    const DriveRun run = TrackChangedDrive(fo, change, false, take);
    ASSERT_TRUE(run.tracked);
    EXPECT_GE(run.stats.losses, 1) << blind;
    int first = 0, later = 0;
    for (const BackEndKeyframe& k : keyframes) {
      if (k.segment == 0) {
        EXPECT_EQ(k.blind_after_segment, -1);
        ++first;
      } else {
        EXPECT_EQ(k.blind_after_segment, k.segment == 1 && blind ? 0 : -1) << blind << " " << k.segment;
        ++later;
      }
    }
    EXPECT_GT(first, 0) << blind;
    EXPECT_GT(later, 0) << blind;
  }
}

TEST(FrontEnd, BadFramesAreMarkedLostWithTheirReasonAndDoNotCrash) {
  const PinholeCamera cam = PinholeCamera::FromFovY(160, 120, M_PI / 3);
  FrontEnd fe(cam, FrontEndOptions{});
  cv::Mat noise(120, 160, CV_8UC1);
  cv::RNG(3).fill(noise, cv::RNG::UNIFORM, 0, 255);
  EXPECT_EQ(fe.Track(noise, 0.0).state, TrackingState::kInitializing);
  auto reason = [&](const cv::Mat& m, double t) {
    const TrackResult r = fe.Track(m, t);
    EXPECT_EQ(r.state, TrackingState::kLost);
    return r.reason;
  };
  EXPECT_NE(reason(cv::Mat(120, 160, CV_8UC1, cv::Scalar(0)), 0.1).find("too dark"), std::string::npos);
  EXPECT_NE(reason(cv::Mat(120, 160, CV_8UC1, cv::Scalar(255)), 0.2).find("saturated"), std::string::npos);
  EXPECT_NE(reason(cv::Mat(120, 160, CV_8UC1, cv::Scalar(128)), 0.3).find("textureless"), std::string::npos);
  EXPECT_NE(reason(noise, 0.3).find("timestamp"), std::string::npos);
  EXPECT_NE(reason(cv::Mat(100, 100, CV_8UC1, cv::Scalar(9)), 0.4).find("calibration"), std::string::npos);
  EXPECT_NE(reason(cv::Mat(), 0.5).find("empty"), std::string::npos);
  cv::Mat blurred;
  cv::GaussianBlur(noise, blurred, cv::Size(0, 0), 60);
  const TrackResult b = fe.Track(blurred, 0.6);  // blurred to a smooth grey (spread 0.5): no texture left
  EXPECT_EQ(b.state, TrackingState::kLost);
  EXPECT_NE(b.reason.find("textureless"), std::string::npos) << b.reason;
  EXPECT_EQ(fe.stats().bad_frames, 7);
  EXPECT_NE(fe.Track(noise, 0.7).state, TrackingState::kLost);  // and a good frame after them is taken
}

}  // namespace
}  // namespace tenax
