#include "tenax/vlm/features.h"

#include <algorithm>
#include <cmath>

namespace tenax {

int FeatureBudget(const cv::Size& image, const FeatureOptions& o) {
  const double area_scale = static_cast<double>(image.area()) / (640.0 * 480.0);
  return std::max(50, static_cast<int>(o.max_features * std::min(1.0, std::sqrt(area_scale))));
}

Features DetectGridOrb(const cv::Mat& gray, const FeatureOptions& o, const cv::Mat& mask) {
  Features out;
  if (gray.empty()) return out;
  const int target = FeatureBudget(gray.size(), o);
  const int edge = 19;  // ORB's patch needs 31 x 31 pixels around a corner at every level
  cv::Ptr<cv::ORB> orb = cv::ORB::create(target * 3, o.scale_factor, o.levels, edge, 0, 2, cv::ORB::HARRIS_SCORE, 31,
                                         o.fast_threshold);
  std::vector<cv::KeyPoint> all;
  orb->detect(gray, all, mask);

  const int cells = o.grid_cols * o.grid_rows;
  const double cw = static_cast<double>(gray.cols) / o.grid_cols, ch = static_cast<double>(gray.rows) / o.grid_rows;
  std::vector<std::vector<cv::KeyPoint>> grid(cells);
  auto cell_of = [&](const cv::Point2f& p) {
    const int cx = std::clamp(static_cast<int>(p.x / cw), 0, o.grid_cols - 1);
    const int cy = std::clamp(static_cast<int>(p.y / ch), 0, o.grid_rows - 1);
    return cy * o.grid_cols + cx;
  };
  for (const auto& k : all) grid[cell_of(k.pt)].push_back(k);

  // Cells short of corners retry FAST at a lower threshold on the full-resolution image.
  const int per_cell = std::max(1, target / cells);
  for (int c = 0; c < cells; ++c) {
    if (static_cast<int>(grid[c].size()) >= per_cell / 2) continue;
    const int x0 = static_cast<int>((c % o.grid_cols) * cw), y0 = static_cast<int>((c / o.grid_cols) * ch);
    const cv::Rect cell = cv::Rect(x0, y0, static_cast<int>(cw) + 1, static_cast<int>(ch) + 1) &
                          cv::Rect(edge, edge, gray.cols - 2 * edge, gray.rows - 2 * edge);
    if (cell.width <= 6 || cell.height <= 6) continue;
    std::vector<cv::KeyPoint> extra;
    cv::FAST(gray(cell), extra, o.min_fast_threshold, true);
    if (o.floor_fast_threshold > 0 && o.floor_fast_threshold < o.min_fast_threshold &&
        static_cast<int>(grid[c].size() + extra.size()) < per_cell / 2) {
      extra.clear();
      cv::FAST(gray(cell), extra, o.floor_fast_threshold, true);
    }
    for (auto& k : extra) {
      k.pt += cv::Point2f(static_cast<float>(cell.x), static_cast<float>(cell.y));
      if (!mask.empty() && !mask.at<uint8_t>(cvRound(k.pt.y), cvRound(k.pt.x))) continue;
      k.octave = 0;  // full resolution
      k.size = 31;
      grid[c].push_back(k);
    }
  }

  // The strongest per_cell of each cell, then the left-over budget to the strongest of the rest.
  const auto strongest_first = [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; };
  std::vector<cv::KeyPoint> kept, rest;
  for (auto& g : grid) {
    std::sort(g.begin(), g.end(), strongest_first);
    for (size_t i = 0; i < g.size(); ++i) (static_cast<int>(i) < per_cell ? kept : rest).push_back(g[i]);
  }
  std::sort(rest.begin(), rest.end(), strongest_first);
  for (size_t i = 0; i < rest.size() && static_cast<int>(kept.size()) < target; ++i) kept.push_back(rest[i]);
  // Upright descriptors: a ground robot's camera hardly rolls, and every keypoint described the
  // same way (detected corners, FAST fallbacks, described track positions) can be matched with
  // every other; ORB's intensity-centroid angle would make them incomparable.
  for (auto& k : kept) k.angle = 0.0f;
  orb->compute(gray, kept, out.descriptors);  // drops corners too close to the border
  out.keypoints = std::move(kept);
  return out;
}

Features DescribeAt(const cv::Mat& gray, const std::vector<cv::Point2f>& points, const FeatureOptions& o,
                    const std::vector<int>& octaves) {
  Features out;
  if (gray.empty() || points.empty()) return out;
  for (size_t i = 0; i < points.size(); ++i) {
    const int octave = octaves.size() == points.size() ? std::clamp(octaves[i], 0, o.levels - 1) : 0;
    cv::KeyPoint k(points[i], 31.0f * std::pow(o.scale_factor, static_cast<float>(octave)), 0.0f);
    k.octave = octave;
    k.class_id = static_cast<int>(i);
    out.keypoints.push_back(k);
  }
  cv::Ptr<cv::ORB> orb = cv::ORB::create(static_cast<int>(points.size()), o.scale_factor, o.levels, 19, 0, 2,
                                         cv::ORB::HARRIS_SCORE, 31, o.fast_threshold);
  orb->compute(gray, out.keypoints, out.descriptors);
  return out;
}

GreyMap ContrastStretchFor(double mean, double stddev, const ContrastStretch& stretch) {
  const double below_stddev = stretch.below_stddev, target_stddev = stretch.target_stddev;
  if (!(stddev > 0) || !(below_stddev > 0) || !(target_stddev > below_stddev)) return {};
  // The stretch fades out above the knee instead of stopping there: a frame whose spread crossed
  // below_stddev would otherwise lose target / below_stddev (4x) of its contrast from one frame to
  // the next, and KLT, whose windows need a gradient above a fixed floor, dropped 150 of 160
  // tracks at once there (docs/BENCHMARKS.md, session 29). Above the knee the output's spread
  // falls linearly from the target to meet the identity at fade_end_stddev; the mean moves from
  // mid-grey back to the frame's own in step with the gain.
  const double fade_end = std::clamp(stretch.fade_end_stddev, below_stddev, target_stddev);
  if (stddev >= fade_end) return {};
  const double out_stddev =
      stddev <= below_stddev
          ? target_stddev
          : target_stddev - (stddev - below_stddev) * (target_stddev - fade_end) / (fade_end - below_stddev);
  const double gain = out_stddev / stddev;
  const double gain_at_knee = target_stddev / below_stddev;
  const double towards_mid = std::min(1.0, (gain - 1.0) / (gain_at_knee - 1.0));
  const double out_mean = mean + towards_mid * (128.0 - mean);
  return {gain, out_mean - gain * mean};
}

GreyMap ContrastStretchFor(const cv::Mat& gray, const ContrastStretch& stretch) {
  cv::Scalar mean, stddev;
  cv::meanStdDev(gray, mean, stddev);
  return ContrastStretchFor(mean[0], stddev[0], stretch);
}

GreyMap MapOntoStatistics(double mean_from, double stddev_from, double mean_to, double stddev_to) {
  if (!(stddev_from > 0) || !(stddev_to > 0)) return {};
  const double gain = stddev_to / stddev_from;
  return {gain, mean_to - gain * mean_from};
}

cv::Mat GreyMap::Apply(const cv::Mat& gray) const {
  if (IsIdentity()) return gray;
  cv::Mat out;
  gray.convertTo(out, CV_8U, gain, offset);
  return out;
}

cv::Mat StretchContrast(const cv::Mat& gray, const ContrastStretch& stretch) {
  return ContrastStretchFor(gray, stretch).Apply(gray);
}

KeypointGrid::KeypointGrid(const std::vector<cv::KeyPoint>& keypoints, int width, int height, double cell,
                           const std::function<bool(int)>& include)
    : keypoints_(&keypoints),
      cell_(cell),
      gw_(static_cast<int>(std::ceil(std::max(1, width) / cell)) + 1),
      gh_(static_cast<int>(std::ceil(std::max(1, height) / cell)) + 1),
      cells_(static_cast<size_t>(gw_) * gh_) {
  for (size_t i = 0; i < keypoints.size(); ++i) {
    if (include && !include(static_cast<int>(i))) continue;
    const cv::Point2f& p = keypoints[i].pt;
    cells_[static_cast<size_t>(Clamp(std::floor(p.y / cell_), gh_)) * gw_ + Clamp(std::floor(p.x / cell_), gw_)]
        .push_back(static_cast<int>(i));
  }
}

}  // namespace tenax
