#include "tenax/vlm/two_view.h"

#include "tenax/vlm/bundle_adjustment.h"
#include "tenax/vlm/pure_rotation.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace tenax {

Eigen::Vector3d TriangulateDlt(const SE3& T_C0_W, const SE3& T_C1_W, const Eigen::Vector2d& x0,
                               const Eigen::Vector2d& x1) {
  const Eigen::Matrix<double, 3, 4> P0 = T_C0_W.Matrix().topRows<3>(), P1 = T_C1_W.Matrix().topRows<3>();
  Eigen::Matrix4d A;
  A.row(0) = x0.x() * P0.row(2) - P0.row(0);
  A.row(1) = x0.y() * P0.row(2) - P0.row(1);
  A.row(2) = x1.x() * P1.row(2) - P1.row(0);
  A.row(3) = x1.y() * P1.row(2) - P1.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d X = svd.matrixV().col(3);
  if (std::abs(X.w()) < 1e-12) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  return X.head<3>() / X.w();
}

double ParallaxRad(const Eigen::Vector3d& p_W, const Eigen::Vector3d& c0_W, const Eigen::Vector3d& c1_W) {
  const Eigen::Vector3d a = (p_W - c0_W).normalized(), b = (p_W - c1_W).normalized();
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

namespace {

struct Candidate {
  SE3 T_C1_C0;
  std::vector<Eigen::Vector3d> points;
  std::vector<bool> good;
  int count = 0;
  double median_parallax = 0.0;
};

// Triangulates the inlier pairs for one relative pose and checks each point.
Candidate CheckPose(const SE3& T_C1_C0, const std::vector<Eigen::Vector2d>& x0, const std::vector<Eigen::Vector2d>& x1,
                    const std::vector<uint8_t>& inlier, const TwoViewOptions& o) {
  Candidate c;
  c.T_C1_C0 = T_C1_C0;
  c.points.assign(x0.size(), Eigen::Vector3d::Zero());
  c.good.assign(x0.size(), false);
  const Eigen::Vector3d c1 = T_C1_C0.Inverse().translation();
  const double max_err = o.max_reprojection_px / o.focal_px;
  std::vector<double> parallax;
  for (size_t i = 0; i < x0.size(); ++i) {
    if (!inlier[i]) continue;
    const Eigen::Vector3d p = TriangulateDlt(SE3(), T_C1_C0, x0[i], x1[i]);
    if (!p.allFinite() || p.z() <= 0) continue;
    const Eigen::Vector3d q = T_C1_C0 * p;
    if (q.z() <= 0) continue;
    if ((p.head<2>() / p.z() - x0[i]).norm() > max_err || (q.head<2>() / q.z() - x1[i]).norm() > max_err) continue;
    const double par = ParallaxRad(p, Eigen::Vector3d::Zero(), c1);
    c.points[i] = p;
    c.good[i] = true;
    ++c.count;
    parallax.push_back(par);
  }
  if (!parallax.empty()) {
    std::nth_element(parallax.begin(), parallax.begin() + parallax.size() / 2, parallax.end());
    c.median_parallax = parallax[parallax.size() / 2];
  }
  return c;
}

SE3 FromCv(const cv::Mat& R, const cv::Mat& t) {
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(t, te);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Re;
  T.topRightCorner<3, 1>() = te.normalized();
  return SE3::FromMatrix(T);
}

// Torr's GRIC (Geometric Robust Information Criterion, 1998) for a relation of dimension d with k
// parameters over n pairs of 2-D points (data dimension r = 4): the residuals squared over the
// noise's variance, each capped at lambda3 (r - d) (an outlier costs that much), plus
// lambda1 d n + lambda2 k with Torr's lambda1 = ln r, lambda2 = ln(r n), lambda3 = 2. Written by
// hand: no library has it, and it is a sum.
double Gric(const std::vector<double>& squared_px, double sigma_px, int d, int k) {
  const double r = 4.0, n = static_cast<double>(squared_px.size());
  const double cap = 2.0 * (r - d);
  double sum = 0.0;
  for (const double e2 : squared_px) sum += std::min(e2 / (sigma_px * sigma_px), cap);
  return sum + std::log(r) * d * n + std::log(r * n) * k;
}

// Squared distances in pixels (at focal_px) of each pair to a model's variety, GRIC's residual:
// for a homography x1 ~ H x0 (a rotation is one) half the squared transfer error into the second
// view — to first order for a map near a rotation, as both images' noise lies in that error — and
// for an essential matrix the Sampson distance.
std::vector<double> TransferErrors(const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& x0,
                                   const std::vector<Eigen::Vector2d>& x1, double focal_px) {
  std::vector<double> e2(x0.size());
  for (size_t i = 0; i < x0.size(); ++i) {
    const Eigen::Vector3d p = H * x0[i].homogeneous();
    e2[i] = std::abs(p.z()) < 1e-12 ? 1e12 : 0.5 * (p.hnormalized() - x1[i]).squaredNorm() * focal_px * focal_px;
  }
  return e2;
}
std::vector<double> SampsonErrors(const Eigen::Matrix3d& E, const std::vector<Eigen::Vector2d>& x0,
                                  const std::vector<Eigen::Vector2d>& x1, double focal_px) {
  std::vector<double> e2(x0.size());
  for (size_t i = 0; i < x0.size(); ++i) {
    const Eigen::Vector3d a = x0[i].homogeneous(), b = x1[i].homogeneous();
    const Eigen::Vector3d Ea = E * a, Etb = E.transpose() * b;
    const double num = b.dot(Ea);
    const double den = Ea.head<2>().squaredNorm() + Etb.head<2>().squaredNorm();
    e2[i] = den < 1e-24 ? 1e12 : num * num / den * focal_px * focal_px;
  }
  return e2;
}

}  // namespace

Result<TwoViewResult> InitializeTwoView(const std::vector<Eigen::Vector2d>& x0, const std::vector<Eigen::Vector2d>& x1,
                                        const TwoViewOptions& o) {
  if (x0.size() != x1.size()) return Error{"two-view: point lists differ in size"};
  if (static_cast<int>(x0.size()) < std::max(8, o.min_points)) {
    return Error{"two-view: " + std::to_string(x0.size()) + " matches, need " + std::to_string(o.min_points)};
  }
  std::vector<cv::Point2d> p0(x0.size()), p1(x1.size());
  for (size_t i = 0; i < x0.size(); ++i) {
    p0[i] = {x0[i].x(), x0[i].y()};
    p1[i] = {x1[i].x(), x1[i].y()};
  }
  const double thr = o.ransac_threshold_px / o.focal_px;
  std::vector<uint8_t> in_e, in_h;
  const cv::Mat E = cv::findEssentialMat(p0, p1, 1.0, cv::Point2d(0, 0), cv::RANSAC, 0.999, thr, in_e);
  // The homography's error is a 2-D transfer error carrying both images' noise, the essential
  // matrix's a 1-D point-to-line distance: the same noise needs a threshold sqrt(2 * 5.99 / 3.84)
  // times larger for H (the chi-square 95 % bounds for 2 and 1 degrees of freedom, as ORB-SLAM).
  const cv::Mat H = cv::findHomography(p0, p1, cv::RANSAC, thr * std::sqrt(2.0 * 5.99 / 3.84), in_h, 2000, 0.999);
  TwoViewResult r;
  r.inliers_e = E.empty() ? 0 : cv::countNonZero(in_e);
  r.inliers_h = H.empty() ? 0 : cv::countNonZero(in_h);
  if (r.inliers_e + r.inliers_h == 0) return Error{"two-view: neither a homography nor an essential matrix fits"};
  const bool use_h = r.inliers_h >= o.homography_ratio * (r.inliers_h + r.inliers_e) && !H.empty();
  if (o.refuse_pure_rotation && !H.empty() && !E.empty()) {
    std::vector<Eigen::Vector3d> b0, b1;
    for (size_t i = 0; i < x0.size(); ++i) {
      b0.push_back(x0[i].homogeneous());
      b1.push_back(x1[i].homogeneous());
    }
    PureRotationOptions po;
    po.threshold_rad = thr * std::sqrt(2.0 * 5.99 / 3.84);  // the homography's (a 2-D transfer error too)
    po.min_inlier_share = 0.0;
    po.min_inliers = 0;
    const PureRotation turn = FitPureRotation(b0, b1, po);
    Eigen::Matrix3d H_e, E_e;
    cv::cv2eigen(H, H_e);
    cv::cv2eigen(E.rowRange(0, 3), E_e);  // the first of the solutions findEssentialMat may stack
    // The tracks' noise as the RANSAC thresholds assume it: the essential matrix's is its 1-D
    // residual's 95 % bound, 1.96 sigma. (Estimated from the essential matrix's residuals instead,
    // as Torr does, the turn of FrontEnd.AFastTurnAboutTheCameraBeginsNoMap began a map again —
    // presumably because an essential matrix fits a pure rotation's pairs with a free baseline
    // direction, so that its residuals understate the noise.)
    const double sigma_px = o.ransac_threshold_px / 1.96;
    r.gric_h = Gric(TransferErrors(H_e, x0, x1, o.focal_px), sigma_px, 2, 8);
    r.gric_e = Gric(SampsonErrors(E_e, x0, x1, o.focal_px), sigma_px, 3, 5);
    r.gric_rotation = Gric(TransferErrors(turn.R_C_R.toRotationMatrix(), x0, x1, o.focal_px), sigma_px, 2, 3);
    // The model chosen to initialise must explain the pairs better than a rotation does. (An
    // essential matrix fits a pure rotation's pairs exactly with any baseline, and its 1-D residual
    // is the smaller, so against a model it was not chosen over it would decide on noise.)
    if (r.gric_rotation < (use_h ? r.gric_h : r.gric_e)) {
      return Error{
          cv::format("two-view: a pure rotation explains the pairs better than the %s (GRIC %.0f against "
                     "%.0f): no parallax",
                     use_h ? "homography" : "essential matrix", r.gric_rotation, use_h ? r.gric_h : r.gric_e)};
    }
  }

  std::vector<Candidate> candidates;
  if (use_h) {
    std::vector<cv::Mat> Rs, ts, ns;
    cv::decomposeHomographyMat(H, cv::Mat::eye(3, 3, CV_64F), Rs, ts, ns);
    for (size_t k = 0; k < Rs.size(); ++k) {
      if (cv::norm(ts[k]) < 1e-9) continue;  // pure rotation: no baseline
      candidates.push_back(CheckPose(FromCv(Rs[k], ts[k]), x0, x1, in_h, o));
    }
  } else if (!E.empty()) {
    // cv::recoverPose does the four-fold cheirality test; E may hold several stacked solutions.
    for (int k = 0; k + 3 <= E.rows; k += 3) {
      cv::Mat R, t;
      std::vector<uint8_t> mask = in_e;
      cv::recoverPose(E.rowRange(k, k + 3), p0, p1, R, t, 1.0, cv::Point2d(0, 0), mask);
      candidates.push_back(CheckPose(FromCv(R, t), x0, x1, in_e, o));
    }
  }
  if (candidates.empty()) return Error{"two-view: no pose with a baseline"};
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) { return a.count > b.count; });
  const Candidate& best = candidates.front();
  // An ambiguous choice (two solutions nearly as good) is refused, as is too little parallax.
  if (candidates.size() > 1 && candidates[1].count > 0.75 * best.count && candidates[1].count >= o.min_points) {
    return Error{"two-view: ambiguous pose (" + std::to_string(best.count) + " vs " + std::to_string(candidates[1].count) +
                 " points)"};
  }
  if (best.count < o.min_points) {
    return Error{"two-view: " + std::to_string(best.count) + " points triangulated, need " + std::to_string(o.min_points)};
  }
  const double par_deg = best.median_parallax * 180.0 / M_PI;
  if (par_deg < o.min_parallax_deg) {
    return Error{"two-view: median parallax " + std::to_string(par_deg) + " deg < " + std::to_string(o.min_parallax_deg)};
  }
  // RANSAC's model comes from a minimal sample: refine pose and points on all checked pairs (two-view
  // bundle adjustment, first camera fixed), then restore the unit baseline.
  BaProblem pb;
  pb.poses = {SE3(), best.T_C1_C0};
  pb.pose_fixed = {true, false};
  std::vector<int> index;
  for (size_t i = 0; i < x0.size(); ++i) {
    if (!best.good[i]) continue;
    const int j = static_cast<int>(pb.points.size());
    pb.points.push_back(best.points[i]);
    pb.observations.push_back({0, j, x0[i]});
    pb.observations.push_back({1, j, x1[i]});
    index.push_back(static_cast<int>(i));
  }
  BaOptions bo;
  bo.focal_px = o.focal_px;
  bo.huber_px = o.ransac_threshold_px;
  bo.max_iterations = 20;
  SolveBundleAdjustment(&pb, bo);
  const double baseline = pb.poses[1].translation().norm();
  if (baseline < 1e-9) return Error{"two-view: refinement collapsed the baseline"};
  r.T_C1_C0 = SE3(pb.poses[1].rotation(), pb.poses[1].translation() / baseline);
  r.points_C0 = best.points;
  for (size_t k = 0; k < index.size(); ++k) r.points_C0[index[k]] = pb.points[k] / baseline;
  r.good = best.good;
  r.triangulated = best.count;
  r.median_parallax_deg = par_deg;
  r.used_homography = use_h;
  return r;
}

}  // namespace tenax
