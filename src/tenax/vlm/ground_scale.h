#pragma once
// Metric scale for a monocular map from the known height of the camera above a flat floor: fit a
// plane (RANSAC, then least squares on its inliers) to map points that the ground mask called
// floor, and compare the keyframe centres' distance to it with the known height.
//
//   auto s = EstimateGroundScale(ground_points_W, keyframe_centres_W, 0.35);
//   if (s) map.Scale(s->scale);

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "tenax/common/result.h"

namespace tenax {

struct GroundScale {
  double scale = 1.0;             // multiply map positions by this to make them metric
  double height_map = 0.0;        // median camera height above the plane, map units
  Eigen::Vector4d plane{0, 0, 1, 0};  // n (unit) and d: n.p + d = 0, map frame
  int inliers = 0;
};

// Needs at least `min_points` floor points of which 60 % fit one plane within 2 % of the median
// camera height, and keyframe centres all on one side of it.
Result<GroundScale> EstimateGroundScale(const std::vector<Eigen::Vector3d>& ground_points_W,
                                        const std::vector<Eigen::Vector3d>& camera_centres_W, double camera_height_m,
                                        int min_points = 40, uint64_t seed = 1);

// Whether a metric map's scale check may apply the correction it measured. Once the segment's
// scale is confirmed, a correction beyond max_correction (or below its inverse) is refused as a
// wrong plane — unless the check before was refused for one within `tolerance` of it (a
// collapsed scale asks for the same again; a wrong plane does not come back the same).
bool MayApplyScaleCorrection(double correction, bool scale_confirmed, std::optional<double> refused_before,
                             double max_correction, double tolerance);

}  // namespace tenax
