#pragma once
// ORB features spread over the image: OpenCV's ORB detector over the whole image pyramid, then a
// grid that keeps the strongest corners of every cell, so that texture-rich corners do not take
// all the features (tracking and triangulation need them spread out).
//
//   Features f = DetectGridOrb(gray, FeatureOptions{});
//   // f.keypoints[i] has descriptor row f.descriptors.row(i) (32 bytes)

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

namespace tenax {

struct FeatureOptions {
  int max_features = 1000;  // at 640 x 480; scaled with the image area
  int grid_cols = 8;
  int grid_rows = 6;
  int fast_threshold = 20;
  int min_fast_threshold = 7;  // cells with too few corners retry at this threshold
  int floor_fast_threshold = 0;  // ... and those still short at this one (0: no third try)
  int levels = 4;
  float scale_factor = 1.2f;
};

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // CV_8U, one 32-byte row per keypoint
};

// Dim frames (night, under-exposure, a wall coming close) keep their structure at a low contrast
// that FAST's fixed threshold misses: a frame whose grey-level standard deviation is below
// `below_stddev` (and above 0) is stretched linearly to `target_stddev` about mid-grey, for its
// ORB features. Above that knee the stretch fades out, so that no change of spread between two
// frames changes their contrast by a jump: the output's spread falls linearly from
// `target_stddev` to meet the input's at `fade_end_stddev` (clamped between the two others);
// frames from there on come back as they are.
struct ContrastStretch {
  double below_stddev = 10.0;
  double target_stddev = 40.0;
  double fade_end_stddev = 14.0;
};
cv::Mat StretchContrast(const cv::Mat& gray, const ContrastStretch& stretch);

// A linear grey-level map, out = gain x in + offset, saturated to 8 bits.
struct GreyMap {
  double gain = 1.0, offset = 0.0;
  bool IsIdentity() const { return gain == 1.0 && offset == 0.0; }
  bool operator==(const GreyMap&) const = default;
  cv::Mat Apply(const cv::Mat& gray) const;
};

// The map that gives an image of grey mean `mean_from` and spread `stddev_from` the mean
// `mean_to` and spread `stddev_to` (the identity when the spread is not positive).
GreyMap MapOntoStatistics(double mean_from, double stddev_from, double mean_to, double stddev_to);

// StretchContrast's map for `gray` (the identity when it is not stretched).
GreyMap ContrastStretchFor(const cv::Mat& gray, const ContrastStretch& stretch);
// The same from the image's grey mean and standard deviation, when they are known already.
GreyMap ContrastStretchFor(double mean, double stddev, const ContrastStretch& stretch);

// How many corners DetectGridOrb keeps at most in an image of this size: max_features at
// 640 x 480, scaled by the square root of the area below it (at least 50).
int FeatureBudget(const cv::Size& image, const FeatureOptions& options);

// Detects and describes up to max_features (scaled to the image size) corners of a grayscale
// image, at most max/cells + a share of the left-over per grid cell. `mask`, when given, is 8-bit
// and non-zero where features may be found.
Features DetectGridOrb(const cv::Mat& gray, const FeatureOptions& options, const cv::Mat& mask = cv::Mat());

// ORB descriptors at given points (full resolution, no orientation, like the grid's FAST
// fallback): for image positions that must be described, such as tracked map points without a
// detected corner nearby. Points too close to the border are dropped; each returned keypoint's
// class_id is the index of its point in `points`.
// `octaves` (same size, or empty for level 0) chooses each point's pyramid level.
Features DescribeAt(const cv::Mat& gray, const std::vector<cv::Point2f>& points, const FeatureOptions& options,
                    const std::vector<int>& octaves = {});

// The nearest and second-nearest descriptor distances offered, and the nearest one's index: the
// ratio test of the searches by projection and along epipolar lines.
struct NearestTwo {
  int best = 256, second = 256, index = -1;
  void Offer(int distance, int i) {
    if (distance < best) {
      second = best;
      best = distance;
      index = i;
    } else if (distance < second) {
      second = distance;
    }
  }
  // A nearest one at most max_distance bits away and below ratio x the second's distance.
  bool Passes(int max_distance, double ratio) const {
    return index >= 0 && best <= max_distance && best <= ratio * second;
  }
};

// Keypoints of one image bucketed on a grid of square cells, for the searches by projection
// (loops, the front-end's local map): which keypoints lie within a radius of a pixel.
//
//   KeypointGrid grid(keypoints, width, height, 16.0, [&](int i) { return free[i]; });
//   grid.ForEachWithin(u, v, 6.0, [&](int i) { ... });   // row-major cells, index order inside
class KeypointGrid {
 public:
  // Keypoint i is left out when `include` says so; keypoints outside the image go to its border cells.
  KeypointGrid(const std::vector<cv::KeyPoint>& keypoints, int width, int height, double cell,
               const std::function<bool(int)>& include = {});
  template <class Visit>
  void ForEachWithin(double u, double v, double radius, Visit visit) const {
    const int x0 = Clamp(std::floor((u - radius) / cell_), gw_), x1 = Clamp(std::floor((u + radius) / cell_), gw_);
    const int y0 = Clamp(std::floor((v - radius) / cell_), gh_), y1 = Clamp(std::floor((v + radius) / cell_), gh_);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        for (int i : cells_[static_cast<size_t>(y) * gw_ + x]) {
          const cv::Point2f& p = (*keypoints_)[i].pt;
          if (std::hypot(p.x - u, p.y - v) <= radius) visit(i);
        }
      }
    }
  }

 private:
  static int Clamp(double cell, int n) { return static_cast<int>(std::clamp(cell, 0.0, n - 1.0)); }
  const std::vector<cv::KeyPoint>* keypoints_;
  double cell_;
  int gw_, gh_;
  std::vector<std::vector<int>> cells_;
};

}  // namespace tenax
