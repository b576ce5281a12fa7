#pragma once
// Records frames as a TUM RGB-D-style dataset that OpenTumDataset reads back unchanged:
//   rgb/NNNNNN.png + rgb.txt, groundtruth.txt (T_W_C), camera.yaml (ROS camera_info),
//   masks/NNNNNN.png + masks.txt (255 = ground), depth/NNNNNN.png + depth.txt (16-bit, 5000/m).
// Listings are rewritten atomically by Finish(); images are written as they come.

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "tenax/camera/pinhole_camera.h"
#include "tenax/common/result.h"
#include "tenax/geometry/trajectory.h"

namespace tenax {

class TumDatasetWriter {
 public:
  // Creates DIR/rgb (and masks/, depth/ when asked) and writes camera.yaml.
  static Result<TumDatasetWriter> Create(const std::filesystem::path& dir, const PinholeCamera& camera,
                                         bool with_masks, bool with_depth);

  // Adds one frame. `mask` and `depth_m` may be empty when the writer was created without them.
  Status Add(double t, const cv::Mat& bgr, const cv::Mat& mask, const cv::Mat& depth_m, const SE3& T_W_C);
  // Writes the listings and the ground truth.
  Status Finish();

  int frames() const { return frames_; }

 private:
  TumDatasetWriter() = default;
  std::filesystem::path dir_;
  bool with_masks_ = false;
  bool with_depth_ = false;
  int frames_ = 0;
  std::string rgb_list_, mask_list_, depth_list_;
  Trajectory gt_;
};

}  // namespace tenax
