#pragma once
// One interface over every source of camera frames: recorded datasets (TUM RGB-D, EuRoC ASL,
// KITTI odometry, an image folder, a video file) and the live simulator (tenax/sim).
//
//   auto source = OpenDataset("tum:../shared/data/tum_fr3_cabinet58", std::nullopt);
//   if (!source) return source.error();
//   while (true) {
//     Result<std::optional<Frame>> next = (*source)->Next();
//     if (!next) return next.error();     // bad input: the message names the file and line
//     if (!*next) break;                  // end of the sequence
//     Process(**next);
//   }

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "tenax/camera/pinhole_camera.h"
#include "tenax/common/result.h"
#include "tenax/common/yaml_fields.h"
#include "tenax/geometry/se3.h"

namespace tenax {

struct Frame {
  int index = 0;     // 0, 1, 2 ... in the order delivered
  double t = 0.0;    // seconds, strictly increasing along a source
  cv::Mat image;     // 8-bit, 1 channel (gray) or 3 (BGR), at the calibration's size
  // The true pose of the camera (OpenCV axes) in the dataset's world frame, when known.
  std::optional<SE3> T_W_C;
  // True when the ground truth gives the position only (EuRoC leica0); the rotation is identity.
  bool gt_position_only = false;
  cv::Mat ground_mask;  // optional: 8-bit, 255 = ground, same size as image (simulator datasets)
  cv::Mat depth_m;      // optional: 32-bit float metres along the optical axis, 0 = unknown
  std::string source_name;  // where the image came from (a file path), for messages
};

// A sequence of frames. Not thread-safe: one consumer.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame; an empty optional at the end; an Error when the input is bad (the source is
  // then finished: later calls return the same error).
  virtual Result<std::optional<Frame>> Next() = 0;
  // The calibration. Its width/height are those of the images (filled from the first image when
  // the calibration file does not give them).
  virtual const PinholeCamera& camera() const = 0;
  // Number of frames when known in advance, else -1.
  virtual int size() const { return -1; }
  // A one-line description ("tum: DIR (58 frames, ground truth)").
  virtual std::string Describe() const = 0;
};

// Options shared by the dataset readers.
struct DatasetOptions {
  // Ground-truth poses are interpolated on SE(3) between neighbours at most this far apart (s);
  // frames outside the ground truth's time span get no pose (they are not an error).
  double gt_max_gap_s = 0.25;
  // Image folders without a times file, and videos without timestamps, are spaced at this rate.
  double default_fps = 30.0;
  // Read the optional masks/ and depth/ of simulator datasets (TUM layout).
  bool read_masks = true;
  bool read_depth = false;
};

// Fills `options` from a YAML view (keys: gt_max_gap_s, default_fps, read_masks, read_depth).
void ReadDatasetOptions(YamlFields& fields, DatasetOptions* options);

// Opens "tum:DIR", "euroc:DIR", "kitti:DIR", "images:DIR" or "video:FILE"; a bare DIR is read with
// the kind named in DIR/FORMAT. Without `camera_file` the calibration is looked up in the dataset:
// DIR/camera.yaml, KITTI DIR/calib.txt, EuRoC DIR/mav0/cam0/sensor.yaml, FILE's folder/camera.yaml.
Result<std::unique_ptr<FrameSource>> OpenDataset(const std::string& spec,
                                                 const std::optional<std::filesystem::path>& camera_file,
                                                 const DatasetOptions& options = {});

// The folder (or video file) a dataset spec names: "tum:DIR" -> DIR, a bare DIR -> DIR.
std::filesystem::path DatasetLocation(const std::string& spec);

}  // namespace tenax
