#include "tenax/io/tum_dataset_writer.h"

#include <gtest/gtest.h>

#include "tenax/io/datasets.h"

namespace tenax {
namespace {

TEST(TumDatasetWriter, WhatIsWrittenReadsBackUnchanged) {
  const auto dir = std::filesystem::temp_directory_path() / "tenax_writer_test";
  std::filesystem::remove_all(dir);
  const PinholeCamera cam = PinholeCamera::FromFovY(40, 30, 1.0);
  auto writer = TumDatasetWriter::Create(dir, cam, true, true);
  ASSERT_TRUE(writer) << writer.error().message;
  std::vector<cv::Mat> images;
  for (int i = 0; i < 4; ++i) {
    cv::Mat bgr(30, 40, CV_8UC3);
    cv::randu(bgr, 0, 255);
    images.push_back(bgr);
    cv::Mat mask(30, 40, CV_8UC1, cv::Scalar(i % 2 ? 255 : 0));
    cv::Mat depth(30, 40, CV_32F, cv::Scalar(1.25 + i));
    const SE3 T(ExpSO3(Eigen::Vector3d(0, 0, 0.1 * i)), Eigen::Vector3d(i, 0, 0.35));
    ASSERT_TRUE(writer->Add(0.0667 * i, bgr, mask, depth, T));
  }
  ASSERT_TRUE(writer->Finish());
  DatasetOptions opts;
  opts.read_depth = true;
  auto source = OpenDataset("tum:" + dir.string(), std::nullopt, opts);
  ASSERT_TRUE(source) << source.error().message;
  for (int i = 0; i < 4; ++i) {
    auto f = (*source)->Next();
    ASSERT_TRUE(f && *f);
    EXPECT_EQ(cv::norm((*f)->image, images[i], cv::NORM_INF), 0.0);  // PNG is lossless
    EXPECT_EQ((*f)->ground_mask.at<uint8_t>(3, 3), i % 2 ? 255 : 0);
    EXPECT_NEAR((*f)->depth_m.at<float>(3, 3), 1.25 + i, 1e-3);
    ASSERT_TRUE((*f)->T_W_C);
    EXPECT_NEAR((*f)->T_W_C->translation().x(), i, 1e-9);
  }
  auto end = (*source)->Next();
  ASSERT_TRUE(end);
  EXPECT_FALSE(*end);
}

}  // namespace
}  // namespace tenax
