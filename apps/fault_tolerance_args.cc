#include "fault_tolerance_args.h"

namespace tenax::app {

void AddFaultToleranceFlags(CLI::App* cmd, FaultToleranceFlags* f) {
  cmd->add_option("--reacquire-keyframes", f->reacquire_keyframes,
                  "when KLT and PnP fail in a frame, it is first matched by descriptor to this many of the map's "
                  "last keyframes, and tracking goes on in that map if one verifies (0: every such failure is a "
                  "loss)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--reacquire-seconds", f->reacquire_seconds,
                  "after a loss the lost map is kept this long while the next one initialises, and each frame is "
                  "also matched to its last keyframes and those near the lost pose; found there, tracking goes on "
                  "in it and no new submap begins (0: a new submap at once, as before)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--reacquire-rivals", f->reacquire_rivals,
                  "a frame found again in the lost map is also matched to this many keyframes place recognition "
                  "proposes far from the lost pose; when one verifies too and puts the camera elsewhere, the place is "
                  "ambiguous (a look-alike, a kidnap), the lost map is given up and the new submap's merge decides "
                  "(0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--klt-photometric-retry", f->klt_photometric_retry,
                  "when KLT keeps fewer than this share of the tracks across a step of light (the two frames' grey "
                  "spreads or means 2x apart: a light switched, a fading contrast that comes back), the previous "
                  "frame is mapped onto this one's grey mean and spread and KLT runs again; the run keeping more "
                  "tracks wins (0: off)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--floor-init", f->floor_init,
                  "with the camera's mount known and ground masks, a frame with enough corners on the floor begins "
                  "a map at once, its floor corners placed on the known floor plane (metric, no parallax needed); "
                  "off: two-view initialisation only")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--floor-points", f->floor_points,
                  "likewise at a keyframe of a metric map whose frame tracked weakly (the map's points running out): "
                  "new tracks at floor corners start as map points on the floor plane instead of waiting for the "
                  "parallax to triangulate them")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--floor-tracking", f->floor_tracking,
                  "with the floor's scale and a metric map, a frame that KLT and PnP cannot pose (the map's points "
                  "ran out) is posed by aligning its floor with the latest keyframe's, and the map grows back from "
                  "the floor's corners (docs/VLM.md, step 11); off: such a frame is lost")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--floor-planar", f->floor_planar,
                  "the floor's scale refines each peak of its length search as a planar motion of the camera (a "
                  "turn about the floor's normal and a move across it), so that the map's small rotation errors "
                  "and a repeated floor pattern leave the true length standing out (docs/VLM.md, step 9); off: "
                  "the length along the map's own rotation and direction alone")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--faint-floor-corners", f->faint_floor_corners,
                  "and such a keyframe looks for corners as an initialisation frame does: at a low FAST threshold "
                  "in the cells short of them when the frame is sparse (a faint floor, a dark carpet); off: the "
                  "usual thresholds only")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--min-submap-keyframes", f->min_submap_keyframes,
                  "a submap lost before it held this many keyframes, merged with no other, is discarded when the "
                  "next one begins (its frames count as not localised; 0: every submap is kept)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--leftover-merges", f->leftover_merges,
                  "at the end of the run, each submap but the largest looks once more for a place another submap "
                  "saw (each keyframe: place recognition among the other submaps, verified loops; merged under the "
                  "live merge rules)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--merge-blind-gap-speed", f->blind_gap_speed_factor,
                  "across a blind loss (a blackout: the camera saw nothing usable until tracking failed) a merge "
                  "may put the robot at most this many times its fastest speed seen x the gap's duration (plus half "
                  "a scene depth) from where it was; a merge that jumps farther is rejected (0: no such test)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

void ApplyFaultToleranceFlags(const FaultToleranceFlags& f, FrontEndOptions* front_end, BackEndOptions* back_end) {
  front_end->reacquire_keyframes = f.reacquire_keyframes;
  front_end->reacquire_seconds = f.reacquire_seconds;
  front_end->reacquire_rival_candidates = f.reacquire_rivals;
  front_end->klt_photometric_retry = f.klt_photometric_retry;
  front_end->floor_initialisation = f.floor_init == "on";
  front_end->floor_points_at_keyframes = f.floor_points == "on";
  front_end->floor_tracking = f.floor_tracking == "on";
  front_end->floor_scale_options.planar_refine = f.floor_planar == "on";
  front_end->weak_keyframe_corners_like_initialisation = f.faint_floor_corners == "on";
  back_end->min_submap_keyframes = f.min_submap_keyframes;
  back_end->leftover_merge_search = f.leftover_merges == "on";
  back_end->blind_gap_speed_factor = f.blind_gap_speed_factor;
}

}  // namespace tenax::app
