#pragma once
// The VLM's fault-tolerance flags that tenax slam and tenax explore share (docs/VLM.md: the
// front-end's re-acquisition before a loss, the back-end's young submaps).

#include <string>

#include <CLI/CLI.hpp>

#include "tenax/vlm/back_end.h"
#include "tenax/vlm/front_end.h"

namespace tenax::app {

struct FaultToleranceFlags {
  int reacquire_keyframes = FrontEndOptions{}.reacquire_keyframes;
  double reacquire_seconds = FrontEndOptions{}.reacquire_seconds;
  int reacquire_rivals = FrontEndOptions{}.reacquire_rival_candidates;
  double klt_photometric_retry = FrontEndOptions{}.klt_photometric_retry;
  int min_submap_keyframes = BackEndOptions{}.min_submap_keyframes;
  std::string floor_init = FrontEndOptions{}.floor_initialisation ? "on" : "off";
  std::string floor_points = FrontEndOptions{}.floor_points_at_keyframes ? "on" : "off";
  std::string floor_tracking = FrontEndOptions{}.floor_tracking ? "on" : "off";
  std::string floor_planar = FloorScaleOptions{}.planar_refine ? "on" : "off";
  std::string faint_floor_corners = FrontEndOptions{}.weak_keyframe_corners_like_initialisation ? "on" : "off";
  std::string leftover_merges = BackEndOptions{}.leftover_merge_search ? "on" : "off";
  double blind_gap_speed_factor = BackEndOptions{}.blind_gap_speed_factor;
};

void AddFaultToleranceFlags(CLI::App* cmd, FaultToleranceFlags* flags);
void ApplyFaultToleranceFlags(const FaultToleranceFlags& flags, FrontEndOptions* front_end, BackEndOptions* back_end);

}  // namespace tenax::app
