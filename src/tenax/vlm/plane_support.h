#pragma once
// How many of a set of 3-D points lie off the plane that holds the most of them. A relocalised
// pose whose inliers all lie on one plane rests on that plane's texture alone, and a periodic
// texture (floor tiles and their grout, a striped wall) fits that pose shifted by a period or
// turned by its symmetry (90°, 180°) just as well; points off the plane break the symmetry.
//
//   if (PointsOffDominantPlane(inlier_points, 0.03 * median_depth) < 6) Refuse();

#include <vector>

#include <Eigen/Core>

namespace tenax {

// RANSAC over point triples (`iterations`, deterministic): the plane with the most points within
// `band` of it; returns how many are farther. Fewer than 4 points: 0.
int PointsOffDominantPlane(const std::vector<Eigen::Vector3d>& points, double band, int iterations = 200);

}  // namespace tenax
