#pragma once
// The monocular map the front-end builds: keyframes (pose T_C_W, ORB features, the map points
// they observe) and map points (position in the map frame W, observations; their descriptors are
// those of the keyframes' features that see them).
// Owned by one thread at a time (the front-end; the back-end later takes snapshots).

#include <map>
#include <optional>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "tenax/geometry/se3.h"
#include "tenax/vlm/features.h"

namespace tenax {

struct PointObservation {
  int keyframe = -1;
  Eigen::Vector2d x;  // normalized image coordinates (undistorted, z = 1)
};

struct MapPoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  // The pyramid level of the corner the point was made from, and its distance from that camera:
  // other keyframes describe the point at the level its distance predicts (as ORB-SLAM's
  // PredictScale), so that its descriptors stay comparable.
  int octave = 0;
  double reference_distance = 0.0;
  std::vector<PointObservation> observations;
  int ground_votes = 0;  // observations whose pixel the ground mask called floor
  // Placed on the floor plane from one view (floor_points.h), not triangulated: its place assumes
  // the map's scale, so it says nothing about it.
  bool placed_on_floor = false;
  bool bad = false;
};

struct Keyframe {
  int id = -1;
  int frame_index = -1;
  double t = 0.0;
  // The front-end's count of times tracking resumed in a map after failing, when the keyframe was
  // made: keyframes of one count are joined by tracked motion, of two by a relocalisation (the
  // robot may have been carried between them).
  int tracking_run = 0;
  SE3 T_C_W;
  Features features;
  std::vector<int> point_of_feature;  // per keypoint: the map point it sees, or -1
  std::vector<int> points;            // every map point observed from this keyframe
};

class Map {
 public:
  int AddKeyframe(Keyframe keyframe);  // assigns and returns the id
  int AddPoint(MapPoint point);        // returns the id
  void AddObservation(int point, int keyframe, const Eigen::Vector2d& x);
  // Removes one observation; a point left with fewer than two becomes bad.
  void RemoveObservation(int point, int keyframe);

  Keyframe* keyframe(int id);
  const Keyframe* keyframe(int id) const;
  MapPoint* point(int id);
  const MapPoint* point(int id) const;
  const std::map<int, Keyframe>& keyframes() const { return keyframes_; }
  const std::unordered_map<int, MapPoint>& points() const { return points_; }
  int last_keyframe() const { return keyframes_.empty() ? -1 : keyframes_.rbegin()->first; }
  // The ids of the latest n keyframes (at most), newest first.
  std::vector<int> LatestKeyframes(int n) const;
  int good_points() const;

  // Keyframes sharing at least `min_shared` points with `id`, most shared first.
  std::vector<int> Covisible(int id, int min_shared) const;
  // Multiplies all positions (points, keyframe centres) by s about the origin: a change of units.
  void Scale(double s);
  void Clear();

 private:
  std::map<int, Keyframe> keyframes_;
  std::unordered_map<int, MapPoint> points_;
  int next_keyframe_ = 0, next_point_ = 0;
};

}  // namespace tenax
