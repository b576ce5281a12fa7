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

// Only the points off the plane on the side of `viewpoint` (the camera that saw them). Structure
// off a plane the camera sees stands between the plane and the camera (a point behind the floor
// or a wall could not be seen through it); points behind it are the plane's own, misplaced by
// triangulation noise. Of matches that all lie on a floor, 2-6 fall beyond a 3 % band on either
// side; counted one-sided, far fewer.
int PointsInFrontOfDominantPlane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& viewpoint,
                                 double band, int iterations = 200);

}  // namespace tenax
