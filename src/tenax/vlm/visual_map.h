#pragma once
// A finished visual map as plain data: what map.tnx holds (map_file.h) and what the relocalizer
// (relocalizer.h) searches. Made by BackEnd::ExportMap().
//
// Each keyframe and point belongs to one submap and is expressed in that submap's frame M (and
// units: metres when the map is metric). A keyframe keeps its ORB features and, per feature, the
// map point it sees (fused points resolved to the surviving id), so that an image can be
// matched against it without the images themselves.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "tenax/camera/pinhole_camera.h"
#include "tenax/geometry/se3.h"
#include "tenax/vlm/pose_graph.h"

namespace tenax {

struct VisualMapKeyframe {
  int id = -1;
  int submap = 0;
  double t = 0.0;
  Sim3 S_M_K;  // camera → submap
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;                // CV_8U, one 32-byte row per keypoint
  std::vector<int> point_of_feature;  // per keypoint: a VisualMapPoint id, or -1
  std::optional<SE3> T_W_C_truth;     // the ground-truth pose, when the run had one
};

struct VisualMapPoint {
  int id = -1;
  int submap = 0;
  Eigen::Vector3d p_M = Eigen::Vector3d::Zero();
};

struct VisualMapEdge {
  int i = -1, j = -1;  // keyframe ids: S_i_j maps points of j into i
  bool loop = false;
  bool switched_off = false;  // loops: its switch turned it off in the last optimisation
  Sim3 S_i_j;
  Matrix7d information = Matrix7d::Identity();
};

struct VisualMap {
  PinholeCamera camera;
  std::uint32_t vocabulary_checksum = 0;  // the vocabulary's identity (Vocabulary::checksum())
  int vocabulary_words = 0;
  bool metric = false;
  std::vector<int> submaps;  // ids of the submaps holding keyframes
  std::vector<VisualMapKeyframe> keyframes;
  std::vector<VisualMapPoint> points;
  std::vector<VisualMapEdge> edges;
};

}  // namespace tenax
