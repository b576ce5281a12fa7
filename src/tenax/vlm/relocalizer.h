#pragma once
// Kidnapped relocalisation: an independent image, no prior pose, located in a saved map.
//
//   auto r = Relocalizer::Create(LoadVisualMap("map.tnx").value(), vocabulary, RelocalizerOptions{});
//   RelocalizationResult q = r->Locate(gray);   // q.S_M_C: the camera in submap q.submap
//
// Place recognition (bag of words over the query's ORB features, the map's keyframes in an
// inverted index) proposes the most similar keyframes; each is verified as a loop constraint is
// (constraint_builder.h) against the keyframe's local map — its 3-D points and those of its most
// covisible keyframes: 2-D features of the query matched by descriptor to them, PnP RANSAC, then
// every point projected with that pose and matched again, PnP, and Ceres motion-only refinement
// — the map itself never moves. When the map's keyframes moved as a ground robot's camera does,
// the seed pose comes from the ground-robot prior instead (planar_pose.h, see the options). The
// candidate with the most inliers wins, unless another one
// verifies a different pose almost as well (the place is ambiguous: the query is refused);
// candidates whose inliers lie on one plane give way to those whose inliers do not.
// Locate is const and may be called from several threads at once.

#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include <opencv2/core.hpp>

#include "tenax/common/result.h"
#include "tenax/vlm/constraint_builder.h"
#include "tenax/vlm/features.h"
#include "tenax/vlm/keyframe_database.h"
#include "tenax/vlm/planar_pose.h"
#include "tenax/vlm/visual_map.h"
#include "tenax/vlm/vocabulary.h"

namespace tenax {

struct RelocalizerOptions {
  RelocalizerOptions();
  int candidates = 10;  // keyframes place recognition proposes
  FeatureOptions features;
  // The verification (min_inliers: verified). The seed stage is looser than a loop's (10 PnP
  // inliers of 12 matches): a query may be a metre and 30° from the nearest keyframe, and the
  // second stage (matches by projection) must still find min_inliers.
  ConstraintOptions constraints;
  ContrastStretch stretch;  // dim queries: contrast stretched for ORB, as the front-end's frames
  int covisible_keyframes = 5;  // whose points join each candidate's (its local map; 0: none)
  bool every_observation = true;  // a local-map point brings the descriptor of each keyframe that sees it
  // Perceptual aliasing (repeated texture, a symmetric room): when another candidate verifies a
  // different pose (rotation or translation beyond these, translation as a fraction of the
  // winner's median scene depth) with at least this share of the winner's inliers, the query is
  // ambiguous and not localised. 0: off.
  double ambiguity_inlier_ratio = 0.8;
  double ambiguity_rotation_deg = 15.0;
  double ambiguity_translation = 0.25;
  // The ground-robot prior (planar_pose.h), used when the map's keyframes moved as a ground
  // robot does (turns about one axis, no climbing): each candidate is verified from a seed pose
  // found by two-point RANSAC over the heading and the position on the floor, on descriptor
  // matches without the ratio test (each query feature's `planar_neighbours` nearest map points
  // within the constraints' max_descriptor_distance) — repeated textures make the ratio test
  // throw away most true matches. The verified pose must then be level with the keyframe's
  // (tilt, and height as a fraction of the keyframe's median scene depth), which also refuses
  // wrong poses that the 6-DoF verification accepts.
  // planar_min_inliers: the verification's matches by projection and PnP inliers under the
  // prior, below the 6-DoF path's constraints.min_inliers: 20 gave the most correct poses at a
  // precision of 0.73 in the lab world, 15 one more at 0.49 (docs/BENCHMARKS.md).
  bool ground_robot_prior = true;
  int planar_neighbours = 2;
  int planar_min_inliers = 20;
  PlanarPoseOptions planar_pose;
  double max_tilt_deg = 5.0;
  double max_height = 0.1;
  // Periodic floors and walls (plane_support.h): a verified pose needs at least
  // min_off_plane_inliers inliers farther than plane_band × the keyframe's median scene depth
  // from the plane that holds most of them. 0: off, the default: at 4, success near the map went
  // 0.38 -> 0.27 in the lab world (precision 0.56 -> 1.00), 0.11 -> 0.24 in the default world and
  // 0.08 -> 0 in a generated world whose right poses rest on its carpet alone (docs/BENCHMARKS.md).
  int min_off_plane_inliers = 0;
  // The softer use of the same count: when some verified candidate has prefer_off_plane_inliers
  // off its plane, candidates with fewer are set aside — they neither win nor make the winner
  // ambiguous — and when none has, all compete as before. 0: off. At 4 the default world's
  // success near the map went 0.11 -> 0.24 (7 of the 8 gained had been refused as ambiguous), lab
  // and a generated world stayed as they were (0.38, 0.08), and no precision fell.
  int prefer_off_plane_inliers = 4;
  double plane_band = 0.03;
  bool Check(std::string* why) const;
};

struct RelocalizationResult {
  bool localized = false;
  std::string reason;  // why not, or which keyframe and how many inliers
  int submap = -1, keyframe = -1;
  int inliers = 0;
  int candidates = 0;  // keyframes place recognition proposed
  struct Tried {
    int keyframe = -1;
    double score = 0.0;  // place recognition's
    int matches = 0, inliers = 0;
    std::string reason;  // the verification's, when it failed
    int off_plane = -1;  // verified inliers off their dominant plane (-1: not verified)
    Sim3 S_M_C;          // the pose it verified (off_plane >= 0), in the keyframe's submap
    int submap = -1;
    int projected = 0;     // local-map observations the verified pose put in the image
    double rmse_px = 0.0;  // the verified pose's reprojection error over its inliers
  };
  std::vector<Tried> tried;  // each candidate, in place recognition's order
  int off_plane = -1;        // the winner's inliers off their dominant plane
  Sim3 S_M_C;                // the query camera → its submap's frame (the submap's units)
  // Refused as ambiguous: the winner's pose and the rival's that disagreed with it (both in
  // `submap`), for diagnosis — was the refusal needed, or was one of them right?
  std::vector<Sim3> ambiguous_S_M_C;
  double ms = 0.0;
};

class Relocalizer {
 public:
  // Fails when the vocabulary is not the one the map was built with (its checksum differs).
  static Result<std::unique_ptr<Relocalizer>> Create(VisualMap map, std::shared_ptr<const Vocabulary> vocabulary,
                                                     RelocalizerOptions options);
  RelocalizationResult Locate(const cv::Mat& gray) const;
  // The same verification against the given keyframes (ids; unknown ones skipped) instead of
  // place recognition's proposals: relocalisation with a prior (the keyframes near a rough
  // pose), or a diagnosis of whether a failure is recognition's or verification's.
  RelocalizationResult LocateAmong(const cv::Mat& gray, const std::vector<int>& keyframes) const;
  const VisualMap& map() const { return map_; }
  // The camera's up direction the map's keyframes show, and whether they moved as a ground robot.
  const CameraUp& camera_up() const { return up_; }
  bool uses_ground_robot_prior() const { return o_.ground_robot_prior && up_.planar; }

 private:
  Relocalizer(VisualMap map, std::shared_ptr<const Vocabulary> vocabulary, RelocalizerOptions options);
  KeyframeView LocalMap(size_t keyframe_index) const;
  RelocalizationResult Verify(const cv::Mat& gray, const std::vector<int>* keyframes) const;  // null: recognition
  Constraint VerifyPlanar(const KeyframeView& query, const std::vector<Eigen::Vector2d>& x_query,
                          const KeyframeView& local, size_t keyframe_index) const;

  VisualMap map_;
  std::shared_ptr<const Vocabulary> vocabulary_;
  RelocalizerOptions o_;
  KeyframeDatabase database_;
  std::vector<KeyframeView> views_;             // per map keyframe (same order), points in its camera frame
  std::unordered_map<int, size_t> index_;       // keyframe id -> position
  std::vector<std::vector<size_t>> covisible_;  // per keyframe: its most covisible keyframes
  std::vector<double> median_depth_;            // per keyframe: of its points, in its units
  CameraUp up_;
};

}  // namespace tenax
