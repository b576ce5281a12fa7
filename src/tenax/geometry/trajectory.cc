#include "tenax/geometry/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "tenax/common/atomic_file.h"
#include "tenax/common/text_lines.h"

namespace tenax {

Result<Trajectory> ReadTumTrajectory(const std::filesystem::path& path) {
  Trajectory out;
  const Status status = ForEachDataLine(path, [&](const std::string& line, const std::string& where) -> Status {
    std::istringstream fields(line);
    double v[8];
    int n = 0;
    while (n < 8 && fields >> v[n]) ++n;
    std::string rest;
    if (n < 8 || (fields >> rest)) {
      return Error{where + ": expected 8 numbers 'timestamp tx ty tz qx qy qz qw', got '" + line + "'"};
    }
    for (double x : v) {
      if (!std::isfinite(x)) return Error{where + ": non-finite value in '" + line + "'"};
    }
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 0.1) return Error{where + ": quaternion norm " + std::to_string(q.norm()) + " is not 1"};
    if (!out.empty() && v[0] <= out.back().t) {
      return Error{where + ": timestamp " + std::to_string(v[0]) + " is not after the previous one (" +
                   std::to_string(out.back().t) + ")"};
    }
    out.push_back({v[0], SE3(q, Eigen::Vector3d(v[1], v[2], v[3]))});
    return Status::Ok();
  });
  if (!status) {
    if (status.error().message.find("cannot open file") != std::string::npos) {
      return Error{path.string() + ": cannot open trajectory file"};
    }
    return status.error();
  }
  return out;
}

std::string FormatTumLine(double t, const SE3& T) {
  const Eigen::Quaterniond& q = T.rotation();
  const Eigen::Vector3d& p = T.translation();
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.9f %.9g %.9g %.9g %.9g %.9g %.9g %.9g", t, p.x(), p.y(), p.z(), q.x(), q.y(),
                q.z(), q.w());
  return buf;
}

Status WriteTumTrajectory(const std::filesystem::path& path, const Trajectory& trajectory) {
  std::string text = "# timestamp tx ty tz qx qy qz qw\n";
  for (const auto& p : trajectory) text += FormatTumLine(p.t, p.T_W_X) + "\n";
  return WriteFileAtomically(path, text);
}

std::optional<SE3> PoseAt(const Trajectory& trajectory, double t, double max_gap, double tolerance) {
  if (trajectory.empty()) return std::nullopt;
  if (t < trajectory.front().t - tolerance || t > trajectory.back().t + tolerance) return std::nullopt;
  if (t <= trajectory.front().t) return trajectory.front().T_W_X;
  if (t >= trajectory.back().t) return trajectory.back().T_W_X;
  const auto after = std::lower_bound(trajectory.begin(), trajectory.end(), t,
                                      [](const StampedPose& p, double time) { return p.t < time; });
  if (after->t - t < 1e-9) return after->T_W_X;  // an exact match needs no neighbour
  const auto before = after - 1;
  if (after->t - before->t > max_gap) return std::nullopt;
  const double s = (t - before->t) / (after->t - before->t);
  return Interpolate(before->T_W_X, after->T_W_X, s);
}

}  // namespace tenax
