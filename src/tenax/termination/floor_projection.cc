#include "tenax/termination/floor_projection.h"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "tenax/common/result.h"

namespace tenax {

FloorFrame EstimateFloorFrame(const std::vector<Sim3>& S_M_C, double min_turn_deg) {
  FloorFrame f;
  if (S_M_C.empty()) return f;
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const Sim3& S : S_M_C) up -= S.rotation() * Eigen::Vector3d::UnitY();  // image y points down
  if (up.norm() < 1e-9) up = Eigen::Vector3d::UnitZ();
  up.normalize();
  const Eigen::Quaterniond q0 = S_M_C.front().rotation();
  Eigen::Vector3d axis_sum = Eigen::Vector3d::Zero();
  const double min_turn = min_turn_deg * std::numbers::pi / 180.0;
  for (const Sim3& S : S_M_C) {
    const Eigen::AngleAxisd d(S.rotation() * q0.conjugate());  // turn from the first, in M
    if (d.angle() < min_turn) continue;
    Eigen::Vector3d a = d.axis();
    if (a.dot(up) < 0) a = -a;
    axis_sum += d.angle() * a;
  }
  f.from_turns = axis_sum.norm() > 1e-9;
  f.normal = f.from_turns ? axis_sum.normalized() : up;
  // Heading 0: the first camera's optical axis in the plane (its image-right axis if it looks
  // straight down or up).
  Eigen::Vector3d forward = q0 * Eigen::Vector3d::UnitZ();
  Eigen::Vector3d e1 = forward - forward.dot(f.normal) * f.normal;
  if (e1.norm() < 1e-6) {
    const Eigen::Vector3d right = q0 * Eigen::Vector3d::UnitX();
    e1 = right - right.dot(f.normal) * f.normal;
  }
  f.e1 = e1.normalized();
  f.e2 = f.normal.cross(f.e1);
  return f;
}

std::vector<PlanarKeyframe> ProjectToFloor(const std::vector<int>& ids, const std::vector<Sim3>& S_M_C,
                                           const FloorFrame& floor) {
  TENAX_CHECK(ids.size() == S_M_C.size(), "one id per keyframe pose");
  std::vector<PlanarKeyframe> out;
  out.reserve(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    PlanarKeyframe p;
    p.id = ids[i];
    const Eigen::Vector3d c = S_M_C[i].translation();
    p.x = c.dot(floor.e1);
    p.y = c.dot(floor.e2);
    const Eigen::Vector3d forward = S_M_C[i].rotation() * Eigen::Vector3d::UnitZ();
    p.heading = std::atan2(forward.dot(floor.e2), forward.dot(floor.e1));
    out.push_back(p);
  }
  return out;
}

}  // namespace tenax
