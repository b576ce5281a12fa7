#pragma once
// TUM trajectories: one pose a line, "timestamp tx ty tz qx qy qz qw", '#' starts a comment.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tenax/common/result.h"
#include "tenax/geometry/se3.h"

namespace tenax {

struct StampedPose {
  double t = 0.0;  // seconds
  SE3 T_W_X;       // the tracked frame X (a camera, a body) in the world frame W
};

using Trajectory = std::vector<StampedPose>;

// Reads a TUM trajectory. Errors name the file and line: a missing file, a line without 8 numbers,
// a quaternion of (near) zero norm, a timestamp not after the previous one.
Result<Trajectory> ReadTumTrajectory(const std::filesystem::path& path);

// Writes a TUM trajectory atomically (9 decimals for time, full precision for the pose).
Status WriteTumTrajectory(const std::filesystem::path& path, const Trajectory& trajectory);

// The TUM text of one pose, without the newline.
std::string FormatTumLine(double t, const SE3& T_W_X);

// The pose at time t, interpolated on SE(3) between the two poses around it; empty when t is
// outside [front().t - tolerance, back().t + tolerance] or the gap is longer than max_gap.
std::optional<SE3> PoseAt(const Trajectory& trajectory, double t, double max_gap, double tolerance = 0.0);

}  // namespace tenax
