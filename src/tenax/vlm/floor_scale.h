#pragma once
// Metric scale from the floor's motion in the image. Two views of a flat floor are related by
// the floor's homography H = K (R + t n^T / h) K^-1 (camera A to camera B; n the floor's unit
// normal in A, pointing from the camera to the floor; h the camera's height above it). The map
// gives R and the direction of t; the mount gives n and h in metres. Only the length of t is
// unknown, and it is found by aligning the floor pixels of A with those of B: the baseline, in
// metres, whose homography makes the two floors agree best (zero-mean normalised
// cross-correlation, a coarse search over a wide range of lengths on blurred half-size images,
// then a fine one at the best). Each of the search's best peaks is then refined on the floors
// as a planar motion of the camera (planar_refine, the default; or the whole relative pose,
// refine_pose), since an error in the map's rotation would otherwise pass into the length, and
// on a repeated floor pattern let another length score as well. Dividing the length by the
// map's baseline gives the map's scale. The same planar alignment, from a motion model's guess,
// poses a frame on its floor alone (AlignFloorPlanar: the front-end's floor tracking).
//
// This needs no triangulated floor point: a bare floor whose shading varies slowly (a corridor's
// wood, a carpet) has few corners, so few floor points, but its whole image still moves with the
// plane (docs/BENCHMARKS.md, session 17). It needs the camera's tilt on the base (the normal),
// so it is used only when the mount is known. Written here because OpenCV's ECC and
// findHomography estimate a free homography (8 unknowns), not the one unknown length, or the six
// of a pose, of a known plane's (ECC's lengths were 0.7 % off where the refinement's are 0.1 %:
// docs/VLM.md, step 9); the refinement itself is a Ceres problem.
//
//   FloorView a = PrepareFloorView(gray_a, mask_a, {}), b = PrepareFloorView(gray_b, mask_b, {});
//   auto fit = EstimateFloorBaseline(a, b, camera, T_B_A, n_A, 0.35, {});
//   if (fit) scale = fit->baseline_m / T_B_A.translation().norm();

#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "tenax/camera/pinhole_camera.h"
#include "tenax/common/result.h"
#include "tenax/geometry/se3.h"

namespace tenax {

struct FloorScaleOptions {
  int fine_width = 320;           // the images are aligned at this width and at half of it
  double blur_sigma_px = 1.0;     // Gaussian blur at each level (its own pixels)
  int erode_px = 2;               // the floor mask is eroded by this at the fine level (wall edges)
  int sample_stride = 2;          // every n-th floor pixel in x and y takes part
  double min_baseline_m = 0.005;  // the coarse search's range of lengths
  double max_baseline_m = 1.0;
  double coarse_step = 0.06;  // relative step of the coarse search (log spacing)
  double fine_step = 0.01;    // and of the fine one, over +-1.5 coarse steps about the best
  int min_pixels = 400;       // floor pixels of A that must land on B's floor (fine level)
  double min_zncc = 0.5;      // at the best length
  // The floor's image motion that the translation alone makes at the best length (median over the
  // floor pixels, full-resolution pixels): below this the length is not seen (a turn on the spot).
  double min_translation_flow_px = 6.0;
  // Every length beyond +-peak_width of the best must align the floors worse by this much ZNCC
  // (a repeated floor pattern matches at other lengths too; a flat curve, from too little floor
  // texture or too short a baseline, says nothing).
  double min_peak_margin = 0.03;
  double peak_width = 0.25;
  // Then the whole relative pose may be refined on the floors (rotation, translation and an affine
  // brightness change, Ceres over the fine level's samples), so that the map's rotation error does
  // not bias the length. The pair is refused when the refinement turns the rotation by more than
  // max_refine_rotation_deg or aligns the floors worse than the length alone did. Off by default:
  // its lengths are far better (0.1 % against 2-3 % with a map's poses), but in the front-end it
  // made replayed explorations worse (docs/BENCHMARKS.md, session 18).
  bool refine_pose = false;
  int refine_iterations = 10;
  int refine_sample_every = 4;  // of the fine level's floor samples
  double refine_huber = 10.0;   // grey levels
  double max_refine_rotation_deg = 1.0;
  // Or the coarse curve's planar_peaks highest local peaks are each refined as a planar motion of
  // the camera on its base (a turn about the floor's normal and a translation across it, 3
  // unknowns; the map's tilt error is dropped), coarse level then fine, and the best-aligned one
  // gives the length; the margin is then measured against the best other refined length beyond
  // +-peak_width. The planar motion may turn the map's rotation by max_planar_rotation_deg. On,
  // it takes the place of refine_pose.
  bool planar_refine = true;
  int planar_peaks = 3;
  double max_planar_rotation_deg = 2.0;
};

// One view's floor, prepared once for all the pairs it takes part in.
struct FloorView {
  cv::Mat coarse, fine;                       // CV_32F gray, blurred
  cv::Mat floor_coarse, floor_fine;           // CV_8U, 255 = floor (eroded)
  double coarse_factor = 0, fine_factor = 0;  // level pixels per full-resolution pixel
  bool empty() const { return fine.empty(); }
};

// Empty when the image or mask is empty or their sizes differ.
FloorView PrepareFloorView(const cv::Mat& gray, const cv::Mat& ground_mask, const FloorScaleOptions& o);

struct FloorBaseline {
  double baseline_m = 0;  // the length of t that aligns the floors
  double zncc = 0;        // at it
  double margin = 0;      // over the best length beyond +-peak_width (coarse search)
  double translation_flow_px = 0;
  int pixels = 0;  // floor pixels compared at the fine level
  // refine_pose or planar_refine: the refined relative pose (metric translation) and how far it
  // turned the map's.
  std::optional<SE3> T_B_A;
  double rotation_change_deg = 0;
};

// The metric length of T_B_A's translation (its direction is used, not its length), given the
// floor's unit normal n_A in camera A (pointing to the floor) and the camera's height above it
// (metres). An error says why no length was found (no floor overlap, no translation, no clear
// peak).
Result<FloorBaseline> EstimateFloorBaseline(const FloorView& a, const FloorView& b, const PinholeCamera& camera,
                                            const SE3& T_B_A, const Eigen::Vector3d& n_A, double height_m,
                                            const FloorScaleOptions& o);

// Floor tracking: the planar motion of the camera (a turn about the floor's normal n_A and a
// translation across it, metres) that best aligns A's floor with B's, refined from a guess on the
// coarse level and then the fine one (planar_refine's refinement, without a length search: the
// guess must be within a few pixels of the floor's motion, as a motion model's prediction from
// the frame before is). An error when the solver fails or fewer than min_pixels floor pixels of A
// land on B's floor; the caller judges the ZNCC.
struct FloorAlignment {
  SE3 T_B_A;
  double zncc = 0;
  int pixels = 0;
};
Result<FloorAlignment> AlignFloorPlanar(const FloorView& a, const FloorView& b, const PinholeCamera& camera,
                                        const SE3& T_B_A_guess, const Eigen::Vector3d& n_A, double height_m,
                                        const FloorScaleOptions& o);

}  // namespace tenax
