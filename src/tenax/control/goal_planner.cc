#include "tenax/control/goal_planner.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

namespace tenax {

cv::Mat GoalPlanner::ReachableGround(const cv::Mat& mask) {
  cv::Mat binary = mask > 0;
  cv::Mat labels;
  const int n = cv::connectedComponents(binary, labels, 8, CV_32S);
  std::vector<uint8_t> keep(n, 0);
  const int* bottom = labels.ptr<int>(labels.rows - 1);
  for (int x = 0; x < labels.cols; ++x) {
    if (bottom[x] > 0) keep[bottom[x]] = 1;
  }
  cv::Mat out(mask.size(), CV_8UC1);
  for (int y = 0; y < mask.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) o[x] = keep[l[x]] ? 255 : 0;
  }
  return out;
}

GoalPlan GoalPlanner::Plan(const cv::Mat& mask_in) const {
  GoalPlan plan;
  const int w = mask_in.cols, h = mask_in.rows;
  plan.origin = Eigen::Vector2d(w / 2.0, h - 1.0);
  if (w == 0 || h == 0) return plan;
  const cv::Mat mask = options_.reachable_only ? ReachableGround(mask_in) : cv::Mat(mask_in > 0);
  // Step 1: the Gaussian of G (sums in one pass).
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      if (!row[x]) continue;
      n += 1;
      sx += x;
      sy += y;
      sxx += static_cast<double>(x) * x;
      syy += static_cast<double>(y) * y;
      sxy += static_cast<double>(x) * y;
    }
  }
  plan.ground_pixels = static_cast<int>(n);
  if (n < std::max(1.0, options_.min_ground_fraction * w * h)) return plan;  // empty G
  const double mx = sx / n, my = sy / n;
  const double vx = std::max(sxx / n - mx * mx, 1e-9), vy = std::max(syy / n - my * my, 1e-9);
  const double cxy = sxy / n - mx * my;
  plan.mean = {mx, my};
  plan.variance = {vx, vy};
  // Step 2: the main search line.
  if (options_.main_line == GoalPlannerOptions::MainLine::kPaper) {
    plan.main_angle = std::atan(vy / vx);  // Eq. 1: slope d_m = v_y / v_x
  } else {
    Eigen::Matrix2d cov;
    cov << vx, cxy, cxy, vy;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    const Eigen::Vector2d major = eig.eigenvectors().col(1);
    plan.main_angle = std::atan2(major.y(), major.x());
  }
  // The goal's search mask: ground with lateral clearance from non-ground.
  cv::Mat search = mask;
  const int k = static_cast<int>(std::lround(options_.goal_edge_clearance * w));
  if (k > 0) {
    cv::Mat eroded;
    cv::erode(mask, eroded, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * k + 1, 1)), cv::Point(-1, -1), 1,
              cv::BORDER_REPLICATE);
    if (cv::countNonZero(eroded) > 0) search = eroded;
  }
  // Steps 3-4: the fan of lines, and the ground pixel on them farthest from o_image.
  const double d = options_.line_interval_deg * M_PI / 180.0;
  double best = -1e18;
  for (int i = -options_.lines_each_side; i <= options_.lines_each_side; ++i) {
    const double a = plan.main_angle + i * d;
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    Eigen::Vector2d ends[2];
    for (int side = 0; side < 2; ++side) {
      const double sign = side == 0 ? 1.0 : -1.0;
      Eigen::Vector2d p(mx, my), last = p;
      // Walk in half-pixel steps until the line leaves the image.
      while (true) {
        const int px = static_cast<int>(std::lround(p.x())), py = static_cast<int>(std::lround(p.y()));
        if (px < 0 || py < 0 || px >= w || py >= h) break;
        last = p;
        if (search.at<uint8_t>(py, px)) {
          const Eigen::Vector2d offset = Eigen::Vector2d(px, py) - plan.origin;
          // Forward metric: rows towards the horizon count; the lateral offset only breaks ties.
          const double dist = options_.goal_metric == GoalPlannerOptions::GoalMetric::kPaperEuclidean
                                  ? offset.norm()
                                  : -offset.y() - 1e-3 * std::abs(offset.x());
          if (dist > best) {
            best = dist;
            plan.goal = Eigen::Vector2d(px, py);
          }
        }
        p += sign * 0.5 * dir;
      }
      ends[side] = last;
    }
    plan.lines.emplace_back(ends[0], ends[1]);
  }
  plan.has_goal = best > -1e17;
  return plan;
}

cv::Mat DrawPlan(const cv::Mat& bgr_in, const cv::Mat& mask, const GoalPlan& plan) {
  cv::Mat bgr;
  if (bgr_in.channels() == 1) cv::cvtColor(bgr_in, bgr, cv::COLOR_GRAY2BGR); else bgr = bgr_in.clone();
  if (!mask.empty()) {
    cv::Mat green(bgr.size(), CV_8UC3, cv::Scalar(40, 200, 40)), blended;
    cv::addWeighted(bgr, 0.55, green, 0.45, 0, blended);
    blended.copyTo(bgr, mask);
  }
  auto pt = [](const Eigen::Vector2d& p) { return cv::Point(static_cast<int>(p.x()), static_cast<int>(p.y())); };
  const int r = std::max(2, bgr.cols / 80);
  for (const auto& [a, b] : plan.lines) cv::line(bgr, pt(a), pt(b), cv::Scalar(220, 120, 30), 1, cv::LINE_AA);
  if (plan.ground_pixels > 0) cv::circle(bgr, pt(plan.mean), r + 1, cv::Scalar(255, 60, 0), cv::FILLED, cv::LINE_AA);
  cv::circle(bgr, pt(plan.origin), r, cv::Scalar(0, 220, 255), cv::FILLED, cv::LINE_AA);
  if (plan.has_goal) {
    cv::circle(bgr, pt(plan.goal), r + 2, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_AA);
  } else {
    cv::putText(bgr, "no ground: recovery", cv::Point(4, bgr.rows / 2), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  }
  return bgr;
}

}  // namespace tenax
