#pragma once
// The end of a run: submaps left unmerged are searched once more for a place another submap saw.
//
//   fe.Finish(); be.Finish();
//   const LeftoverMergeStats s = MergeLeftoverSubmaps(fe, be, last_t);
//
// During the run a loop is only looked for from each new keyframe, among all keyframes: a submap
// made between two losses in a place the map already knew (a few seconds, 10–20 keyframes) gets a
// few candidates before its tracking ends, and once it is no longer mapped nothing looks for it —
// a later keyframe of the same place finds the main map's many keyframes of it first. So each
// submap but the largest, in turn, has each of its keyframes look for its place among the other
// submaps' keyframes (FrontEnd::SearchMergeLoops: place recognition, the loop verification against
// the candidate's local map), and the back-end takes the loops found as merge candidates under the
// same rules as live ones (agreeing alignments from 3 keyframes, points off the floor or two
// visits, the local-map test, no rival); the run being over, merge holds end there
// (BackEnd::AddLateLoops). ORB-SLAM3's atlas looks for a place in every other map from each new
// keyframe; here that search runs for the keyframes no later keyframe will ask about.

#include <vector>

#include "tenax/vlm/back_end.h"
#include "tenax/vlm/front_end.h"

namespace tenax {

struct LeftoverMergeStats {
  int submaps_searched = 0;
  int keyframes_searched = 0;
  int loops_found = 0;    // verified loops to another submap
  int submaps_merged = 0;  // merges the search brought about
  double ms = 0.0;
};

// After fe.Finish() and be.Finish(). t: the time stamped on the back-end's events (the run's end).
LeftoverMergeStats MergeLeftoverSubmaps(const FrontEnd& fe, BackEnd& be, double t);

}  // namespace tenax
