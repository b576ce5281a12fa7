#pragma once
// The VLM back-end (paper Sec. 4.2): submaps of Sim(3) pose graphs that keep mapping through
// tracking failures and merge when a place is recognised.
//
//   BackEnd be(BackEndOptions{});
//   be.AddKeyframe(keyframe_input);   // from the front-end, once the keyframe's job is applied
//   ...
//   be.Finish();                      // waits for the queue; the final graph
//   Sim3 S_M_K = be.keyframes().at(id).S_M_K;   // keyframe in its (merged) submap's frame
//
// Each front-end segment (a new map after a tracking loss) starts a new submap at its first
// keyframe: mapping goes on at once in the new submap's frame M (and the submap before it, when it
// was lost with fewer than min_submap_keyframes keyframes and merged with none, is discarded).
// Vertices are the keyframes' poses S_K_M; sequential edges are the front-end's relative poses
// between consecutive keyframes (as refined by its local bundle adjustment), with the sequential
// constraint's information rescaled to drift-sized sigmas; loop edges are the verified loop
// constraints, switchable (or Cauchy), with their scale ratio. A loop within a submap re-optimises
// that submap. Loops between two submaps are merge candidates: each gives an alignment S_A_B (A the
// older submap); when `merge_confirmations` of them from different keyframes agree (and pass the
// off-plane test), the merge is held `merge_hold_keyframes` more while candidates keep coming, and
// the group of agreeing alignments that then leads clearly merges: B's keyframes are re-expressed
// in A's frame (the "submaps_merged" event carries that frame change), the group's loops become
// edges and the merged graph is optimised (scale included: the vertices are Sim(3)). The map points
// the keyframes saw are kept, each anchored at its first keyframe, and the loops' inlier pairs fuse
// the points two submaps share. The newest keyframe is the gauge of every optimisation, so the live
// pose (the front-end's pose relative to it) does not jump when the map behind it is corrected or
// merged.
//
// The work runs on the back-end's own thread (AddKeyframe only queues); the result depends only
// on the order of the inputs, so a run is deterministic whatever the timing.

#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "tenax/camera/pinhole_camera.h"
#include "tenax/geometry/se3.h"
#include "tenax/vlm/constraint_builder.h"
#include "tenax/vlm/pose_graph.h"
#include "tenax/vlm/visual_map.h"

namespace tenax {

struct BackEndOptions {
  PoseGraphOptions graph;  // graph.loops: switchable (default), Cauchy or none
  // Agreeing inter-submap loops, from different keyframes, before two submaps merge (repeated
  // structure gives runs of wrong loops that agree with each other: two are not enough).
  int merge_confirmations = 3;
  double merge_rotation_deg = 5.0;  // two alignments agree within this rotation ...
  double merge_translation = 0.1;   // ... and this translation, as a fraction of the older submap's
                                    //     extent ...
  double merge_log_scale = 0.4;     // ... and this log-scale: a young submap's scale is uncertain,
                                    //     the merged Sim(3) graph settles it
  // Between two metric submaps the alignment's own scale must be within this log-scale of 1
  // (0.3: ±35 %); a merge that rescaled one metric map by 2.9 was seen to put a whole
  // exploration's map 9 times too large.
  double merge_metric_log_scale = 0.3;
  // ... and one of the agreeing loops must have this many matched points off the plane that holds
  // most of its points (within merge_plane_band × their median depth). A periodic floor fits a
  // pose shifted by its period or turned by its symmetry as well as the true one, and several
  // keyframes of one place then make agreeing wrong loops: session 19's night
  // fault run merged a submap 2.9 m off on such loops, none with more than 2 points off the floor
  // (the right merges' best loops: 6–12). Without such a loop, agreeing loops from two visits do:
  // sources at least merge_revisit_keyframes keyframes apart (a floor without a period — a carpet
  // — gives right loops that rest on it alone). Until then the merge waits. 0: no test.
  int merge_min_off_plane_points = 4;
  double merge_plane_band = 0.03;
  int merge_revisit_keyframes = 20;
  // The off-plane test counts, besides the loop's own matches, those of the older keyframe's local
  // map: the points its submap's keyframes within merge_local_map_keyframes ids of it see,
  // projected into the new keyframe with the loop's pose and verified as a loop is (projection
  // matching, PnP RANSAC, refinement: BuildConstraintFromSeed). One keyframe's ~60 points that
  // match are mostly floor (a camera pitched at the floor sees the walls at the top of the image,
  // where other keyframes of the place saw them better); its neighbours' wall points land where
  // the walls are only if the pose is right, and a floor period's shift puts them elsewhere
  // (ORB-SLAM's loop closing searches its candidate's covisible keyframes' points the same way).
  // Needs the camera (BackEnd's constructor); 0 or no camera: the loop's own points only.
  int merge_local_map_keyframes = 10;
  ConstraintOptions local_map_matching;  // the local map's matching and verification
  // A merge that is ready waits merge_hold_keyframes keyframes more while loop candidates keep
  // coming, and happens only if its alignment then still leads: candidates are grouped by
  // agreement (single linkage), and the group the most keyframes support must have no rival group
  // with merge_rival_ratio × as many. A periodic floor gives a run of agreeing wrong loops from a
  // few keyframes; the right ones follow as the robot drives on (the default world's exploration,
  // seed 0: 4 keyframes' loops 2.9 m off, then one right loop per keyframe from the next one on).
  // 0: merge as soon as ready.
  int merge_hold_keyframes = 10;
  double merge_rival_ratio = 0.5;
  // ... and the leading group must have gained this many supporting keyframes since its hold
  // began (0: no such test). A wrong alignment from a few keyframes of a periodic floor is not
  // recognised again once the robot drives on; a right one usually is: in a night fault run
  // (seed 12) 3 keyframes' loops 2.9 m off and then none; over six fault runs this refused that
  // merge and delayed one right merge past the run's end (docs/BENCHMARKS.md, session 21).
  int merge_hold_confirmations = 2;
  // Edge uncertainties. The front-end's information (JᵀJ of 1-px residuals of independent points)
  // is the precision of one PnP fit, far tighter than the odometry's real error, which is drift
  // (systematic, growing with the motion). Each edge keeps the front-end matrix's shape (its
  // directions and correlations) and is rescaled block by block so that its mean standard
  // deviations are these: translation in the map's units, rotation in degrees, log-scale.
  // Drift is systematic: over n edges it grows like n, a per-edge sigma like √n; the sigmas are
  // set so that a chain of a few hundred keyframes covers a few per cent of drift at one sigma.
  double sequential_translation = 0.3;         // × the edge's length
  double sequential_rotation = 0.3;            // × the edge's rotation angle ...
  double sequential_rotation_floor_deg = 0.5;  // ... plus this
  double sequential_log_scale = 0.01;
  // A loop's switch stays on when its whitened squared error (7 terms) is below about 1 (the
  // switch prior's weight), so a correct loop's sigmas are wide: a PnP pose from 30+ matches at
  // depth d is good to a few per cent of d and about a degree; a wrong loop is off by metres or
  // tens of degrees.
  double loop_translation = 0.15;  // × the keyframe's median scene depth
  double loop_rotation_deg = 3.0;
  double loop_log_scale = 0.1;    // when the constraint measured the scale ratio (from the
                                  // depths of triangulated points: good to ~10 %)
  double metric_log_scale = 0.1;  // no ratio measured, both maps metric: ratio 1 with this
                                  // (neither: unknown, log-scale sigma 1)
  // Both ends metric (the floor scales each keyframe): the loop's scale ratio is 1 with
  // metric_log_scale, whatever the constraint measured. The measured ratio (median of the matched
  // points' depth ratios) of right loops was 0.5-2 often enough to switch them off: in the
  // default world's exploration the right loops the switches turned off had a median |log ratio|
  // of 0.19, those they kept 0.05. false: the measured ratio, as between non-metric maps.
  bool metric_loops_unit_scale = true;
  bool front_end_shape = true;    // false: diagonal information with the sigmas above
  // A loop within a submap re-optimises it at once only when this many keyframes have come since
  // its last optimisation; otherwise the optimisation waits for the next loop that far on (or for
  // Finish). Exploring robots close loops at almost every keyframe; optimising the whole submap
  // each time costs O(keyframes²) over a run. 1: every loop at once.
  int loop_optimise_every = 10;
  // A submap whose tracking was lost before it held this many keyframes, and that merged with no
  // other, is discarded when the next submap begins (ORB-SLAM3's atlas resets a map lost with
  // fewer than 10 keyframes the same way): a map begun in a fast spin or at the edge of the dark
  // and lost within a second holds a few keyframes' worth of poor poses in a frame of its own; it
  // is seldom seen again from near enough to merge (the fault runs' 3–7-keyframe submaps never
  // were), and a relocalisation into it gives a pose no other submap can use. Its frames count as
  // not localised. 0: every submap is kept.
  int min_submap_keyframes = 10;
  // At the end of a run, every submap but the largest looks once more for a place another
  // submap saw (leftover_merges.h: the runners call MergeLeftoverSubmaps when this is set).
  bool leftover_merge_search = true;
  // Across a blind loss (BackEndKeyframe::blind_after_segment) the robot moves as it drives: a
  // merge candidate whose alignment puts the lost segment's last keyframe and the next segment's
  // first farther apart than blind_gap_speed_factor x the fastest the lost segment's submap saw
  // the robot move (over spans of a second) x the time between them, plus blind_gap_slack_depths
  // x the last keyframe's median scene depth (the loop's own error), is rejected. Twin rooms give
  // agreeing verified loops that pass every visual test: in a generated world's fault run, 12
  // loops merged the submap begun after a 1-s blackout into its twin room, 2.9 m from where the
  // robot was a second before (the truth: 0.15 m); over ordinary losses the merged trajectory's
  // jump stayed within 0.3 m of the true one. Only blind losses are bounded: a loss in frames
  // the camera saw may be a kidnap (carried elsewhere), whose right merge jumps as far as it was
  // carried. A kidnap in the dark is refused its merge. 0: no test.
  double blind_gap_speed_factor = 1.5;
  double blind_gap_slack_depths = 0.5;
  bool asynchronous = true;       // false: work inline in AddKeyframe (tests)
};

// A keyframe handed to the back-end, with the constraints its mapping job built.
struct BackEndKeyframe {
  int id = -1;
  int segment = 0;
  double t = 0.0;
  int tracking_run = 0;       // Keyframe::tracking_run: a relocalisation lies between two runs
  SE3 T_C_W;                  // the front-end's pose, in its segment's frame
  int previous = -1;          // the previous keyframe of the same segment, or -1
  SE3 T_Cprev_W;              // its pose now (after the bundle adjustment that moved both)
  double median_depth = 1.0;  // of the keyframe's map points, in the segment's units
  bool metric = false;        // the segment's map is in metres (known camera height)
  // The segment began after a blind loss of this segment (-1: not so): tracking was fine until the
  // camera saw nothing usable (a blackout, the lights out), and the first usable frame after it
  // was lost. The robot drove on meanwhile but did not jump (BackEndOptions::blind_gap_speed_factor).
  int blind_after_segment = -1;
  // The map points the keyframe observes: id and position in this camera's frame.
  std::vector<std::pair<int, Eigen::Vector3d>> points;
  std::vector<Constraint> constraints;  // sequential (to previous) and loop constraints
  // Older keyframes of its map sharing at least loop_min_shared_points map points with it (its
  // covisibility edges to the past: how much of what it sees was mapped already).
  int covisible_older = 0;
  // Its ORB features and, per feature, the map point it sees (-1: none): kept for the saved map
  // and relocalisation (ExportMap).
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  std::vector<int> point_of_feature;
};

// What the back-end did, for events.jsonl: "submap_created", "loop_accepted",
// "loop_switched_off", "submaps_merged", "merge_rejected", "submap_discarded".
struct BackEndEvent {
  double t = 0.0;
  std::string type;
  nlohmann::json fields;
};

struct BackEndStats {
  int keyframes = 0;
  int points = 0;        // map points held (each anchored at the first keyframe seeing it)
  int points_fused = 0;  // points of a newer submap found to be an older submap's points
  int submaps_created = 0, submaps_merged = 0;
  int submaps_discarded = 0, keyframes_discarded = 0;  // min_submap_keyframes
  int loops_received = 0;      // verified loop constraints handed in
  int loops_in_graph = 0;      // loop edges in the submaps' graphs
  int loops_switched_off = 0;  // of those, switched off (switch < 0.5) after the last solve
  int merge_candidates = 0, merge_disagreements = 0;
  // Confirmed alignments left waiting: no loop with points off its plane, and one visit only.
  int merges_waiting_off_plane = 0;
  // Ready merges held back at the end of their hold (counted per keyframe that brought a
  // candidate): a rival group of alignments had merge_rival_ratio × the leader's support, or the
  // leader gained fewer than merge_hold_confirmations supporting keyframes during its hold.
  int merges_held_by_rival = 0, merges_held_unconfirmed = 0;
  int merges_rejected_blind_jump = 0;  // candidates rejected by the blind-gap test
  int optimisations = 0;
  double optimise_ms_total = 0.0, optimise_ms_max = 0.0;
  int max_queue = 0;  // the most keyframes ever waiting for the back-end's thread
};

struct BackEndKeyframeState {
  int segment = 0;
  int submap = 0;  // the (merged) submap it belongs to now
  double t = 0.0;
  Sim3 S_M_K;  // the keyframe's pose in its submap's frame (camera → submap)
};

class BackEnd {
 public:
  // `camera`: the keyframes' intrinsics, for matching a merge candidate against the older
  // keyframe's local map (merge_local_map_keyframes); without it the candidates' loops alone count.
  explicit BackEnd(BackEndOptions options, std::optional<PinholeCamera> camera = std::nullopt);
  ~BackEnd();
  BackEnd(const BackEnd&) = delete;
  BackEnd& operator=(const BackEnd&) = delete;

  // Queues the keyframe (never waits for the back-end's work).
  void AddKeyframe(BackEndKeyframe keyframe);
  // Waits until every queued keyframe is processed (the graph as the last optimisation left it).
  void WaitIdle();
  // WaitIdle, then the optimisations loops left waiting (loop_optimise_every) are done: the final
  // graph. More keyframes may still be added after it.
  void Finish();
  // After Finish, the end of a run: loops found late for keyframes of submaps left unmerged
  // (leftover_merges.h), each keyframe's in turn as if it brought them then, at time t; after the
  // last, every merge hold still running is over and its rival and confirmation tests decide.
  void AddLateLoops(const std::vector<std::pair<int, std::vector<Constraint>>>& loops_by_keyframe, double t);

  // Snapshots (thread-safe; complete after Finish). keyframes() and stats() wait for a running
  // optimisation; TakeEvents() does not.
  std::map<int, BackEndKeyframeState> keyframes() const;
  BackEndStats stats() const;
  std::vector<BackEndEvent> TakeEvents();
  // The submaps that hold keyframes now.
  std::vector<int> submaps() const;
  // The map points of every submap in its frame (fused points once), with their submap.
  struct MapPointState {
    int submap = 0;
    Eigen::Vector3d p_M;
  };
  std::vector<MapPointState> points() const;
  // Every loop edge in a graph: (from, to) keyframes and whether its switch is off.
  struct LoopEdge {
    int from = -1, to = -1;
    bool switched_off = false;
  };
  std::vector<LoopEdge> loop_edges() const;
  // The whole map as plain data, for map.tnx and the relocaliser: every keyframe (pose in its
  // submap, features, surviving point per feature), point and edge. Camera and vocabulary
  // identity are left for the caller to fill.
  VisualMap ExportMap() const;

 private:
  struct Vertex {
    int segment = 0, submap = 0, tracking_run = 0;
    bool metric = false;
    double t = 0.0;
    double median_depth = 1.0;
    Sim3 S_K_M;
  };
  struct Edge {
    PoseGraphEdge edge;
    bool switched_off = false;
    std::vector<std::pair<int, int>> point_pairs;  // loops: (from's, to's) map point ids
  };
  struct Point {
    int anchor = -1;      // the first keyframe handed over that sees it
    Eigen::Vector3d p_K;  // in that keyframe's camera frame (and units)
    int fused_into = -1;  // an older submap's point that is the same physical point
  };
  struct KeyframeFeatures {
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;
    std::vector<int> point_of_feature;
  };
  struct PendingMerge {
    Sim3 S_A_B;
    std::vector<Edge> loops;
    int off_plane = 0;  // the most matched points off their dominant plane among its loops
    int local_inliers = -1, local_off_plane = 0;  // against the older keyframe's local map (-1: not tried)
  };
  // The alignment that leads a pair's candidates: its agreeing loops, their sources (distinct
  // keyframes of the newer submap; of either, for loops found at a run's end), the widest id span
  // of one submap's sources, and the most sources of an alignment that disagrees with it.
  struct MergeLead {
    size_t group = 0;  // its first candidate's index in the pair's list
    Sim3 S_A_B;
    std::vector<Edge> loops;
    int sources = 0, sources_span = 0, off_plane = 0, rival_sources = 0;
  };
  // Where a ready merge's hold began: the keyframe id, the group that led then, and the keyframes
  // that supported it then (a confirmation is a supporter not among them).
  struct MergeHold {
    int since = -1;
    size_t group = 0;
    std::set<int> supporters;
  };

  void Run();
  void Process(const BackEndKeyframe& k);
  // k's verified loops into the graph (AddLoop); returns the submap pairs they brought merge
  // candidates to, for DecideMerge.
  std::set<std::pair<int, int>> AddLoops(const BackEndKeyframe& k, const std::vector<Constraint>& constraints);
  void AddLoop(const BackEndKeyframe& k, const Constraint& c);
  void Merge(int root, int other, const Sim3& S_root_other, const std::vector<Edge>& loops, int gauge, double t);
  bool Agree(const Sim3& a, const Sim3& b, double tolerance) const;
  MergeLead Lead(const std::vector<PendingMerge>& list, double tolerance) const;
  // Two alignments into `root` agree within this translation (merge_translation of its extent).
  double MergeTolerance(int root, const BackEndKeyframe& k) const;
  // Merges the pair when its leading alignment is ready and has held (k: the newest keyframe).
  // fresh: k brought candidates to the pair (a merge_candidate event is written); hold_over: the
  // run has ended, a running hold need not wait for more keyframes.
  void DecideMerge(std::pair<int, int> pair, const BackEndKeyframe& k, bool fresh, bool hold_over = false);
  // Loop edges whose keyframes came from different segments tie two maps' points: each pair
  // becomes one point (the newer id points at the older one).
  void FusePoints(const Edge& loop);
  int Resolve(int point) const;
  // How many of a loop's matched points (the older keyframe's, in its frame) lie off their
  // dominant plane.
  int OffPlanePoints(const Edge& loop) const;
  // A merge candidate's loop c (from keyframe k) verified again against c.to's local map: the
  // inliers (-1 when not tried) and how many of them lie off their dominant plane.
  std::pair<int, int> LocalMapSupport(const BackEndKeyframe& k, const Constraint& c) const;
  void Optimise(int submap, int gauge, double t);
  // The blind-gap test (blind_gap_speed_factor) for an alignment of `other` into `root`: why it
  // fails, or nothing.
  std::optional<nlohmann::json> BlindGapJump(int root, int other, const Sim3& S_root_other) const;
  // The fastest the submap's keyframes moved over spans of at least a second, in its units per second.
  double FastestSpeed(int submap) const;
  // A new segment begins: the segment before it, when its submap is too small to keep
  // (min_submap_keyframes), is removed with its keyframes, edges, points and pending merges.
  void DiscardIfYoung(int segment, double t);
  int Find(int submap) const;
  double Extent(int submap) const;
  void Emit(double t, const std::string& type, nlohmann::json fields);

  BackEndOptions o_;
  std::optional<PinholeCamera> camera_;
  mutable std::mutex mutex_;  // guards everything below the queue's own lock
  std::map<int, Vertex> vertices_;
  std::vector<Edge> edges_;
  std::map<int, Point> points_;
  std::map<int, KeyframeFeatures> features_;
  std::map<int, int> last_optimised_;  // submap -> its newest keyframe at its last optimisation
  std::map<int, int> waiting_;         // submaps with loops not optimised yet -> their newest keyframe
  std::vector<int> parent_;  // union-find over submaps
  std::map<int, int> submap_of_segment_;
  std::map<int, std::pair<int, int>> segment_keyframes_;  // segment -> its first and last keyframe
  // segment begun after a blind loss -> the lost segment
  std::map<int, int> blind_after_;
  std::map<std::pair<int, int>, std::vector<PendingMerge>> pending_;  // (older, newer) submap
  std::map<std::pair<int, int>, MergeHold> holds_;
  std::set<std::pair<int, int>> touched_;  // pairs the keyframe being processed brought candidates to
  BackEndStats stats_;
  // Events have their own lock: the tracking thread takes them every frame and must not wait for
  // an optimisation (which holds mutex_).
  mutable std::mutex events_mutex_;
  std::vector<BackEndEvent> events_;

  mutable std::mutex queue_mutex_;
  std::condition_variable queue_cv_, idle_cv_;
  std::deque<BackEndKeyframe> queue_;
  bool busy_ = false, stop_ = false;
  int max_queue_ = 0;
  std::thread worker_;
};

// A pose-graph information matrix (order translation, rotation, log-scale) with the shape of the
// front-end's 6 × 6 information (order rotation, translation; nullptr or singular: diagonal),
// rescaled so that the mean standard deviations are sigma_t, sigma_rot (radians), sigma_log_s.
Matrix7d CalibratedInformation(const Eigen::Matrix<double, 6, 6>* front_end_information, double sigma_t,
                               double sigma_rot, double sigma_log_s);

}  // namespace tenax
