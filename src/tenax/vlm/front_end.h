#pragma once
// The monocular SLAM front-end (paper Sec. 4.1): KLT tracking of map points from frame to frame,
// PnP RANSAC from a constant-velocity prediction and a Ceres motion-only refinement; two-view
// initialisation, or with the camera's mount known one frame's floor corners on the floor plane;
// keyframes chosen by the paper's multi-layer test (layer 1: optical-flow distance
// to the last keyframe; layer 2: the frame's bag of words against every keyframe); triangulation
// of new points at each keyframe; per keyframe a mapping job — local bundle adjustment and the
// constraints to the last keyframe and to place-recognition candidates — run as ExecutionMode
// says; culling of points that stop fitting. Metric scale from the known camera height over the
// floor when a ground mask comes with the frames.
//
//   FrontEnd fe(camera, FrontEndOptions{}, vocabulary);
//   for (frame : frames) { TrackResult r = fe.Track(gray, t, ground_mask); ... }
//
// Each frame's state is ok, weak or lost, with a reason. After a loss the front-end starts a new
// map (a new segment) at the next usable frame, and the back-end (back_end.h) a new submap; or,
// with `relocalize_only`, it keeps its one map and relocalises in it (ORB-SLAM2's behaviour).
// Every keyframe whose mapping job is applied is handed out (TakeCompletedKeyframes) for the
// back-end. Frames seen while a new map initialises are localised in it afterwards, by PnP on
// their tracks (TakeLateFrames).

#include <functional>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <tbb/task_arena.h>

#include "tenax/camera/pinhole_camera.h"
#include "tenax/geometry/se3.h"
#include "tenax/vlm/back_end.h"
#include "tenax/vlm/bundle_adjustment.h"
#include "tenax/vlm/constraint_builder.h"
#include "tenax/vlm/epipolar_search.h"
#include "tenax/vlm/features.h"
#include "tenax/vlm/floor_points.h"
#include "tenax/vlm/floor_scale.h"
#include "tenax/vlm/ground_motion_prior.h"
#include "tenax/vlm/keyframe_database.h"
#include "tenax/vlm/map.h"
#include "tenax/vlm/pnp.h"
#include "tenax/vlm/two_view.h"
#include "tenax/vlm/vocabulary.h"

namespace tenax {

enum class TrackingState { kInitializing, kOk, kWeak, kLost };
const char* TrackingStateName(TrackingState s);

// Where the keyframe work runs (paper Table 4). In every mode the mapping job of keyframe k (local
// bundle adjustment and the constraints) reads a snapshot taken when k is made, and its result is
// applied mapping_delay_frames frames later (or before the next keyframe, or at Finish): the three
// modes compute the same thing and differ only in time.
//   serial: the job runs at once on the tracking thread;
//   pfb:    on a back-end thread while tracking goes on (front-end and back-end in parallel);
//   pmc:    pfb, and within the job the bundle adjustment and each constraint run in parallel (oneTBB).
enum class ExecutionMode { kSerial, kPfb, kPmc };
const char* ExecutionModeName(ExecutionMode m);
std::optional<ExecutionMode> ParseExecutionMode(const std::string& name);

struct FrontEndOptions {
  FeatureOptions features;
  TwoViewOptions two_view;
  int max_tracks = 500;                // at 640 x 480; scaled with the image width
  double min_track_spacing_px = 12.0;  // new tracks this far from existing ones (640 px wide)
  int klt_window = 21;
  int klt_levels = 3;
  double klt_fb_max_px = 1.0;          // forward-backward consistency
  double pnp_threshold_px = 2.5;
  int ok_inliers = 60;                 // at least this many inliers: ok
  int weak_inliers = 15;               // at least this many: weak; fewer: lost
  // Layer 1 of keyframe selection: the median optical-flow distance of the tracks since the last
  // keyframe, as a fraction of the image width; or the tracked map points fell below this share
  // of the last keyframe's.
  double keyframe_flow = 0.05;
  double keyframe_tracked_ratio = 0.6;
  double init_flow = 0.06;             // median flow (fraction of width) before trying to initialise
  int init_max_frames = 60;            // a reference frame older than this is replaced
  // Before the first map: while the tracks since the initialisation reference fit a pure rotation
  // (pure_rotation.h: 80 % of them within this many pixels of one rotation of their bearings),
  // each frame is given its orientation relative to the first frame (TrackResult::R_first_C),
  // chained across new references; the first frame that does not fit ends it (the camera moved:
  // the map takes over). A camera that stands still or turns in place keeps an answer. 0: off.
  double orientation_before_map_px = 2.0;
  // A frame a map initialises from (its reference or its second keyframe) with fewer corners than
  // init_sparse_fraction x max_features also looks for corners at this FAST threshold in the grid
  // cells still short of them after min_fast_threshold (0: no). A dark carpet or a dim bare wall
  // has its texture at grey-level differences of 3-6: in a generated room by day FAST at 7 found
  // 8-141 corners where 4 finds several hundred, and after a loss no new map began for up to 33 s.
  // Every frame at 4 lost less but merged a wrong place (repeated textures): docs/VLM.md, step 10.
  int init_floor_fast_threshold = 4;
  double init_sparse_fraction = 0.3;
  // Floor initialisation (floor_points.h; needs camera_mount_known, camera_height_m and a ground
  // mask): an initialising frame with at least floor_init_min_points floor corners — corners on
  // the mask shrunk by floor_margin_px (at 640 px width), within floor_max_range x the camera
  // height — begins the map at once: one keyframe whose floor corners are placed on the known
  // floor plane, metric from the start, without the parallax that in front of a bare wall or
  // turning on the spot may not come for seconds. Frames with fewer go on with two-view
  // initialisation. false: two-view initialisation only.
  bool floor_initialisation = true;
  // Likewise at a keyframe of a metric map whose frame had fewer than floor_points_below_inliers
  // inliers (by default a weak frame's: the map's points running out, as in a turn in front of a
  // wall): a new track starting at a floor corner is a map point at once, on the floor plane under
  // the keyframe's pose, instead of a candidate waiting for the parallax to triangulate it. A
  // floor point carries its keyframe's pose error, so at every keyframe (no threshold) the walks'
  // scale suffered; 30 measured no better than 60. Session 28 turned them off after gen7's closed
  // loop ended with a scale error of 0.21; session 29 found that run's error in one wrong merge, not
  // in the floor points, and with the stretch's fade they raise the day fault replays' availability
  // (0.990 -> 0.991, 0.9896 -> 0.9903) and the walks' (0.980 -> 0.988) at the same walk accuracy
  // (docs/BENCHMARKS.md, session 29). false: candidates only.
  bool floor_points_at_keyframes = true;
  int floor_points_below_inliers = 60;
  // Such a keyframe (with floor_points_at_keyframes: fewer than floor_points_below_inliers
  // inliers, the map metric, the floor known) also looks for corners as an initialisation frame
  // does: at init_floor_fast_threshold in the cells still short of them when the frame is sparse
  // (init_sparse_fraction). On a faint floor (a generated world's dark carpet) the keyframes'
  // corners at the usual thresholds were too few to keep a map: maps begun there on hundreds of
  // floor points (floor initialisation, which already looks this way) were lost again 3-30 s
  // later, 9 times in 290 s (docs/VLM.md, step 10). false: the usual thresholds only.
  bool weak_keyframe_corners_like_initialisation = true;
  int floor_init_min_points = 50;
  double floor_margin_px = 4.0;
  double floor_max_range = 10.0;
  double min_parallax_deg = 1.0;       // to triangulate a new point
  double max_reprojection_px = 3.0;    // a new point's and a BA observation's limit
  int local_ba_keyframes = 8;
  int ba_iterations = 8;
  // Layer 2 (needs a vocabulary): a frame that passed layer 1 on flow distance alone does not
  // become a keyframe when its bag of words scores at least this against some keyframe (that view
  // is already in the map); it then becomes the flow reference instead. Frames sent by the
  // tracked-ratio or weak-tracking tests are never turned away (tracking needs them).
  double layer2_max_similarity = 0.5;
  // The local map searched at each keyframe (ORB-SLAM's search by projection): the map points
  // that no track follows, of the keyframes covisible with the last one and of the segment's
  // keyframes near this one (centre within local_map_radius x this keyframe's median scene
  // depth, optical axis within local_map_angle_deg), at most local_map_keyframes of them nearest
  // first, are projected into the keyframe and matched to its free keypoints at the pyramid level
  // their distance predicts (+-1): within local_map_search_px (at 640 px width, x 1.2^level), the
  // best of the point's descriptors at most local_map_max_distance bits and below
  // local_map_ratio x the second-best keypoint's. A found point gets the keyframe's observation
  // and a track. Without it a place met again is mapped again with new points: its keyframes
  // share nothing with the old ones, their points carry the descriptors of one short track each,
  // and the bundle adjustment never ties the new keyframes to the old map.
  bool search_local_map = true;
  int local_map_keyframes = 20;
  double local_map_radius = 1.0;
  double local_map_angle_deg = 60.0;
  double local_map_search_px = 6.0;
  int local_map_max_distance = 50;
  double local_map_ratio = 0.8;
  // New points between keyframes (ORB-SLAM's CreateNewMapPoints): the keyframe's free keypoints
  // (no track, no local-map point) are matched along epipolar lines (epipolar_search.h) to the
  // free keypoints of its triangulation_neighbours most covisible keyframes, and each pair that
  // triangulates in front of both with the parallax, reprojection (x 1.2^level) and scale checks
  // of tracked points becomes a point with a track. Tracks alone make points only where KLT
  // follows a corner from one keyframe to a later one. 0 (the default) turns this off: it gave
  // 3.4 x the points per keyframe and relocalised more queries near the map, but half of its
  // relocalisations were wrong, and its ATE was mixed (docs/BENCHMARKS.md, session 14).
  int triangulation_neighbours = 0;
  int triangulation_confirmations = 1;  // other neighbours that must show the point where it projects
  double min_baseline_ratio = 0.01;     // a neighbour's baseline / its median scene depth, at least
  EpipolarSearchOptions epipolar;
  int reference_keyframes = 3;         // K: loop candidates per keyframe from place recognition
  int loop_min_shared_points = 15;     // keyframes sharing this many map points are neighbours, not loops
  // A loop candidate of another map (a merge candidate) is verified against its local map, not
  // its own points alone: the points of the keyframes of its map within this many ids of it, put
  // in its camera frame (as the relocaliser and ORB-SLAM's loop closing do). The last keyframes
  // before a loss hold few points: in a fault run, place recognition found such keyframes when the
  // robot came back and 1 of 38 loops to them verified (10-18 ratio-test matches against 20; with
  // the local map 8 of 38).
  // Candidates of the current map keep their own points: with local maps there too the 2-minute
  // walks verified more right loops and lost accuracy (ATE up by 0.03-0.07 points in four of
  // nine, one walk's scale error past 3 %; docs/BENCHMARKS.md, session 22). 0: own points only.
  int loop_local_map_keyframes = 10;
  ConstraintOptions constraints;
  ExecutionMode mode = ExecutionMode::kSerial;
  // A keyframe's mapping job is applied this many frames after it (after that frame's KLT, before
  // its pose), in every mode: the back-end thread has that long before tracking waits for it.
  int mapping_delay_frames = 1;
  // pmc: threads for the parallel parts of a mapping job; 0 = one fewer than the machine's cores
  // (the tracking thread keeps one), at least 1.
  int mapping_threads = 0;
  double camera_height_m = 0.0;        // > 0: make the map metric from the floor (needs masks)
  // ground_motion's height, forward offset and pitch are the camera's real mount (a simulator
  // recording, tenax explore, or the --camera-* flags), whether or not its prior is used.
  bool camera_mount_known = false;
  // The ground robot's motion prior (ground_motion_prior.h; off unless the camera's place on a
  // ground robot is known): each frame's motion-only refinement is tied to the previous frame's
  // pose, and the local bundle adjustment ties each keyframe's tilt (and, below, its rise and
  // slide) to the one before it.
  GroundMotionPrior ground_motion;
  // With the prior and the floor's scale (floor_scale, a metric map), the local bundle adjustment
  // also ties each keyframe's rise and slide to the one before it. Without them, a turn on the
  // spot in front of a near wall was taken for a turn about the camera's own centre: the estimated
  // sideways motion fell to nothing (the camera, 0.1 m ahead of the axle, moves 5 mm a frame at
  // 44 deg/s), the turn came out 10 % too large, and the points triangulated meanwhile agreed with
  // it (docs/BENCHMARKS.md, session 30: with floor_pair_min_s below, 15 walks' median ATE
  // 0.62 -> 0.55 %, two_rooms seed 1 3.0 -> 1.9 %).
  bool ba_ground_lengths = true;
  // The scale from the floor's image motion (floor_scale.h), when the camera's mount is known
  // (ground_motion's forward_m, height_m and pitch_deg give the floor's normal; camera_height_m and
  // the masks are needed too): each keyframe's floor is aligned with an earlier keyframe's, which
  // gives their baseline in metres. A scale check takes the median of baseline / map baseline
  // over the pairs among its keyframes when at least floor_scale_min_pairs were measured, and
  // the plane of the floor points otherwise. Floor points are few on a bare floor (a corridor's
  // wood: 0-31 per 10 keyframes, docs/BENCHMARKS.md session 16); its image moves all the same.
  bool floor_scale = false;
  int floor_scale_min_pairs = 3;
  // The earlier keyframe is the latest at least this long before (the oldest kept, while none is;
  // 0: the predecessor). A short baseline rarely gives a clear length: with the true poses, 2 / 3 /
  // 6 / 10 / 15 frames apart at 15 fps measured 1 / 14 / 54 / 80 / 88 % of a corridor walk's
  // pairs, all within 0.3 % (p90), and 21 / 46 / 49 / 67 % (3 to 15 frames) in two_rooms. 0.6 s
  // with floor_scale_options.refine_pose improved the walks' medians but made replayed
  // explorations worse (session 18). With ba_ground_lengths, whose lengths pull on the scale
  // wherever few baselines hold it, 0.6 s alone mends the corridor's scale (15 walks: median
  // scale error 0.022 -> 0.019) and leaves four fault replays as they were (docs/BENCHMARKS.md,
  // session 30); refine_pose stays off.
  double floor_pair_min_s = 0.6;
  // Once the map is metric, the local bundle adjustment holds each measured baseline with this
  // relative standard deviation (0: it does not).
  double floor_baseline_sigma = 0.05;
  FloorScaleOptions floor_scale_options;
  // Floor tracking (floor_scale.h, AlignFloorPlanar; with floor_scale, the mount, the masks and a
  // metric map): a frame that KLT and PnP cannot pose (the map's points ran out: a bare or
  // striped wall ahead, a tiled floor whose joints FAST does not take for corners) and that is
  // not found again in the map's last keyframes is posed by aligning its floor with the latest
  // keyframe's, from the motion model's guess, when the floors then agree to ZNCC
  // floor_tracking_min_zncc and the pose is within floor_tracking_max_jump_m of the guess (a
  // repeated floor aligns elsewhere too). The frame is weak, so it becomes a keyframe whose floor
  // corners start as map points on the floor plane (floor_points_at_keyframes): the map grows
  // back from the floor. For at most floor_tracking_max_s in a row; after that, or when the
  // floors do not agree, the frame is lost as before. false: lost at once.
  bool floor_tracking = true;
  double floor_tracking_min_zncc = 0.8;
  double floor_tracking_max_s = 10.0;
  double floor_tracking_max_jump_m = 0.1;
  int min_ground_points = 40;
  int scale_keyframes = 10;            // the latest keyframes a scale correction looks at and moves
  int scale_every = 5;                 // keyframes between scale checks once the map is metric
  // A check is skipped when the latest keyframes' centres lie within this x the camera height of
  // the oldest (turning on the spot: too little translation to show the scale; the span and the
  // height both as the check's floor plane measures them, so that a map whose scale collapsed is
  // still checked), or when the correction it asks for is larger than max_scale_correction (or
  // smaller than its inverse) after an earlier check of the segment found its scale within that
  // bound — unless the check before asked for one within repeated_correction_tolerance of it.
  double min_scale_span_ratio = 0.5;
  double max_scale_correction = 2.0;
  double repeated_correction_tolerance = 1.25;  // 1: a large correction is never applied
  // Frames darker / brighter than these means, or with less texture (grey-level standard
  // deviation), are marked lost at once: below 1 grey level of spread, +-2 sigma spans fewer than
  // four of the 8-bit image's levels. Of the others, those whose spread is below
  // stretch.below_stddev (night, under-exposure) are stretched linearly to stretch.target_stddev
  // for the ORB features — dim light keeps its structure at a low contrast — a stretch that fades
  // out above that knee (features.h: a spread crossing it must not change the contrast 4x) — and, with
  // klt_stretch, for KLT too: the previous frame goes through this frame's stretch as well, so
  // that the pair's brightness still agrees (a stretch of each frame by its own gain would break
  // KLT's brightness constancy). KLT's solution does not change with a gain common to both
  // frames, but OpenCV's pyramidal LK works on 8-bit pyramids and drops windows whose gradient
  // matrix is weak: a generated room at night has a third of its frames at a spread of 1-2 and
  // nearly all below 10, and KLT on the frames as they are followed almost nothing below a spread
  // of 3 (docs/BENCHMARKS.md, session 19).
  double min_mean = 3.0, max_mean = 252.0, min_stddev = 1.0;
  ContrastStretch stretch;
  bool klt_stretch = true;
  // That common map assumes the light did not change between the two frames. When KLT keeps
  // fewer than klt_photometric_retry of the tracks and the two frames' grey spreads or means
  // differ by klt_photometric_step times or more (the step of a light switched, a contrast
  // fading that ends, a gain that jumps — not the view's content, which moved them by at most
  // 1.2-1.8 times between frames of the real sequences), the previous frame is mapped onto this
  // one's grey mean and spread instead and KLT runs again; the run keeping more tracks wins. A
  // view whose contrast faded to a spread of 1 and came back at once lost all 125 tracks and the
  // map without it; retried on every weak KLT, real sequences tracked worse (docs/BENCHMARKS.md,
  // session 32). 0: off.
  double klt_photometric_retry = 0.5;
  double klt_photometric_step = 2.0;
  // After a loss: false — a new map at once (submaps); true — keep the map and only relocalise
  // against it (place recognition, descriptor matches, PnP), as a single-map system does.
  bool relocalize_only = false;
  int relocalization_candidates = 3;
  // Before a loss: when KLT and PnP fail in a usable frame — a step of brightness (lights on or
  // off), a gap of bad frames (a blackout) — the frame's ORB features are matched by
  // descriptor to the current map's latest reacquire_keyframes keyframes, each verified as a loop
  // is; with at least reacquire_min_inliers tracking goes on in the same map from that frame
  // (ORB-SLAM's tracking against the reference keyframe), and only otherwise is the map given up
  // for a new one. 0 keyframes: off (every such failure is a loss).
  int reacquire_keyframes = 3;
  int reacquire_min_inliers = 30;
  // After a loss (submaps): the lost map is kept for this long while the new one initialises, and
  // each usable frame is also matched to its last reacquire_keyframes keyframes and to those place
  // recognition proposes among its keyframes within reacquire_radius_depths x the last keyframe's
  // median scene depth of the lost pose (reacquire_place_candidates); found there (the same
  // verification and inliers as above), tracking goes on in the lost map and no new one begins.
  // ORB-SLAM3's monocular "recently lost" state relocalises for 3 s before it starts a new map;
  // here the new map's initialisation runs meanwhile, and whichever succeeds first wins. 0: the
  // lost map is given up at the loss.
  double reacquire_seconds = 3.0;
  int reacquire_place_candidates = 3;
  double reacquire_radius_depths = 1.0;
  // A frame found again (in the map before a loss, or in the lost map after) is also matched to
  // the reacquire_rival_candidates keyframes place recognition proposes farther than
  // reacquire_radius_depths from the last pose. When one of them verifies too (the same inliers)
  // and puts the camera more than reacquire_rival_agreement_depths x the median depth from where
  // the match near the last pose does, the place is ambiguous (a tiled floor's look-alike near
  // the last pose, a kidnap back to a place mapped long ago): tracking does not resume there, the
  // map is lost and given up, and the new map's merge decides, on agreeing loops from several
  // keyframes. 0 candidates: off.
  int reacquire_rival_candidates = 3;
  double reacquire_rival_agreement_depths = 0.25;
};

struct StageTimes {
  double klt_ms = 0, pose_ms = 0, init_ms = 0;
  double descriptor_ms = 0;  // layer 2: ORB features and bag of words of a frame that passed layer 1
  double keyframe_ms = 0;    // triangulation, new tracks, place-recognition query, job snapshot
  double mapping_ms = 0;     // on this thread: the job itself (serial) or waiting for it (pfb/pmc)
};

struct TrackResult {
  TrackingState state = TrackingState::kInitializing;
  std::string reason;         // why weak / lost / still initialising
  std::optional<SE3> T_W_C;   // in the current segment's map frame, when localised
  int segment = 0;            // increments at each re-initialisation after a loss
  int reference_keyframe = -1;  // when localised: the segment's latest keyframe ...
  SE3 T_K_C;                    // ... and the camera's pose relative to it (for the back-end's frame)
  double unit_factor = 1.0;     // the keyframe's unit factor then (see FrontEnd::unit_factor)
  bool relocalized = false;     // relocalize_only: found again in the map at this frame
  bool reacquired = false;      // KLT and PnP failed here; the frame was found again in the same map
  std::string ambiguous_match;  // not found again here: the match near the last pose and its rival far from it
  bool unusable = false;        // the frame check refused the image (black, saturated, flat, size)
  bool keyframe = false;
  bool initialized_now = false;
  bool rescaled = false;      // the map was made metric (or corrected) at this frame
  bool layer2_rejected = false;
  int references = 0;         // loop candidates sent to the constraint builder
  int tracked = 0;            // map points followed by KLT into this frame
  int inliers = 0;
  double flow_px = 0.0;       // median flow since the last keyframe
  // Before the first map (orientation_before_map_px): the camera's orientation relative to the
  // first frame, while every frame since turned about the camera's centre or stood still. No
  // position: without parallax there is none to measure.
  std::optional<Eigen::Quaterniond> R_first_C;
  StageTimes times;
};

struct FrontEndStats {
  int frames = 0, keyframes = 0, initializations = 0, losses = 0, bad_frames = 0;
  int floor_initializations = 0;  // of initializations: from one frame's floor (floor_initialisation)
  int floor_points = 0;           // of points_created: placed on the floor plane (floor_points.h)
  int layer1_rejected = 0;  // frames the flow test turned away (no further keyframe work)
  int layer1_passed = 0;
  int layer2_rejected = 0;  // frames the global-descriptor test turned away
  double descriptor_ms_total = 0.0;  // spent on layer-2 descriptors
  // Mapping jobs (local BA + constraints), wherever they ran.
  int jobs = 0;
  double ba_ms_total = 0.0, constraints_ms_total = 0.0;
  int sequential = 0, sequential_verified = 0, loop_candidates = 0, loops_verified = 0;
  int points_created = 0, points_culled = 0;
  int points_refound = 0;  // local-map points found again in a keyframe by projection
  int points_from_neighbours = 0;  // of points_created: triangulated between keyframes (epipolar search)
  double neighbour_triangulation_ms_total = 0.0;
  int relocalizations = 0, relocalization_attempts = 0;
  int reacquisitions = 0, reacquisition_attempts = 0;  // failures of KLT and PnP found again in the same map
  // Frames whose KLT ran again on the previous frame matched in grey (klt_photometric_retry),
  // and those where that run kept more tracks.
  int klt_photometric_retries = 0, klt_photometric_recoveries = 0;
  // Losses found again in the lost map while the new one initialised (reacquire_seconds), the
  // frames tried, and the lost maps given up (the new one initialised, or the time ran out).
  int lost_map_reacquisitions = 0, lost_map_attempts = 0, lost_maps_given_up = 0;
  int rivals = 0;       // re-acquisitions refused: a keyframe far from the last pose put the camera elsewhere
  int late_frames = 0;  // frames localised afterwards in a map that was initialising
  int rescales = 0;
  int scale_checks_without_translation = 0;  // skipped: the keyframes had hardly moved
  int scale_checks_implausible = 0;          // skipped: the correction was too large
  int floor_pairs_tried = 0, floor_pairs_measured = 0;  // keyframe pairs aligned on the floor (floor_scale)
  int floor_tracked_frames = 0;                         // frames posed by their floor alone (floor_tracking)
  int scale_checks_from_floor_motion = 0;               // checks that measured the scale from the floor's motion
  double floor_scale_ms_total = 0.0;  // preparing the keyframes' floors and aligning the pairs
  double last_scale_factor = 1.0;
};

class FrontEnd {
 public:
  // Without a vocabulary there is no layer 2 and no place recognition (sequential constraints only).
  FrontEnd(const PinholeCamera& camera, FrontEndOptions options, std::shared_ptr<const Vocabulary> vocabulary = nullptr);
  ~FrontEnd();
  FrontEnd(const FrontEnd&) = delete;
  FrontEnd& operator=(const FrontEnd&) = delete;

  // One frame: 8-bit gray at the calibration's size, its time, optional ground mask (255 = floor).
  TrackResult Track(const cv::Mat& gray, double t, const cv::Mat& ground_mask = cv::Mat());
  // Waits for the last keyframe's mapping job and applies it (call at the end of a sequence).
  void Finish();

  // Every constraint built so far (sequential and loop, verified or not), in keyframe order.
  const std::vector<Constraint>& constraints() const { return constraints_; }
  const KeyframeDatabase& places() const { return places_; }
  // The snapshot of any keyframe made so far, of any segment; nullptr if unknown.
  std::shared_ptr<const KeyframeView> view(int keyframe) const;
  // After Finish: loops from `keyframe` to the reference_keyframes place-recognition candidates
  // that `candidate` accepts (another submap's keyframes), each verified against the candidate's
  // local map as a merge candidate is; returns the verified ones. Unlike a new keyframe's search,
  // no adaptive score threshold: the keyframe's own submap is left out by `candidate`, and the
  // verification decides (leftover_merges.h).
  std::vector<Constraint> SearchMergeLoops(int keyframe, const std::function<bool(int)>& candidate) const;
  const Map& map() const { return map_; }
  const FrontEndStats& stats() const { return stats_; }
  const PinholeCamera& camera() const { return camera_; }
  bool metric() const { return metric_; }
  // Keyframes whose mapping job has been applied since the last call, in order, for the back-end.
  std::vector<BackEndKeyframe> TakeCompletedKeyframes();
  // A frame seen while a new map was initialising, localised in it once it exists.
  struct LateFrame {
    double t = 0.0;
    int segment = 0;
    int reference_keyframe = -1;
    SE3 T_K_C, T_W_C;
    double unit_factor = 1.0;
  };
  std::vector<LateFrame> TakeLateFrames();
  // The product of the scale corrections applied to a keyframe's units since it was made (1 if
  // none): a pose measured relative to it at an earlier factor f0 is in today's units once its
  // translation is multiplied by unit_factor / f0.
  double unit_factor(int keyframe) const;

 private:
  struct FeatureTrack {
    cv::Point2f uv;
    int point = -1;          // map point, or -1 while a candidate
    int origin_kf = -1;      // candidate: the keyframe it was detected in
    int origin_feature = -1; // ... and the keypoint there
    Eigen::Vector2d x_origin = Eigen::Vector2d::Zero();
    cv::Point2f uv_last_kf;  // where it was at the last keyframe, or where it began (layer 1 flow)
  };

  // Local bundle adjustment and constraints of one keyframe, on snapshots (see ExecutionMode).
  struct MappingJob {
    BaProblem ba;
    std::vector<std::pair<int, int>> free_poses;  // (keyframe id, index in ba.poses)
    std::vector<std::pair<int, int>> points;      // (point id, index in ba.points)
    std::vector<std::pair<int, int>> obs_ids;     // (point id, keyframe id) per ba observation
    std::shared_ptr<const KeyframeView> current;
    std::vector<std::shared_ptr<const KeyframeView>> references;  // [0] the last keyframe, if any
    bool first_is_sequential = false;
    int apply_at_frame = 0;
    std::vector<Constraint> constraints;
    double ba_ms = 0.0, constraints_ms = 0.0;
    // floor_scale: the new keyframe's floor is prepared and aligned with its predecessor's here,
    // off the tracking thread, before the BA (which then holds the baseline when ba_pair is set).
    struct FloorTask {
      int from = -1, to = -1;                      // the predecessor and the new keyframe
      cv::Mat gray, mask;                          // the new keyframe's image and floor (copies)
      std::shared_ptr<const FloorView> previous;   // the predecessor's floor; null: no pair to align
      SE3 T_B_A;                                   // the new keyframe from the predecessor, in the map
      std::optional<std::pair<int, int>> ba_pair;  // (from, to) as indices of ba.poses
      // Results.
      std::shared_ptr<const FloorView> view;  // the new keyframe's floor, for the next pair
      bool tried = false;
      std::optional<double> baseline_m;
      double ms = 0.0;
    };
    std::optional<FloorTask> floor;
  };

  // floor_tracking: this frame's pose from its floor against the latest keyframe's, or false
  // with the reason in `why`.
  bool TrackOnFloor(const cv::Mat& gray, double t, const cv::Mat& mask, SE3* T_C_W, std::string* why);
  // Why the frame cannot be used, or nothing; its grey mean and standard deviation go to
  // mean/stddev once measured.
  std::optional<std::string> CheckFrame(const cv::Mat& gray, double t, double* mean, double* stddev) const;
  // Track after the frame check (KLT on `gray` through stretch_, features on feature_image_).
  TrackResult TrackUsable(const cv::Mat& gray, double t, const cv::Mat& ground_mask, TrackResult r);
  void TrackKlt(const std::vector<cv::Mat>& prev_pyramid, const std::vector<cv::Mat>& pyramid, const cv::Mat& gray,
                StageTimes* times);
  // The previous and this frame's grey spreads or means are klt_photometric_step times apart or
  // more (and the retry is on).
  bool LightStepped() const;
  // After a step of light, when TrackKlt kept too few of `before` (klt_photometric_retry): KLT
  // again from `before`, the previous frame mapped onto the grey statistics of this one through
  // `klt_map`; keeps the run with more tracks.
  void RetryKltMatchedInGrey(std::vector<FeatureTrack> before, const std::vector<cv::Mat>& pyramid, const cv::Mat& gray,
                             const GreyMap& klt_map, StageTimes* times);
  TrackResult Initialize(const cv::Mat& gray, double t, const cv::Mat& mask, TrackResult r);
  void StartInitialization(double t, Features features);  // the reference: this frame and its features
  // The floor plane is known in the camera (the mount and the camera height) and `mask` says
  // where the floor is (floor_initialisation, floor_points_at_keyframes).
  bool FloorPlaneKnown(const cv::Mat& mask) const;
  // A keyframe whose frame had `inliers` makes floor points of its new floor corners
  // (floor_points_at_keyframes: the map metric, the floor known, fewer than
  // floor_points_below_inliers inliers).
  bool MakesFloorPoints(int inliers, const cv::Mat& mask) const;
  // The map's up direction in its frame (the ground motion prior's level term): keyframe 0's
  // camera up axis.
  Eigen::Vector3d MapUp() const;
  // A map of one keyframe from this frame's floor corners (`features`), when it has enough of
  // them; else false and the map is as it was.
  bool InitializeOnFloor(const cv::Mat& gray, double t, const cv::Mat& mask, const Features& features,
                         TrackResult* r);
  // The keypoints on the mask's floor (its interior, within range) and where they meet the floor
  // plane in the camera (floor_points.h).
  std::vector<FloorPoint> FloorCorners(const std::vector<cv::KeyPoint>& keypoints, const cv::Mat& mask) const;
  // A map point of keyframe `kf`'s feature at p_C (its camera frame), on the floor; returns its id.
  int AddFloorPoint(Keyframe* kf, int feature, const Eigen::Vector3d& p_C);
  // feature_image_'s corners for an initialisation frame: at init_floor_fast_threshold too when
  // the frame is sparse (init_sparse_fraction).
  Features DetectInitializationFeatures() const;
  bool EstimatePose(double t, SE3* T_C_W, int* inliers, std::string* reason);
  void MakeKeyframe(const cv::Mat& gray, double t, const cv::Mat& mask, Features features, BowVector bow,
                    TrackResult* r);
  void AttachTracksToFeatures(Keyframe* kf, const cv::Mat& gray);
  // The local map's untracked points matched into the new keyframe (search_local_map); returns how many.
  int SearchLocalMap(Keyframe* kf, int previous, const cv::Mat& mask);
  // New points from the keyframe's free keypoints and its covisible keyframes' (see
  // triangulation_neighbours); returns how many.
  int TriangulateWithNeighbours(Keyframe* kf, const cv::Mat& mask);
  // floor_scale: the mapping job's task for a new keyframe (its floor, and the pair with an
  // earlier keyframe whose floor is kept; floor_pair_min_s), run by RunFloorTask, kept by
  // CollectMappingJob.
  bool FloorScaleUsable() const;
  MappingJob::FloorTask FloorTaskFor(int keyframe, const cv::Mat& gray, const cv::Mat& mask) const;
  static void RunFloorTask(MappingJob* job, const PinholeCamera& camera, const FrontEndOptions& options);
  // floor_scale: the median of metric / map baseline over the measured pairs among `keyframes`
  // (both of a pair in it), with how many; empty below floor_scale_min_pairs.
  std::optional<std::pair<double, int>> FloorMotionScale(const std::vector<int>& keyframes) const;
  // The pyramid level at which a point `distance` away is seen (ORB-SLAM's PredictScale: the level
  // it was made at + log(d_made / distance) / log(scale factor)); unclamped.
  double PredictedLevel(const MapPoint& point, double distance) const;
  double PredictedLevel(int octave, double reference_distance, double distance) const;
  // Where a point at p_C (camera frame) predicted at pyramid `level` is searched for by
  // projection: its pixel, that level rounded into the pyramid, and the radius
  // (local_map_search_px at 640 px width x 1.2^level); empty when it projects outside the image
  // or at a scale ORB's pyramid cannot match.
  struct SearchWindow {
    cv::Point2d uv;
    int level = 0;
    double radius = 0.0;
  };
  std::optional<SearchWindow> WindowOf(const Eigen::Vector3d& p_C, double level) const;
  // The median depth (in the camera) of the good points a keyframe observes; empty if none.
  std::optional<double> MedianDepth(const Keyframe& kf) const;
  // The keyframes whose points SearchLocalMap projects into `kf` (see search_local_map).
  std::vector<int> LocalMapKeyframes(const Keyframe& kf, int previous, double median_depth) const;
  // A track starting at a keyframe's feature (following map point `point`, or -1 for none yet).
  FeatureTrack TrackFrom(const Keyframe& kf, int feature, int point) const;
  // New tracks from the keyframe's free corners, apart from the existing tracks; with
  // floor_points_at_keyframes (a metric map, the mount known, `floor_mask` given) those on the
  // floor start as map points on the floor plane.
  void AddNewTracks(Keyframe* kf, const cv::Mat& floor_mask);
  std::shared_ptr<const KeyframeView> MakeView(const Keyframe& kf) const;
  // A loop candidate's view with its local map (loop_local_map_keyframes; WithNeighbourPoints).
  std::shared_ptr<const KeyframeView> LoopReferenceView(std::shared_ptr<const KeyframeView> own) const;
  // A new keyframe's snapshot and place-recognition entry; returns the views its mapping job
  // builds constraints to: `previous` (if it exists) first, then the place-recognition candidates.
  std::vector<std::shared_ptr<const KeyframeView>> EnterKeyframe(int keyframe, int previous, BowVector bow);
  std::vector<std::shared_ptr<const KeyframeView>> ReferenceKeyframes(int keyframe, const BowVector& bow) const;
  std::unique_ptr<MappingJob> PrepareMappingJob(int keyframe, std::vector<std::shared_ptr<const KeyframeView>> refs,
                                                bool first_is_sequential,
                                                std::optional<MappingJob::FloorTask> floor = std::nullopt) const;
  static void RunMappingJob(MappingJob* job, const PinholeCamera& camera, const FrontEndOptions& options, double focal,
                            tbb::task_arena* arena);
  void LaunchMappingJob(std::unique_ptr<MappingJob> job, StageTimes* times);
  // Waits for the pending job; applies its BA result to the map unless `discard`; keeps its constraints.
  void CollectMappingJob(bool discard, StageTimes* times);
  bool UpdateScale();
  // Hands the segment's keyframes the front-end will not move again (older than its bundle
  // adjustment and scale windows; all of them when `all`) to completed_, in order.
  void HandOver(bool all);
  void LocaliseInitialisationFrames(int keyframe0);
  // relocalize_only: the frame matched to the map's keyframes; on success tracking resumes.
  bool Relocalize(TrackResult* r);
  // KLT and PnP failed in this frame: the frame matched to the map's latest keyframes; on success
  // tracking goes on in this map (reacquire_keyframes).
  bool Reacquire(TrackResult* r);
  // The views of the map's last n keyframes that have one, newest first.
  std::vector<std::shared_ptr<const KeyframeView>> LastKeyframeViews(int n) const;
  // recently_lost_: this frame matched to the lost map's last keyframes and its keyframes near the
  // lost pose (reacquire_seconds); on success tracking goes on in the lost map.
  bool ReacquireLostMap(double t, TrackResult* r);
  // recently_lost_: the lost map is handed over and cleared, and the segment advances, leaving
  // the initialisation in progress as it is.
  void GiveUpLostMap();
  // The segment advances after a loss (noting the lost segment when the loss was blind).
  void NextSegment();
  // A frame's candidate keyframe and the loop constraint that verified it.
  struct VerifiedMatch {
    Constraint constraint;
    std::shared_ptr<const KeyframeView> view;
  };
  // The frame's features matched by descriptor to each candidate keyframe, each verified as a
  // loop constraint is: the best with at least min_inliers, or nothing and why.
  std::optional<VerifiedMatch> BestVerifiedMatch(const Features& frame,
                                                 const std::vector<std::shared_ptr<const KeyframeView>>& candidates,
                                                 int min_inliers, std::string* why) const;
  // The camera's pose in the map that the match says.
  SE3 CameraPoseOf(const VerifiedMatch& match) const;
  // Around the last pose tracked: the camera's centre then, the radius of the keyframes near it,
  // and the distance within which two matches agree (reacquire_radius_depths and
  // reacquire_rival_agreement_depths times the last keyframe's median depth).
  struct Radii {
    Eigen::Vector3d c_last;
    double near = 0.0, agreement = 0.0;
    bool Near(const Keyframe& kf) const;
  };
  Radii MatchRadii() const;
  // A keyframe far from the last pose that verifies as a resumption must and puts the camera
  // elsewhere than `match` (reacquire_rival_candidates): what the two say, or nothing. `bow`: the
  // frame's bag of words (RivalQuery, or one the caller made anyway).
  BowVector RivalQuery(const Features& frame) const;
  std::optional<std::string> RivalElsewhere(const Features& frame, const BowVector& bow, const VerifiedMatch& match,
                                            const Radii& radii);
  // The match sets the pose and the tracks (its inliers that are map points); tracking resumes.
  void ResumeFrom(const VerifiedMatch& match, const Features& frame, TrackResult* r);
  void SetReference(TrackResult* r) const;
  void DropBadTracks();
  int LinkedTracks() const;  // tracks that follow a map point
  void Reset();  // ClearMap() and ClearTracking(): a new segment starts from nothing
  void ClearMap();       // the segment's map, handed over first, and its scale state
  void ClearTracking();  // tracks, motion model and the initialisation in progress
  // Before the first map: this frame's orientation relative to the first frame while the chain of
  // pure rotations holds (FrontEndOptions::orientation_before_map_px); nothing once it broke.
  std::optional<Eigen::Quaterniond> OrientationBeforeMap();
  Eigen::Vector2d Normalized(const cv::Point2f& uv) const;
  // A frame's pose against the map: PnP in front of the camera, then its motion-only refinement
  // (tracking, and the frames of an initialisation localised afterwards).
  PnpOptions FramePnpOptions() const;
  BaOptions PoseRefineOptions() const;
  bool IsGround(const cv::Mat& mask, const cv::Point2f& uv) const;

  PinholeCamera camera_;
  FrontEndOptions o_;
  std::shared_ptr<const Vocabulary> vocabulary_;
  KeyframeDatabase places_;
  std::map<int, std::shared_ptr<const KeyframeView>> views_;
  std::vector<Constraint> constraints_;
  std::unique_ptr<MappingJob> job_;
  std::future<void> job_done_;
  std::unique_ptr<tbb::task_arena> arena_;  // pmc
  double focal_ = 500.0;
  Map map_;
  FrontEndStats stats_;
  std::vector<FeatureTrack> tracks_;
  std::vector<cv::Mat> prev_pyramid_;
  cv::Mat prev_gray_;  // the previous usable frame as it came, and the grey map of prev_pyramid_
  GreyMap prev_klt_map_;
  // This usable frame's and the previous one's grey mean and spread, as they came.
  double frame_mean_ = 0.0, frame_stddev_ = 0.0, prev_mean_ = 0.0, prev_stddev_ = 0.0;
  GreyMap stretch_;        // this frame's contrast stretch (the identity unless dim)
  cv::Mat feature_image_;  // this frame for ORB (contrast-stretched when dim)
  double last_t_ = -1e300;
  bool initialized_ = false;
  int segment_ = 0;
  // After a loss with reacquire_seconds: map_ still holds the lost segment's map (and segment_ is
  // its segment) while the next one initialises, from t_lost_.
  bool recently_lost_ = false;
  double t_lost_ = 0.0;
  // A loss after a bad frame newer than the last pose (t_last_bad_frame_ > t_last_pose_) is a
  // blind one, and the lost segment (blind_lost_segment_) is where the next segment's map begins,
  // give or take what the robot drove meanwhile. blind_after_: each segment begun after a blind
  // loss -> that lost segment (handed to the back-end with its keyframes:
  // BackEndKeyframe::blind_after_segment).
  double t_last_bad_frame_ = -1e300;
  int blind_lost_segment_ = -1;
  std::map<int, int> blind_after_;
  int tracking_run_ = 0;  // Keyframe::tracking_run of the keyframes made now
  // Initialisation reference.
  bool have_reference_ = false;
  // Before the first map: the reference's orientation relative to the first frame, while every
  // frame since fitted a pure rotation (OrientationBeforeMap).
  Eigen::Quaterniond R_first_ref_ = Eigen::Quaterniond::Identity();
  bool rotation_chain_ = true;
  double ref_t_ = 0.0;
  int ref_frames_ = 0;
  Features ref_features_;
  cv::Mat ref_mask_;
  FloorView ref_floor_view_;  // floor_scale: the initialisation reference's floor
  // floor_scale: the latest keyframe's floor, and each keyframe's metric baseline from the one
  // before it (keyed by the later keyframe).
  // The latest keyframes' floors (the last ones within 3 floor_pair_min_s), by keyframe.
  std::map<int, std::shared_ptr<const FloorView>> floor_views_;
  struct FloorPair {
    int from = -1;  // the predecessor
    double baseline_m = 0.0;
  };
  std::map<int, FloorPair> floor_pairs_;
  double floor_tracking_since_ = -1.0;  // floor_tracking: the first frame of this run posed by its floor (<0: none)
  // Motion model.
  SE3 T_C_W_last_, velocity_;  // velocity_ = T_C_W_last * T_C_W_before^-1
  double t_last_pose_ = 0.0;   // the time of T_C_W_last_
  bool have_velocity_ = false;
  int tracked_at_last_kf_ = 0;
  int frame_index_ = 0;
  bool metric_ = false;
  bool scale_confirmed_ = false;  // a check of this segment found its scale within max_scale_correction
  std::optional<double> refused_correction_;  // the last check's, if it was refused as too large
  int keyframes_since_scale_ = 0;
  bool lost_ = false;                  // relocalize_only: waiting to be found again
  int relocalized_from_keyframe_ = 0;  // the first keyframe made after the last relocalisation
  std::vector<BackEndKeyframe> completed_;
  std::map<int, double> unit_factor_;                       // keyframes whose units a scale correction changed
  std::map<int, std::vector<Constraint>> job_constraints_;  // per keyframe not handed over yet
  int handed_over_ = -1;                                    // the latest keyframe handed over
  std::vector<LateFrame> late_;
  // Frames since the initialisation reference: time and each track's (reference feature, pixel).
  std::vector<std::pair<double, std::vector<std::pair<int, cv::Point2f>>>> init_frames_;
};

}  // namespace tenax
