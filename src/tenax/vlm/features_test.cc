#include "tenax/vlm/features.h"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace tenax {
namespace {

// A textured test image: random blobs and lines, smoothed.
cv::Mat TexturedImage(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> x(0, 639), y(0, 479), g(0, 255), r(3, 25);
  cv::Mat img(480, 640, CV_8U, cv::Scalar(128));
  for (int i = 0; i < 400; ++i) cv::circle(img, {x(rng), y(rng)}, r(rng), cv::Scalar(g(rng)), -1);
  for (int i = 0; i < 100; ++i) cv::line(img, {x(rng), y(rng)}, {x(rng), y(rng)}, cv::Scalar(g(rng)), 2);
  cv::GaussianBlur(img, img, {3, 3}, 0.8);
  return img;
}

int Hamming(const cv::Mat& a, const cv::Mat& b) { return static_cast<int>(cv::norm(a, b, cv::NORM_HAMMING)); }

TEST(Features, DescriptorRowsBelongToTheirKeypoints) {
  const cv::Mat img = TexturedImage(3);
  const Features f = DetectGridOrb(img, FeatureOptions{});
  ASSERT_GT(f.keypoints.size(), 300u);
  ASSERT_EQ(f.descriptors.rows, static_cast<int>(f.keypoints.size()));
  // Describing the full-resolution corners again, one by one, gives the same rows.
  std::vector<cv::Point2f> at;
  std::vector<int> row;
  for (size_t i = 0; i < f.keypoints.size(); ++i) {
    if (f.keypoints[i].octave != 0) continue;
    at.push_back(f.keypoints[i].pt);
    row.push_back(static_cast<int>(i));
  }
  ASSERT_GT(at.size(), 100u);
  const Features again = DescribeAt(img, at, FeatureOptions{});
  ASSERT_GT(again.keypoints.size(), at.size() * 9 / 10);
  int same = 0;
  for (size_t k = 0; k < again.keypoints.size(); ++k) {
    same += Hamming(again.descriptors.row(static_cast<int>(k)), f.descriptors.row(row[again.keypoints[k].class_id])) == 0;
  }
  EXPECT_EQ(same, static_cast<int>(again.keypoints.size()));
}

TEST(Features, TheSamePointInAShiftedImageHasACloseDescriptor) {
  const cv::Mat img = TexturedImage(4);
  cv::Mat shifted;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, 7, 0, 1, -5);
  cv::warpAffine(img, shifted, M, img.size());
  const Features f = DetectGridOrb(img, FeatureOptions{});
  std::vector<cv::Point2f> moved;
  for (const auto& k : f.keypoints) moved.push_back(k.pt + cv::Point2f(7, -5));
  const Features g = DescribeAt(shifted, moved, FeatureOptions{});
  int close = 0, n = 0;
  for (size_t k = 0; k < g.keypoints.size(); ++k) {
    const cv::KeyPoint& original = f.keypoints[g.keypoints[k].class_id];
    if (original.octave != 0) continue;
    ++n;
    close += Hamming(g.descriptors.row(static_cast<int>(k)), f.descriptors.row(g.keypoints[k].class_id)) <= 30;
  }
  ASSERT_GT(n, 100);
  EXPECT_GT(close, n * 9 / 10);
}

// A dim frame's stretch brings its spread to the target about mid-grey, and the same map applied
// to a second frame keeps the two frames' brightness relation (what KLT's pair needs); a frame
// above the knee, or a flat one, is left as it is.
TEST(Features, ADimFramesStretchIsOneLinearMapForAPair) {
  const cv::Mat day = TexturedImage(5);
  cv::Scalar m0, s0;
  cv::meanStdDev(day, m0, s0);
  cv::Mat dark, darker;
  day.convertTo(dark, CV_8U, 2.0 / s0[0], 9.0 - 2.0 / s0[0] * m0[0]);
  const GreyMap map = ContrastStretchFor(dark, {10.0, 40.0, 14.0});
  ASSERT_FALSE(map.IsIdentity());
  cv::Scalar m, s;
  cv::meanStdDev(map.Apply(dark), m, s);
  EXPECT_NEAR(s[0], 40.0, 0.5);
  EXPECT_NEAR(m[0], 128.0, 0.5);
  EXPECT_EQ(cv::norm(StretchContrast(dark, {10.0, 40.0, 14.0}), map.Apply(dark), cv::NORM_INF), 0.0);
  darker = dark - 1;  // the next frame, one grey level darker: still one level apart x the gain
  EXPECT_NEAR(cv::mean(map.Apply(dark))[0] - cv::mean(map.Apply(darker))[0], map.gain, 0.05 * map.gain);

  EXPECT_TRUE(ContrastStretchFor(day, {10.0, 40.0, 14.0}).IsIdentity());
  EXPECT_TRUE(ContrastStretchFor(cv::Mat(48, 64, CV_8U, cv::Scalar(7)), {10.0, 40.0, 14.0}).IsIdentity());
}

// A faded copy of a frame mapped onto the frame's grey statistics comes back as the frame (up
// to the fade's rounding); a flat image has no map.
TEST(Features, AFadedFrameMappedOntoTheStatisticsOfItsOriginalComesBack) {
  const cv::Mat day = TexturedImage(5);
  cv::Scalar m0, s0, m1, s1;
  cv::meanStdDev(day, m0, s0);
  cv::Mat faded;
  day.convertTo(faded, CV_8U, 0.2, 0.8 * m0[0]);
  cv::meanStdDev(faded, m1, s1);
  const GreyMap back = MapOntoStatistics(m1[0], s1[0], m0[0], s0[0]);
  EXPECT_NEAR(back.gain, 5.0, 0.2);
  cv::Mat diff;
  cv::absdiff(back.Apply(faded), day, diff);
  EXPECT_LT(cv::mean(diff)[0], 2.0);  // rounding to 8 bits at a fifth: +-2.5 levels at most
  EXPECT_TRUE(MapOntoStatistics(m0[0], 0.0, m0[0], s0[0]).IsIdentity());
}

// A frame whose spread drifts across the knee changes its contrast by small steps, not by a jump
// of target / knee (a 4x jump made KLT drop nearly all its tracks at once): the map is the same
// on both sides of the knee, its gain falls steadily to 1 at the fade's end and its output
// mean goes from mid-grey back to the frame's own.
TEST(Features, TheStretchFadesOutAboveTheKneeWithoutAJump) {
  const double knee = 10.0, target = 40.0, fade_end = 14.0, mean = 60.0;
  const ContrastStretch stretch{knee, target, fade_end};
  const GreyMap below = ContrastStretchFor(mean, knee - 1e-6, stretch);
  const GreyMap above = ContrastStretchFor(mean, knee + 1e-6, stretch);
  EXPECT_NEAR(below.gain, target / knee, 1e-3);
  EXPECT_NEAR(above.gain, below.gain, 1e-3);
  EXPECT_NEAR(above.offset, below.offset, 1e-3);
  double previous_gain = below.gain, previous_out_mean = 128.0;
  for (double stddev = knee + 0.25; stddev < fade_end; stddev += 0.25) {
    const GreyMap map = ContrastStretchFor(mean, stddev, stretch);
    const double out_mean = map.gain * mean + map.offset;
    EXPECT_LT(map.gain, previous_gain) << stddev;
    EXPECT_GT(map.gain, 1.0) << stddev;
    EXPECT_LT(previous_gain - map.gain, 0.3) << stddev;  // a quarter grey level: < 0.3, not 3
    EXPECT_LT(out_mean, previous_out_mean) << stddev;    // from 128 towards the frame's 60
    EXPECT_GT(out_mean, mean) << stddev;
    previous_gain = map.gain;
    previous_out_mean = out_mean;
  }
  EXPECT_TRUE(ContrastStretchFor(mean, fade_end, stretch).IsIdentity());
  EXPECT_TRUE(ContrastStretchFor(mean, target, stretch).IsIdentity());
}

// A frame whose lower half is a low-contrast texture (a dark carpet: grey differences of a few
// levels) under a well-textured upper half, so the frame is not dim as a whole and is not
// stretched. With floor_fast_threshold the lower cells find their corners in a third FAST try.
TEST(Features, CellsStillShortOfCornersTryFastAtTheFloorThreshold) {
  cv::Mat frame = TexturedImage(7);
  cv::Mat carpet;
  TexturedImage(8).convertTo(carpet, CV_8U, 0.06, 55.0);  // grey 55-70
  carpet.rowRange(240, 480).copyTo(frame.rowRange(240, 480));
  FeatureOptions floor;
  floor.floor_fast_threshold = 4;
  const Features with = DetectGridOrb(frame, floor);
  const Features without = DetectGridOrb(frame, FeatureOptions{});
  const auto count = [](const Features& f, bool lower) {
    int n = 0;
    for (const auto& k : f.keypoints) n += lower ? k.pt.y >= 260.f : k.pt.y < 220.f;
    return n;
  };
  EXPECT_LT(count(without, true), 60);
  EXPECT_GT(count(with, true), 3 * std::max(1, count(without, true)));
  EXPECT_GT(count(with, true), 150);
  // The frame's budget is shared: the upper cells give the lower ones only corners beyond their
  // own share.
  EXPECT_LE(with.keypoints.size(), static_cast<size_t>(FeatureOptions{}.max_features));
  EXPECT_GT(count(with, false), 0.75 * count(without, false));
}

}  // namespace
}  // namespace tenax
