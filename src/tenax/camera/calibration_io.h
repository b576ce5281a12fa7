#pragma once
// Reading camera calibrations in the formats robotics datasets ship, and writing ROS camera_info.

#include <filesystem>
#include <optional>

#include "tenax/camera/pinhole_camera.h"
#include "tenax/common/result.h"
#include "tenax/geometry/se3.h"

namespace tenax {

// The camera of a calibration file and, when the file says, the camera's pose on the body.
struct Calibration {
  PinholeCamera camera;
  std::optional<SE3> T_B_C;  // camera in the body frame (EuRoC T_BS); empty when not given
};

// ROS camera_info YAML (image_width, image_height, camera_matrix, distortion_model plumb_bob,
// distortion_coefficients).
Result<Calibration> ReadRosCameraInfo(const std::filesystem::path& path);
// ORB-SLAM2/3 settings (OpenCV FileStorage: Camera.fx ... Camera.k1 ..., or Camera1.fx ...).
Result<Calibration> ReadOrbSlamSettings(const std::filesystem::path& path);
// EuRoC ASL sensor.yaml (intrinsics, resolution, radial-tangential distortion, T_BS).
Result<Calibration> ReadEurocSensorYaml(const std::filesystem::path& path);
// KITTI odometry calib.txt: the projection matrix of camera `index` ("P0: ..."). The image size is
// not in the file, so width and height are 0.
Result<Calibration> ReadKittiCalib(const std::filesystem::path& path, int index = 0);
// One line "fx fy cx cy [k1 k2 p1 p2 [k3]]" (the Event Camera Dataset's calib.txt). No image size.
Result<Calibration> ReadPlainCalib(const std::filesystem::path& path);

// Reads any of the above, choosing the reader from the file's contents. The error names the file
// and, for a file of no known format, lists the formats tried.
Result<Calibration> ReadCalibration(const std::filesystem::path& path);

// Writes a ROS camera_info YAML atomically.
Status WriteRosCameraInfo(const std::filesystem::path& path, const PinholeCamera& camera,
                          const std::string& camera_name);

}  // namespace tenax
