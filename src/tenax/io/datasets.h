#pragma once
// The dataset readers behind OpenDataset (frame_source.h), one per format, for callers that know
// the format. Each takes the dataset's folder (or file) and a calibration, and validates the
// listing up front: missing files, malformed lines and non-monotonic timestamps are errors that
// name the file and the line.

#include "tenax/io/frame_source.h"

namespace tenax {

// TUM RGB-D: rgb.txt ("t path" lines) and, when present, groundtruth.txt (T_W_C, associated by
// time), masks.txt and depth.txt (simulator datasets).
Result<std::unique_ptr<FrameSource>> OpenTumDataset(const std::filesystem::path& dir, const PinholeCamera& camera,
                                                    const std::string& calibration_name, const DatasetOptions& options);
// EuRoC ASL: mav0/cam0/data.csv and data/, ground truth from mav0/state_groundtruth_estimate0
// (body pose, composed with T_B_C) or else mav0/leica0 (position only).
Result<std::unique_ptr<FrameSource>> OpenEurocDataset(const std::filesystem::path& dir, const PinholeCamera& camera,
                                                      const std::optional<SE3>& T_B_C,
                                                      const std::string& calibration_name,
                                                      const DatasetOptions& options);
// KITTI odometry: image_0/NNNNNN.png, times.txt, and poses.txt (or DIR/../poses/XX.txt) when present.
Result<std::unique_ptr<FrameSource>> OpenKittiDataset(const std::filesystem::path& dir, const PinholeCamera& camera,
                                                      const std::string& calibration_name,
                                                      const DatasetOptions& options);
// A folder of images in name order; times from DIR/times.txt or DIR/timestamps.txt (one number a
// line, one line an image) or else index / default_fps.
Result<std::unique_ptr<FrameSource>> OpenImageFolder(const std::filesystem::path& dir, const PinholeCamera& camera,
                                                     const std::string& calibration_name,
                                                     const DatasetOptions& options);
// A video file read with OpenCV (FFmpeg backend); times from the container or index / fps.
Result<std::unique_ptr<FrameSource>> OpenVideo(const std::filesystem::path& file, const PinholeCamera& camera,
                                               const std::string& calibration_name, const DatasetOptions& options);

}  // namespace tenax
