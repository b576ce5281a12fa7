#include "tenax/vlm/back_end.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <random>

#include <gtest/gtest.h>

#include "tenax/geometry/alignment.h"

namespace tenax {
namespace {

// Keyframes on a circle (radius 3 m) looking along the direction of travel, T_W_K.
SE3 OnCircle(double a) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ()));
  return SE3(q, Eigen::Vector3d(3.0 * std::cos(a), 3.0 * std::sin(a), 0.0));
}

Constraint TrueLoop(int from, int to, const SE3& T_W_from, const SE3& T_W_to) {
  Constraint c;
  c.kind = ConstraintKind::kLoop;
  c.from = from;
  c.to = to;
  c.verified = true;
  c.inliers = 80;
  c.T_to_from = T_W_to.Inverse() * T_W_from;
  c.scale = 1.0;
  c.scale_known = true;
  c.information = 1e4 * Eigen::Matrix<double, 6, 6>::Identity();
  return c;
}

// The odometry constraint from keyframe `from` to the one before it.
Constraint SequentialConstraint(int from) {
  Constraint seq;
  seq.kind = ConstraintKind::kSequential;
  seq.from = from;
  seq.to = from - 1;
  seq.verified = true;
  seq.information = 1e4 * Eigen::Matrix<double, 6, 6>::Identity();
  return seq;
}

// Two laps of the circle with a tracking loss after 30 keyframes: segment 1 starts in its own
// frame (its first keyframe at the origin). Odometry rotations drift by `yaw_drift` per step.
// Loops: segment 1's keyframes meet segment 0's at the same angle from keyframe 45 on; false
// loops (wrong pairs) start after the merge. (Two mutually consistent false loops before any true
// one would merge the submaps wrongly: a limitation of the two-confirmation merge.)
struct Scenario {
  std::vector<BackEndKeyframe> inputs;
  std::vector<SE3> truth;  // T_W_K by keyframe id
};

// `segment_starts`: the keyframes where tracking starts again after a loss (each a new segment).
// `place`, when given: where on the laps keyframe k truly is (k itself by default; a kidnap
// carries a run of keyframes elsewhere).
Scenario MakeScenario(int loops_from, double yaw_drift, int false_loops, uint64_t seed,
                      const std::vector<int>& segment_starts = {0, 30},
                      const std::function<int(int)>& place = nullptr) {
  Scenario s;
  const int per_lap = 40, n = 80;
  for (int k = 0; k < n; ++k) s.truth.push_back(OnCircle(2.0 * M_PI * (place ? place(k) : k) / per_lap));
  std::mt19937_64 rng(seed);
  SE3 T_C_W;  // odometry of the current segment
  for (int k = 0; k < n; ++k) {
    const auto after = std::upper_bound(segment_starts.begin(), segment_starts.end(), k);
    const int segment = static_cast<int>(after - segment_starts.begin()) - 1;
    const bool starts = std::find(segment_starts.begin(), segment_starts.end(), k) != segment_starts.end();
    BackEndKeyframe b;
    b.id = k;
    b.segment = segment;
    b.t = k;
    b.metric = true;
    b.median_depth = 3.0;
    if (starts) {
      T_C_W = SE3();  // a new segment's frame is its first keyframe
    } else {
      const SE3 step = s.truth[k - 1].Inverse() * s.truth[k];  // T_prev_K
      const SE3 drift(Eigen::Quaterniond(Eigen::AngleAxisd(yaw_drift, Eigen::Vector3d::UnitZ())),
                      Eigen::Vector3d::Zero());
      const SE3 T_prev_W = T_C_W;
      T_C_W = (step * drift).Inverse() * T_prev_W;
      b.previous = k - 1;
      b.T_Cprev_W = T_prev_W;
      b.constraints.push_back(SequentialConstraint(k));
    }
    b.T_C_W = T_C_W;
    b.points.emplace_back(1000 + k, Eigen::Vector3d(0.0, 0.0, 3.0));  // one point 3 m ahead
    if (k >= loops_from && k - per_lap >= 0) {
      Constraint loop = TrueLoop(k, k - per_lap, s.truth[k], s.truth[k - per_lap]);
      loop.inlier_points = {{1000 + k, 1000 + k - per_lap}};  // the same place's point, seen again
      b.constraints.push_back(loop);
    }
    if (k >= loops_from + 5 && false_loops-- > 0) {
      // A wrong pair: "this is keyframe j" for a keyframe j far from k.
      std::uniform_int_distribution<int> pick(0, k - 15);
      int j = pick(rng);
      while ((k - j) % per_lap < 8 || (k - j) % per_lap > per_lap - 8) j = pick(rng);  // truly elsewhere
      // It claims the camera is near keyframe j (a small random offset, as a mistaken match gives).
      std::uniform_real_distribution<double> small(-0.3, 0.3);
      const SE3 offset(Eigen::Quaterniond(Eigen::AngleAxisd(small(rng), Eigen::Vector3d::UnitZ())),
                       Eigen::Vector3d(small(rng), small(rng), 0.0));
      b.constraints.push_back(TrueLoop(k, j, s.truth[j] * offset, s.truth[j]));
    }
    s.inputs.push_back(b);
  }
  return s;
}

// Position RMSE of the final keyframes (one submap) after Sim(3) alignment to the truth.
double AlignedRmseOf(const std::map<int, BackEndKeyframeState>& kfs, const std::vector<SE3>& truth) {
  std::vector<Eigen::Vector3d> est, gt;
  for (const auto& [id, k] : kfs) {
    est.push_back(k.S_M_K.translation());
    gt.push_back(truth[id].translation());
  }
  auto S = AlignUmeyama(est, gt, true);
  return S ? AlignedRmse(est, gt, *S) : 1e9;
}

std::map<int, BackEndKeyframeState> RunAll(const Scenario& s, BackEndOptions o, BackEndStats* stats = nullptr) {
  BackEnd be(o);
  for (const auto& k : s.inputs) be.AddKeyframe(k);
  be.Finish();
  if (stats) *stats = be.stats();
  return be.keyframes();
}

// Each keyframe sees 8 more points at fixed places in its camera frame (the laps repeat the same
// poses, so a keyframe and the one a lap before see the same points there), all on the plane 3 m
// ahead, or with every other one 0.5 m nearer; the loops match them.
void AddLoopPoints(bool off_the_plane, Scenario* s) {
  const auto id = [](int k, int j) { return 100000 + 100 * k + j; };
  for (BackEndKeyframe& b : s->inputs) {
    for (int j = 0; j < 8; ++j) {
      const double depth = off_the_plane && j % 2 ? 2.5 : 3.0;
      b.points.emplace_back(id(b.id, j), Eigen::Vector3d(0.4 * (j % 4) - 0.6, j < 4 ? -0.5 : 0.5, depth));
    }
    for (Constraint& c : b.constraints) {
      if (c.kind != ConstraintKind::kLoop) continue;
      for (int j = 0; j < 8; ++j) c.inlier_points.emplace_back(id(c.from, j), id(c.to, j));
    }
  }
}

TEST(BackEnd, ANewSubmapAtTheLossMergesAfterTheRevisit) {
  const Scenario s = MakeScenario(/*loops_from=*/45, /*yaw_drift=*/0.004, 0, 1);
  BackEndOptions o;
  o.asynchronous = false;
  o.merge_min_off_plane_points = 0;  // the scenario's loops match one point each
  BackEnd be(o);
  for (int k = 0; k < 45; ++k) be.AddKeyframe(s.inputs[k]);
  EXPECT_EQ(be.stats().submaps_created, 2);
  EXPECT_EQ(be.submaps().size(), 2u);  // before the revisit: two submaps
  for (size_t k = 45; k < s.inputs.size(); ++k) be.AddKeyframe(s.inputs[k]);
  const BackEndStats st = be.stats();
  EXPECT_EQ(st.submaps_merged, 1);
  ASSERT_EQ(be.submaps().size(), 1u);
  EXPECT_EQ(st.loops_switched_off, 0);
  const auto kfs = be.keyframes();
  EXPECT_LT(AlignedRmseOf(kfs, s.truth), 0.1);  // one frame, drift corrected (3 m radius)
  // Keyframes 45..79 of the second submap saw the first submap's points again: fused (the loop
  // 70 -> 30 ties two points of the same second segment and fuses nothing).
  EXPECT_EQ(st.points, 80);
  EXPECT_EQ(st.points_fused, 35 - 10);
  EXPECT_EQ(be.points().size(), 80u - (35 - 10));
  bool merged_event = false;
  for (const auto& e : be.TakeEvents()) merged_event |= e.type == "submaps_merged";
  EXPECT_TRUE(merged_event);
}

// A segment lost after 4 keyframes (a map begun in a spin) is discarded once the next begins:
// its keyframes, points and edges leave the map, later loops to it are ignored, and the submaps
// before and after it still merge. With min_submap_keyframes 0 it stays.
TEST(BackEnd, ASubmapLostYoungIsDiscardedWhenTheNextBegins) {
  const Scenario s = MakeScenario(/*loops_from=*/45, /*yaw_drift=*/0.004, 0, 1, {0, 30, 34});
  BackEndOptions o;
  o.asynchronous = false;
  o.merge_min_off_plane_points = 0;  // the scenario's loops match one point each
  BackEnd be(o);
  for (int k = 0; k < 34; ++k) be.AddKeyframe(s.inputs[k]);
  EXPECT_EQ(be.submaps().size(), 2u);  // the young submap is still tracking
  be.AddKeyframe(s.inputs[34]);
  BackEndStats st = be.stats();
  EXPECT_EQ(st.submaps_discarded, 1);
  EXPECT_EQ(st.keyframes_discarded, 4);
  EXPECT_EQ(be.submaps(), (std::vector<int>{0, 2}));
  for (int k = 30; k < 34; ++k) EXPECT_EQ(be.keyframes().count(k), 0u) << k;
  int discarded_events = 0;
  for (const auto& e : be.TakeEvents()) {
    if (e.type != "submap_discarded") continue;
    ++discarded_events;
    EXPECT_EQ(e.fields.at("keyframes").get<int>(), 4);
    EXPECT_EQ(e.fields.at("submap").get<int>(), 1);
  }
  EXPECT_EQ(discarded_events, 1);
  for (size_t k = 35; k < s.inputs.size(); ++k) be.AddKeyframe(s.inputs[k]);  // loops 70..73 -> 30..33 too
  be.Finish();
  st = be.stats();
  EXPECT_EQ(st.submaps_merged, 1);
  ASSERT_EQ(be.submaps().size(), 1u);
  EXPECT_EQ(be.keyframes().size(), 76u);
  EXPECT_EQ(be.ExportMap().keyframes.size(), 76u);
  EXPECT_EQ(be.points().size(), static_cast<size_t>(st.points - st.points_fused));
  EXPECT_LT(AlignedRmseOf(be.keyframes(), s.truth), 0.1);

  o.min_submap_keyframes = 0;
  BackEndStats kept;
  const auto all = RunAll(s, o, &kept);
  EXPECT_EQ(kept.submaps_discarded, 0);
  EXPECT_EQ(all.size(), 80u);
}

// Loops whose matched points all lie on one plane (a periodic floor fits a shifted pose as well)
// do not merge two submaps however many agree, until they come from two visits (sources 20
// keyframes apart); with points off the plane they merge at the third source.
TEST(BackEnd, LoopsThatRestOnOnePlaneMergeSubmapsOnlyOnASecondVisit) {
  struct Case {
    bool off_plane;
    int revisit_keyframes;
    int merges;
    double merged_at;  // the keyframe (its t) whose loop merged the submaps
  };
  // Loops come from keyframe 45 on, one per keyframe; a ready merge waits 10 keyframes more.
  for (const Case& x : {Case{true, 20, 1, 57.0}, Case{false, 20, 1, 75.0}, Case{false, 1000, 0, -1.0}}) {
    Scenario s = MakeScenario(45, 0.004, 0, 1);
    AddLoopPoints(x.off_plane, &s);
    BackEndOptions o;
    o.asynchronous = false;
    o.merge_revisit_keyframes = x.revisit_keyframes;
    o.merge_hold_keyframes = 10;
    BackEnd be(o);
    for (const auto& k : s.inputs) be.AddKeyframe(k);
    be.Finish();
    const BackEndStats st = be.stats();
    EXPECT_EQ(st.submaps_merged, x.merges) << x.off_plane << " " << x.revisit_keyframes;
    EXPECT_EQ(be.submaps().size(), x.merges == 1 ? 1u : 2u);
    double merged_at = -1.0;
    for (const auto& e : be.TakeEvents()) {
      if (e.type == "submaps_merged") merged_at = e.t;
    }
    EXPECT_EQ(merged_at, x.merged_at) << x.off_plane << " " << x.revisit_keyframes;
    if (x.off_plane) {
      EXPECT_EQ(st.merges_waiting_off_plane, 0);
      EXPECT_LT(AlignedRmseOf(be.keyframes(), s.truth), 0.1);
    } else {
      EXPECT_GT(st.merges_waiting_off_plane, 10);  // every loop from the third source on waited
    }
  }
}

// The live pose is the newest keyframe's pose (the front-end's relative pose placed on it): it must
// follow the odometry through every optimisation, and through a merge up to the announced frame
// change S_into_from.
TEST(BackEnd, TheNewestKeyframeNeverJumps) {
  const Scenario s = MakeScenario(45, 0.004, 0, 1);
  BackEndOptions o;
  o.asynchronous = false;
  o.merge_min_off_plane_points = 0;  // the scenario's loops match one point each
  BackEnd be(o);
  Sim3 S_M_prev;
  int merges = 0;
  for (size_t k = 0; k < s.inputs.size(); ++k) {
    const BackEndKeyframe& in = s.inputs[k];
    be.AddKeyframe(in);
    const Sim3 S_M_K = be.keyframes().at(in.id).S_M_K;
    if (in.previous >= 0) {
      // Predicted from the previous newest keyframe as it was, and the odometry.
      Sim3 predicted = S_M_prev * Sim3(in.T_Cprev_W * in.T_C_W.Inverse());
      for (const auto& e : be.TakeEvents()) {
        if (e.type != "submaps_merged") continue;
        const auto& v = e.fields["S_into_from"];
        const Sim3 S_into_from(
            Eigen::Quaterniond(v[6].get<double>(), v[3].get<double>(), v[4].get<double>(), v[5].get<double>()),
            Eigen::Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>()),
            e.fields["scale"].get<double>());
        predicted = S_into_from * predicted;
        ++merges;
      }
      EXPECT_LT((S_M_K.translation() - predicted.translation()).norm(), 1e-6) << "keyframe " << in.id;
      EXPECT_LT(Eigen::AngleAxisd(S_M_K.rotation().inverse() * predicted.rotation()).angle(), 1e-6)
          << "keyframe " << in.id;
    } else {
      be.TakeEvents();
    }
    S_M_prev = S_M_K;
  }
  EXPECT_EQ(merges, 1);
}

// Wrong loops that agree with each other (a periodic floor): keyframes first..last each take the
// place 4 keyframes further along the first lap for the one they see.
void AddAliasedLoops(int first, int last, Scenario* s) {
  for (int k = first; k <= last; ++k) {
    Constraint wrong = TrueLoop(k, k - 40 + 4, s->truth[k], s->truth[k - 40]);
    wrong.inlier_points = {{1000 + k, 1000 + k - 40 + 4}};
    s->inputs[k].constraints.push_back(wrong);
  }
}

struct MergeOutcome {
  double merged_at = -1.0;               // the keyframe (its t) at which the submaps merged
  double frame_change_error_deg = -1.0;  // the merge's S_into_from against the truth's
  double rmse = 0.0;
  size_t submaps = 0;
  int blind_jump_rejections = 0;
};

MergeOutcome RunMerge(const Scenario& s, const BackEndOptions& options) {
  BackEndOptions o = options;
  o.asynchronous = false;
  BackEnd be(o);
  for (const auto& k : s.inputs) be.AddKeyframe(k);
  be.Finish();
  // The submaps' frames are their first keyframes' (0 and 30).
  const SE3 T_0_30 = s.truth[0].Inverse() * s.truth[30];
  MergeOutcome r;
  for (const auto& e : be.TakeEvents()) {
    if (e.type != "submaps_merged") continue;
    r.merged_at = e.t;
    const auto& v = e.fields["S_into_from"];
    const Eigen::Quaterniond q(v[6].get<double>(), v[3].get<double>(), v[4].get<double>(), v[5].get<double>());
    r.frame_change_error_deg = Eigen::AngleAxisd(T_0_30.rotation().inverse() * q).angle() * 180.0 / M_PI;
  }
  r.submaps = be.submaps().size();
  r.rmse = AlignedRmseOf(be.keyframes(), s.truth);
  r.blind_jump_rejections = be.stats().merges_rejected_blind_jump;
  return r;
}

// Aliased loops from keyframes 45-48, then the right loops from 49 on. Merged as soon as ready,
// the wrong alignment wins; held 10 keyframes, the right one overtakes it (5 sources against 4 at
// keyframe 53), holds in turn, and merges at 63 when the wrong one has fewer than half its support.
TEST(BackEnd, AMergeWaitsUntilItsAlignmentLeads) {
  Scenario s = MakeScenario(49, 0.004, 0, 1);
  AddAliasedLoops(45, 48, &s);
  AddLoopPoints(true, &s);  // both runs' loops have points off the plane: ready at the third source
  BackEndOptions o;
  o.merge_hold_keyframes = 0;
  const MergeOutcome at_once = RunMerge(s, o);
  o.merge_hold_keyframes = 10;
  const MergeOutcome held = RunMerge(s, o);
  EXPECT_EQ(at_once.submaps, 1u);
  EXPECT_EQ(at_once.merged_at, 47.0);
  EXPECT_GT(at_once.frame_change_error_deg, 25.0);  // 4 keyframes of 40 along the lap: 36 degrees
  EXPECT_EQ(held.submaps, 1u);
  EXPECT_EQ(held.merged_at, 63.0);
  EXPECT_LT(held.frame_change_error_deg, 10.0);  // the odometry's drift
  EXPECT_LT(held.rmse, 0.1);
}

// Aliased loops from keyframes 45-47 and then none until the right ones from 60 on (the robot
// drove away from the aliased place): with nothing to contradict it, the held wrong merge goes
// ahead at the end of its hold, unless the hold asks for 2 more supporting keyframes; then the
// right group overtakes it and merges.
TEST(BackEnd, AHeldMergeThatNothingConfirmsWaits) {
  Scenario s = MakeScenario(60, 0.004, 0, 1);
  AddAliasedLoops(45, 47, &s);
  AddLoopPoints(true, &s);
  BackEndOptions o;
  o.merge_hold_keyframes = 10;
  o.merge_hold_confirmations = 0;
  const MergeOutcome plain = RunMerge(s, o);
  o.merge_hold_confirmations = 2;
  const MergeOutcome confirmed = RunMerge(s, o);
  EXPECT_EQ(plain.merged_at, 57.0);
  EXPECT_GT(plain.frame_change_error_deg, 25.0);  // the wrong alignment
  EXPECT_GT(confirmed.merged_at, 60.0);           // after the right loops began
  EXPECT_GE(confirmed.frame_change_error_deg, 0.0);
  EXPECT_LT(confirmed.frame_change_error_deg, 10.0);
}

// Twin places: aliased loops from keyframes 45-52 that agree and pass every test, then none until
// the right ones from 60 on. The second segment began at keyframe 30 after a loss. Where frames
// were seen in the loss (it may be a kidnap) the wrong alignment merges; after a blind loss (a
// blackout) it would put keyframe 30 2.3 m from keyframe 29, a second before it, where the robot
// drives at most 0.47 m/s: each of its loops is rejected, and the right one merges.
TEST(BackEnd, AMergeThatJumpsAcrossABlindLossIsRejected) {
  Scenario s = MakeScenario(60, 0.004, 0, 1);
  AddAliasedLoops(45, 52, &s);
  AddLoopPoints(true, &s);
  BackEndOptions o;
  o.blind_gap_slack_depths = 0.2;  // 0.6 m at the scenario's 3-m depth: a bound of 1.3 m
  const MergeOutcome seen = RunMerge(s, o);
  EXPECT_EQ(seen.merged_at, 57.0);
  EXPECT_GT(seen.frame_change_error_deg, 25.0);
  EXPECT_EQ(seen.blind_jump_rejections, 0);
  for (size_t k = 30; k < s.inputs.size(); ++k) s.inputs[k].blind_after_segment = 0;
  const MergeOutcome blind = RunMerge(s, o);
  EXPECT_EQ(blind.blind_jump_rejections, 8 * 1);  // one aliased loop from each of 45..52
  EXPECT_EQ(blind.submaps, 1u);
  EXPECT_GT(blind.merged_at, 60.0);
  EXPECT_GE(blind.frame_change_error_deg, 0.0);
  EXPECT_LT(blind.frame_change_error_deg, 10.0);
  EXPECT_LT(blind.rmse, 0.1);
  o.blind_gap_speed_factor = 0.0;  // no test
  EXPECT_EQ(RunMerge(s, o).merged_at, 57.0);
}

// The same twin places, after a blind loss; before it, segment 0 was carried 11 keyframes ahead
// at keyframe 2 and back at 6 (kidnaps, each found again in the lost map: the front-end's
// tracking runs 1 and 2). Its keyframes' motion across them (4.6 m in a second) is no speed of
// the robot's: the aliased loops are still rejected and the right ones merge. Taken for speed
// (the runs unmarked), it would bound the blind gap at 7 m and let the aliased loops merge.
TEST(BackEnd, AKidnapFoundAgainInTheLostMapIsNotTheRobotsSpeed) {
  Scenario s = MakeScenario(60, 0.004, 0, 1, {0, 30}, [](int k) { return k >= 2 && k < 6 ? k + 11 : k; });
  AddAliasedLoops(45, 52, &s);
  AddLoopPoints(true, &s);
  for (size_t k = 30; k < s.inputs.size(); ++k) s.inputs[k].blind_after_segment = 0;
  BackEndOptions o;
  o.blind_gap_slack_depths = 0.2;
  for (BackEndKeyframe& k : s.inputs) k.tracking_run = k.id < 2 ? 0 : k.id < 6 ? 1 : 2;
  const MergeOutcome runs = RunMerge(s, o);
  EXPECT_EQ(runs.blind_jump_rejections, 8);
  EXPECT_GT(runs.merged_at, 60.0);
  EXPECT_GE(runs.frame_change_error_deg, 0.0);
  EXPECT_LT(runs.frame_change_error_deg, 10.0);
  for (BackEndKeyframe& k : s.inputs) k.tracking_run = 0;
  const MergeOutcome one_run = RunMerge(s, o);
  EXPECT_EQ(one_run.blind_jump_rejections, 0);
  EXPECT_GT(one_run.merged_at, 0.0);
  EXPECT_LT(one_run.merged_at, 60.0);  // before the right loops
  EXPECT_GT(one_run.frame_change_error_deg, 25.0);
}

// A submap that no live loop reached (the run's loops come too late: loops_from beyond the run)
// is merged by loops found for its keyframes after the run (leftover_merges.h): its keyframes
// 5.. see the second lap's keyframes 40 further on. The live rules hold there: from 3 source
// keyframes the alignment is ready, but with nothing after it the hold's 2 confirmations are
// missing and it stays apart; from 5 it merges, in one frame, at the time given.
// The scenario with no live loop (loops_from beyond the run), its loop points on or off the
// plane, run to its end in two submaps.
std::unique_ptr<BackEnd> RunApart(bool off_the_plane, Scenario* s) {
  *s = MakeScenario(/*loops_from=*/1000, 0.004, 0, 1);
  AddLoopPoints(off_the_plane, s);
  BackEndOptions o;
  o.asynchronous = false;
  auto be = std::make_unique<BackEnd>(o);
  for (const auto& k : s->inputs) be->AddKeyframe(k);
  be->Finish();
  return be;
}

// A true loop found after the run, matching the 8 points AddLoopPoints gave both keyframes.
Constraint LateLoop(const Scenario& s, int from, int to) {
  Constraint c = TrueLoop(from, to, s.truth[from], s.truth[to]);
  for (int j = 0; j < 8; ++j) c.inlier_points.emplace_back(100000 + 100 * from + j, 100000 + 100 * to + j);
  return c;
}

TEST(BackEnd, LoopsFoundAfterTheRunMergeASubmapLeftApartUnderTheLiveRules) {
  for (const int sources : {3, 5}) {
    Scenario s;
    const std::unique_ptr<BackEnd> apart = RunApart(true, &s);
    BackEnd& be = *apart;
    ASSERT_EQ(be.submaps().size(), 2u);
    std::vector<std::pair<int, std::vector<Constraint>>> late;
    for (int k = 5; k < 5 + sources; ++k) {
      Constraint c = LateLoop(s, k, k + 40);
      c.inlier_points.insert(c.inlier_points.begin(), {1000 + k, 1000 + k + 40});  // as live loops have it
      late.push_back({k, {c}});
    }
    be.AddLateLoops(late, 80.0);
    const BackEndStats st = be.stats();

    EXPECT_EQ(st.merge_candidates, sources);
    if (sources == 3) {
      EXPECT_EQ(st.submaps_merged, 0);
      EXPECT_EQ(st.merges_held_unconfirmed, 0);  // counted only for keyframes that brought candidates
      EXPECT_EQ(be.submaps().size(), 2u);
      continue;
    }
    EXPECT_EQ(st.submaps_merged, 1);
    ASSERT_EQ(be.submaps().size(), 1u);
    // One frame; the odometry's drift away from keyframes 5..9 stays (no loops there): 0.14 m.
    EXPECT_LT(AlignedRmseOf(be.keyframes(), s.truth), 0.2);
    double merged_at = -1.0;
    for (const auto& e : be.TakeEvents()) {
      if (e.type == "submaps_merged") merged_at = e.t;
    }
    EXPECT_EQ(merged_at, 80.0);
  }
}

// Loops found after the run from both sides of the pair: 3 from the second submap's keyframes
// 45-47 to the first's 5-7 make the alignment ready and begin its hold; 2 more from the first
// submap's keyframes 8-9 (to 48-49) confirm it. Their ids are older than the hold's keyframe, and
// counted by id they confirmed nothing: a two_rooms walk's submaps, rightly aligned, stayed apart
// (docs/BENCHMARKS.md, back-end, session 34).
TEST(BackEnd, LateLoopsFromTheOlderSubmapConfirmAHeldMerge) {
  Scenario s;
  const std::unique_ptr<BackEnd> apart = RunApart(true, &s);
  BackEnd& be = *apart;
  ASSERT_EQ(be.submaps().size(), 2u);
  std::vector<std::pair<int, std::vector<Constraint>>> late;
  const auto add = [&](int from, int to) {
    Constraint c = LateLoop(s, from, to);
    c.inlier_points.insert(c.inlier_points.begin(), {1000 + from, 1000 + to});
    late.push_back({from, {c}});
  };
  for (int k = 5; k < 8; ++k) add(k + 40, k);
  for (int k = 8; k < 10; ++k) add(k, k + 40);
  be.AddLateLoops(late, 80.0);
  EXPECT_EQ(be.stats().merge_candidates, 5);
  EXPECT_EQ(be.stats().submaps_merged, 1);
  ASSERT_EQ(be.submaps().size(), 1u);
  EXPECT_LT(AlignedRmseOf(be.keyframes(), s.truth), 0.2);
}

// Three submaps, none merged live (no live loops): segments from keyframes 0, 30 and 55. Loops
// found after the run for the third submap's keyframes: wrong ones from 60-64, each saying the
// camera stood at keyframe k - 55 of the first submap (they agree with each other: 5 sources),
// then right ones from 70-76 to the second submap's keyframes 40 back (7 sources). Both pairs
// are held at the end. Decided in pair order, the first submap's would merge first and leave the
// right one stale; decided best-supported first, the third submap joins the second.
TEST(BackEnd, AtTheEndASubmapHeldAgainstTwoMergesWhereTheMostKeyframesAgree) {
  Scenario s = MakeScenario(/*loops_from=*/1000, 0.004, 0, 1, {0, 30, 55});
  AddLoopPoints(true, &s);
  BackEndOptions o;
  o.asynchronous = false;
  o.merge_min_off_plane_points = 0;  // both groups would pass it alike
  BackEnd be(o);
  for (const auto& k : s.inputs) be.AddKeyframe(k);
  be.Finish();
  ASSERT_EQ(be.submaps().size(), 3u);
  std::vector<std::pair<int, std::vector<Constraint>>> late;
  for (int k = 60; k <= 64; ++k) {
    Constraint wrong = TrueLoop(k, k - 55, s.truth[k - 55], s.truth[k - 55]);
    for (int j = 0; j < 8; ++j) wrong.inlier_points.emplace_back(100000 + 100 * k + j, 100000 + 100 * (k - 55) + j);
    late.push_back({k, {wrong}});
  }
  for (int k = 70; k <= 76; ++k) late.push_back({k, {LateLoop(s, k, k - 40)}});
  be.AddLateLoops(late, 80.0);
  EXPECT_EQ(be.stats().submaps_merged, 1);
  const auto kfs = be.keyframes();
  EXPECT_EQ(kfs.at(70).submap, kfs.at(35).submap);
  EXPECT_NE(kfs.at(70).submap, kfs.at(5).submap);
}

// Loops found at a run's end whose points all lie on the floor's plane (a periodic floor fits a
// shifted pose as well): such a merge needs sources from two visits of one submap. Loops from
// keyframes 45-47 of the second submap and, searched later, from 5-8 of the first are ids 40
// apart, but of two submaps: no merge. From 45-47 and 65-67 of the second submap (two passes, 20
// keyframes apart): merged.
TEST(BackEnd, LateLoopsOnThePlaneMergeOnlyOnTwoVisitsOfOneSubmap) {
  const auto late_loops = [](const Scenario& s, const std::vector<int>& from) {
    std::vector<std::pair<int, std::vector<Constraint>>> late;
    for (int k : from) late.push_back({k, {LateLoop(s, k, k >= 30 ? k - 40 : k + 40)}});  // the other lap
    return late;
  };
  const auto merges = [&](const std::vector<std::vector<int>>& batches) {
    Scenario s;
    const std::unique_ptr<BackEnd> be = RunApart(false, &s);
    for (const auto& from : batches) be->AddLateLoops(late_loops(s, from), 80.0);
    return be->stats().submaps_merged;
  };
  EXPECT_EQ(merges({{45, 46, 47}, {5, 6, 7, 8}}), 0);
  EXPECT_EQ(merges({{45, 46, 47, 65, 66, 67}}), 1);
}

// Right loops between metric keyframes whose measured scale ratios are off (every other one by
// a factor 1.6, as the matched points' depths give): taken as measured, the switches turn such
// loops off; with the ratio 1 that two metric maps imply, none.
TEST(BackEnd, LoopsBetweenMetricKeyframesKeepTheirSwitchesOnWhateverRatioTheyMeasured) {
  Scenario s = MakeScenario(45, 0.004, 0, 1);
  bool odd = false;
  for (BackEndKeyframe& b : s.inputs) {
    for (Constraint& c : b.constraints) {
      if (c.kind == ConstraintKind::kLoop && (odd = !odd)) c.scale = 1.6;
    }
  }
  auto run = [&](bool unit_scale) {
    BackEndOptions o;
    o.asynchronous = false;
    o.merge_min_off_plane_points = 0;  // the scenario's loops match one point each
    o.metric_loops_unit_scale = unit_scale;
    BackEndStats st;
    const double rmse = AlignedRmseOf(RunAll(s, o, &st), s.truth);
    EXPECT_EQ(st.submaps_merged, 1) << unit_scale;
    return std::make_pair(st.loops_switched_off, rmse);
  };
  const auto [off_unit, rmse_unit] = run(true);
  const auto [off_measured, rmse_measured] = run(false);
  EXPECT_EQ(off_unit, 0);
  EXPECT_GT(off_measured, 5);
  EXPECT_LT(rmse_unit, 0.1);
  EXPECT_LT(rmse_unit, rmse_measured);
}

TEST(BackEnd, SwitchesTurnOffPlantedFalseLoopsAndTheMapSurvives) {
  BackEndOptions o;
  o.asynchronous = false;
  o.merge_min_off_plane_points = 0;  // the scenario's loops match one point each
  o.merge_hold_keyframes = 0;        // the false loops come after the merge, into its graph
  BackEndStats clean_stats, with_false;
  const Scenario clean = MakeScenario(45, 0.004, 0, 3);
  const double clean_rmse = AlignedRmseOf(RunAll(clean, o, &clean_stats), clean.truth);
  // 20 % of the loops wrong.
  const int true_loops = clean_stats.loops_received;
  const Scenario dirty = MakeScenario(45, 0.004, true_loops / 4, 3);
  const double dirty_rmse = AlignedRmseOf(RunAll(dirty, o, &with_false), dirty.truth);
  EXPECT_EQ(with_false.submaps_merged, 1)
      << with_false.merge_candidates << " candidates, " << with_false.loops_in_graph << " loops in graph, "
      << with_false.loops_switched_off << " off, true " << true_loops;
  EXPECT_GE(with_false.loops_switched_off, true_loops / 4 - 1)
      << with_false.loops_in_graph << " in graph, true " << true_loops;
  EXPECT_LT(dirty_rmse, 1.1 * clean_rmse + 0.01) << clean_rmse;
  BackEndOptions plain = o;
  plain.graph.loops = LoopRobustness::kNone;
  const double unprotected = AlignedRmseOf(RunAll(dirty, plain), dirty.truth);
  EXPECT_GT(unprotected, 3.0 * dirty_rmse);
}

// A rendered corridor for the local-map check: a floor whose texture repeats every 1.5 m along x
// (its points' descriptors repeat with it) and a wall 2 m ahead with unique texture. The camera
// (0.35 m high, pitched 17° down, 640 × 480, 60° vertical view) looks at the wall from y = 0.
struct Corridor {
  static constexpr double kPeriod = 1.5;
  PinholeCamera camera = PinholeCamera::FromFovY(640, 480, 60.0 * M_PI / 180.0);
  std::vector<Eigen::Vector3d> p_W;
  std::vector<std::array<uint8_t, 32>> descriptor;
  std::vector<bool> on_floor;
  Corridor() {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::uniform_int_distribution<int> byte(0, 255);
    auto random_descriptor = [&] {
      std::array<uint8_t, 32> d;
      for (auto& b : d) b = static_cast<uint8_t>(byte(rng));
      return d;
    };
    for (int i = 0; i < 250; ++i) {  // one period of the floor's texture, repeated
      const double x = kPeriod * u(rng), y = 0.3 + 1.6 * u(rng);
      const auto d = random_descriptor();
      for (int n = -1; n <= 3; ++n) {
        p_W.emplace_back(x + n * kPeriod, y, 0.0);
        descriptor.push_back(d);
        on_floor.push_back(true);
      }
    }
    for (int i = 0; i < 600; ++i) {
      p_W.emplace_back(-1.5 + 7.0 * u(rng), 2.0, 0.05 + 0.9 * u(rng));
      descriptor.push_back(random_descriptor());
      on_floor.push_back(false);
    }
  }
  // The camera at x along the corridor, T_W_C.
  static SE3 CameraAt(double x) {
    const double pitch = 17.0 * M_PI / 180.0;
    Eigen::Matrix3d R;
    const Eigen::Vector3d right(1, 0, 0), forward(0, std::cos(pitch), -std::sin(pitch));
    R << right, forward.cross(right), forward;  // columns: x right, y down, z forward
    return SE3(Eigen::Quaterniond(R), Eigen::Vector3d(x, 0.0, 0.35));
  }
  // A keyframe at T_W_C of `segment` (whose map frame is T_W_S; its point ids are its own): every
  // visible point a feature (0.5-px noise, 4 descriptor bits flipped) carrying a map point.
  BackEndKeyframe View(int id, int segment, const SE3& T_W_C, const SE3& T_W_S, uint64_t seed) const {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> px(0.0, 0.5);
    std::uniform_int_distribution<int> bit(0, 255);
    BackEndKeyframe k;
    k.id = id;
    k.segment = segment;
    k.t = id;
    k.metric = true;
    k.T_C_W = T_W_C.Inverse() * T_W_S;
    std::vector<double> depths;
    for (size_t i = 0; i < p_W.size(); ++i) {
      const Eigen::Vector3d p_C = T_W_C.Inverse() * p_W[i];
      const auto uv = camera.Project(p_C);
      if (p_C.z() < 0.2 || !uv || !camera.InImage(*uv)) continue;
      k.keypoints.emplace_back(static_cast<float>(uv->x() + px(rng)), static_cast<float>(uv->y() + px(rng)), 8.0f);
      std::array<uint8_t, 32> d = descriptor[i];
      for (int f = 0; f < 4; ++f) {
        const int b = bit(rng);
        d[b / 8] ^= static_cast<uint8_t>(1 << (b % 8));
      }
      k.descriptors.push_back(cv::Mat(1, 32, CV_8U, d.data()).clone());
      const int point = PointId(segment, i);
      k.point_of_feature.push_back(point);
      k.points.emplace_back(point, p_C);
      depths.push_back(p_C.z());
    }
    std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
    k.median_depth = depths[depths.size() / 2];
    return k;
  }
  static int PointId(int segment, size_t i) { return 100000 * (segment + 1) + static_cast<int>(i); }
};

// Two passes along the corridor (30 keyframes each, 0.1 m apart; the second a new segment, after
// a loss) and loops from the second pass's keyframes 45-59 to the first's that the front-end would
// have found on the floor alone: right (the keyframe 30 before, the same place) or aliased (the
// keyframe 45 before, one floor period back, with the pose the periodic floor fits). Returns
// whether the submaps merged, and the merged second pass's worst position error.
std::pair<bool, double> MergeInTheCorridor(bool aliased, bool with_camera) {
  const Corridor world;
  const SE3 T_W_S1(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(1, 2, 0));
  std::vector<SE3> T_W_C;
  BackEndOptions o;
  o.asynchronous = false;
  BackEnd be(o, with_camera ? std::optional<PinholeCamera>(world.camera) : std::nullopt);
  std::vector<BackEndKeyframe> kfs;
  for (int id = 0; id < 60; ++id) {
    const int segment = id < 30 ? 0 : 1;
    T_W_C.push_back(Corridor::CameraAt(0.1 * (id % 30) + (segment ? 0.02 : 0.0)));
    const SE3 T_W_S = segment ? T_W_S1 : SE3();
    BackEndKeyframe k = world.View(id, segment, T_W_C.back(), T_W_S, id);
    if (id % 30 != 0) {
      k.previous = id - 1;
      k.T_Cprev_W = kfs.back().T_C_W;
      k.constraints.push_back(SequentialConstraint(id));
    }
    if (id >= 45) {
      const int to = aliased ? id - 45 : id - 30;
      // Where the loop claims the camera is: aliased, one period back along the floor.
      const SE3 T_W_claimed =
          aliased ? SE3(T_W_C[id].rotation(), T_W_C[id].translation() - Eigen::Vector3d(Corridor::kPeriod, 0, 0))
                  : T_W_C[id];
      Constraint loop = TrueLoop(id, to, T_W_claimed, T_W_C[to]);
      for (size_t i = 0; i < world.p_W.size(); i += 25) {  // floor points, as the loop matched them
        if (world.on_floor[i]) loop.inlier_points.emplace_back(Corridor::PointId(1, i), Corridor::PointId(0, i));
      }
      k.constraints.push_back(loop);
    }
    kfs.push_back(k);
    be.AddKeyframe(k);
  }
  be.Finish();
  const auto states = be.keyframes();
  const bool merged = be.submaps().size() == 1;
  double worst = 0.0;
  for (int id = 30; merged && id < 60; ++id) {
    worst = std::max(worst, (states.at(id).S_M_K.translation() - T_W_C[id].translation()).norm());
  }
  return {merged, worst};
}

// The floor-only loops alone (no camera) wait for a second visit that never comes. Verified again
// against the older keyframe's local map, the right loops gain the wall's points and merge the
// submaps where they belong; the aliased ones (their floor matches again, the wall does not) still
// wait.
TEST(BackEnd, AMergeCandidateIsVerifiedAgainstTheOlderKeyframesLocalMap) {
  EXPECT_FALSE(MergeInTheCorridor(/*aliased=*/false, /*with_camera=*/false).first);
  const auto [merged, worst] = MergeInTheCorridor(false, true);
  EXPECT_TRUE(merged);
  EXPECT_LT(worst, 0.05);
  EXPECT_FALSE(MergeInTheCorridor(true, true).first);
}

TEST(BackEnd, IsDeterministicOnItsOwnThread) {
  Scenario s = MakeScenario(45, 0.004, 2, 5);
  AddLoopPoints(true, &s);
  BackEndOptions o;  // asynchronous
  const auto a = RunAll(s, o), b = RunAll(s, o);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [id, k] : a) {
    EXPECT_EQ(k.submap, b.at(id).submap);
    EXPECT_EQ((k.S_M_K.translation() - b.at(id).S_M_K.translation()).norm(), 0.0);
  }
}

TEST(BackEnd, CalibratedInformationKeepsTheShapeAndSetsTheSigmas) {
  Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Identity();
  info.diagonal() << 4e6, 4e6, 4e6, 1e5, 1e5, 4e5;  // rotation, translation
  const Matrix7d out = CalibratedInformation(&info, 0.1, 0.01, 0.02);
  const Matrix7d cov = out.inverse();
  const double var_t = cov.block<3, 3>(0, 0).trace() / 3.0, var_r = cov.block<3, 3>(3, 3).trace() / 3.0;
  EXPECT_NEAR(var_t, 0.01, 1e-9);   // translation variance 0.1²
  EXPECT_NEAR(var_r, 1e-4, 1e-12);  // rotation 0.01²
  EXPECT_NEAR(cov(6, 6), 4e-4, 1e-12);
  EXPECT_NEAR(out(0, 0) / out(2, 2), 0.25, 1e-9);  // the z translation stays the better known one
  const Matrix7d diag = CalibratedInformation(nullptr, 0.1, 0.01, 0.02);
  EXPECT_NEAR(diag(0, 0), 100.0, 1e-9);
}

}  // namespace
}  // namespace tenax
