#include "tenax/io/datasets.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "tenax/camera/calibration_io.h"

namespace tenax {
namespace {
namespace fs = std::filesystem;

fs::path SharedData() { return fs::path(TENAX_SOURCE_DIR) / ".." / "shared" / "data"; }

// A fresh folder per test.
fs::path Fixture(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "tenax_io_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void WriteText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

PinholeCamera SmallCamera(int w = 32, int h = 24) { return PinholeCamera::FromFovY(w, h, 1.0); }

void WriteImage(const fs::path& p, int w = 32, int h = 24, int value = 100) {
  fs::create_directories(p.parent_path());
  ASSERT_TRUE(cv::imwrite(p.string(), cv::Mat(h, w, CV_8UC1, cv::Scalar(value))));
}

std::vector<Frame> ReadAll(FrameSource& source, std::string* error = nullptr) {
  std::vector<Frame> frames;
  while (true) {
    auto next = source.Next();
    if (!next) {
      if (error) *error = next.error().message;
      break;
    }
    if (!*next) break;
    frames.push_back(std::move(**next));
  }
  return frames;
}

// Writes a three-frame TUM fixture with a camera.yaml; returns its folder.
fs::path TumFixture(const std::string& name, const std::string& rgb_txt) {
  const fs::path dir = Fixture(name);
  for (int i = 0; i < 3; ++i) WriteImage(dir / "rgb" / (std::to_string(i) + ".png"), 32, 24, 50 * i);
  WriteText(dir / "rgb.txt", rgb_txt);
  WriteText(dir / "groundtruth.txt", "# gt\n0.9 0 0 0 0 0 0 1\n1.4 1 0 0 0 0 0 1\n1.6 2 0 0 0 0 0 1\n2.0 3 0 0 0 0 0 1\n");
  EXPECT_TRUE(WriteRosCameraInfo(dir / "camera.yaml", SmallCamera(), "fixture"));
  return dir;
}

TEST(TumDataset, ReadsImagesAndAssociatesGroundTruth) {
  const fs::path dir = TumFixture("tum_ok", "# rgb\n1.0 rgb/0.png\n1.5 rgb/1.png\n2.0 rgb/2.png\n");
  auto source = OpenDataset("tum:" + dir.string(), std::nullopt);
  ASSERT_TRUE(source) << source.error().message;
  std::string err;
  const auto frames = ReadAll(**source, &err);
  ASSERT_TRUE(err.empty()) << err;
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_DOUBLE_EQ(frames[1].t, 1.5);
  EXPECT_EQ(frames[2].image.at<uint8_t>(0, 0), 100);
  ASSERT_TRUE(frames[1].T_W_C);
  EXPECT_NEAR(frames[1].T_W_C->translation().x(), 1.5, 1e-9);  // interpolated between 1.4 and 1.6
  EXPECT_FALSE(frames[0].T_W_C.has_value());                    // neighbours 0.5 s apart: too far
  ASSERT_TRUE(frames[2].T_W_C);                                  // exact match
  EXPECT_NEAR(frames[2].T_W_C->translation().x(), 3.0, 1e-12);
}

TEST(TumDataset, MalformedLineNamesFileAndLine) {
  const fs::path dir = TumFixture("tum_malformed", "1.0 rgb/0.png\nbogus\n");
  auto source = OpenDataset("tum:" + dir.string(), std::nullopt);
  ASSERT_FALSE(source);
  EXPECT_NE(source.error().message.find("rgb.txt:2:"), std::string::npos) << source.error().message;
}

TEST(TumDataset, NonMonotonicTimestampIsAnError) {
  const fs::path dir = TumFixture("tum_nonmono", "1.0 rgb/0.png\n2.0 rgb/1.png\n1.5 rgb/2.png\n");
  auto source = OpenDataset("tum:" + dir.string(), std::nullopt);
  ASSERT_FALSE(source);
  EXPECT_NE(source.error().message.find("rgb.txt:3:"), std::string::npos) << source.error().message;
  EXPECT_NE(source.error().message.find("not after"), std::string::npos);
}

TEST(TumDataset, MissingAndUnreadableImagesAreErrors) {
  const fs::path dir = TumFixture("tum_missing", "1.0 rgb/0.png\n1.5 rgb/nothere.png\n");
  auto source = OpenDataset("tum:" + dir.string(), std::nullopt);
  ASSERT_TRUE(source);
  std::string err;
  EXPECT_EQ(ReadAll(**source, &err).size(), 1u);
  EXPECT_NE(err.find("rgb.txt:2"), std::string::npos) << err;
  EXPECT_NE(err.find("nothere.png"), std::string::npos) << err;

  const fs::path dir2 = TumFixture("tum_unreadable", "1.0 rgb/0.png\n1.5 rgb/junk.png\n");
  WriteText(dir2 / "rgb" / "junk.png", "this is not a png");
  auto source2 = OpenDataset("tum:" + dir2.string(), std::nullopt);
  ASSERT_TRUE(source2);
  ReadAll(**source2, &err);
  EXPECT_NE(err.find("cannot read image"), std::string::npos) << err;
  EXPECT_NE(err.find("junk.png"), std::string::npos) << err;
}

TEST(TumDataset, ImageSizeNotMatchingCalibrationIsAnError) {
  const fs::path dir = TumFixture("tum_size", "1.0 rgb/0.png\n");
  ASSERT_TRUE(WriteRosCameraInfo(dir / "camera.yaml", SmallCamera(64, 48), "fixture"));
  auto source = OpenDataset("tum:" + dir.string(), std::nullopt);
  ASSERT_TRUE(source);
  std::string err;
  ReadAll(**source, &err);
  EXPECT_NE(err.find("32x24"), std::string::npos) << err;
  EXPECT_NE(err.find("64x48"), std::string::npos) << err;
  EXPECT_NE(err.find("camera.yaml"), std::string::npos) << err;
}

TEST(OpenDataset, MissingDatasetAndCalibrationAreErrors) {
  auto none = OpenDataset("tum:/nonexistent/tenax", std::nullopt);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("/nonexistent/tenax"), std::string::npos);
  const fs::path dir = Fixture("no_calib");
  WriteText(dir / "rgb.txt", "");
  auto nocal = OpenDataset("tum:" + dir.string(), std::nullopt);
  ASSERT_FALSE(nocal);
  EXPECT_NE(nocal.error().message.find("--camera"), std::string::npos) << nocal.error().message;
  auto unknown = OpenDataset(dir.string(), std::nullopt);
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("FORMAT"), std::string::npos) << unknown.error().message;
}

TEST(EurocDataset, ReadsCsvAndComposesBodyToCamera) {
  const fs::path dir = Fixture("euroc");
  const fs::path cam = dir / "mav0" / "cam0";
  WriteImage(cam / "data" / "1000000000.png");
  WriteImage(cam / "data" / "1050000000.png");
  WriteText(cam / "data.csv", "#timestamp [ns],filename\n1000000000,1000000000.png\n1050000000,1050000000.png\n");
  WriteText(cam / "sensor.yaml",
            "%YAML:1.0\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"
            "resolution: [32, 24]\ncamera_model: pinhole\nintrinsics: [20, 20, 16, 12]\n"
            "distortion_model: radial-tangential\ndistortion_coefficients: [0.1, 0, 0, 0]\n");
  WriteText(dir / "mav0" / "state_groundtruth_estimate0" / "data.csv",
            "#timestamp, x, y, z, qw, qx, qy, qz\n1000000000,1,2,3,1,0,0,0\n1050000000,1,2,4,1,0,0,0\n");
  auto source = OpenDataset("euroc:" + dir.string(), std::nullopt);
  ASSERT_TRUE(source) << source.error().message;
  const auto frames = ReadAll(**source);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_NEAR(frames[1].t - frames[0].t, 0.05, 1e-9);
  ASSERT_TRUE(frames[0].T_W_C);
  EXPECT_NEAR(frames[0].T_W_C->translation().x(), 1.1, 1e-12);  // T_W_B * T_B_C
  EXPECT_DOUBLE_EQ((*source)->camera().distortion[0], 0.1);
}

TEST(EurocDataset, LeicaGroundTruthIsPositionOnly) {
  const fs::path dir = Fixture("euroc_leica");
  const fs::path cam = dir / "mav0" / "cam0";
  WriteImage(cam / "data" / "2000000000.png");
  WriteText(cam / "data.csv", "#timestamp [ns],filename\n2000000000,2000000000.png\n");
  ASSERT_TRUE(WriteRosCameraInfo(dir / "camera.yaml", SmallCamera(), "x"));
  WriteText(dir / "mav0" / "leica0" / "data.csv", "#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m]\n"
                                                  "1990000000,1,2,3\n2010000000,1,2,5\n");
  auto source = OpenDataset("euroc:" + dir.string(), std::nullopt);
  ASSERT_TRUE(source) << source.error().message;
  const auto frames = ReadAll(**source);
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_TRUE(frames[0].T_W_C);
  EXPECT_TRUE(frames[0].gt_position_only);
  EXPECT_NEAR(frames[0].T_W_C->translation().z(), 4.0, 1e-9);
}

TEST(EurocDataset, MalformedCsvNamesTheLine) {
  const fs::path dir = Fixture("euroc_bad");
  const fs::path cam = dir / "mav0" / "cam0";
  WriteText(cam / "data.csv", "#timestamp [ns],filename\n1000000000,a.png\nabc,b.png\n");
  WriteText(dir / "camera.yaml", "");
  ASSERT_TRUE(WriteRosCameraInfo(dir / "camera.yaml", SmallCamera(), "x"));
  auto source = OpenDataset("euroc:" + dir.string(), std::nullopt);
  ASSERT_FALSE(source);
  EXPECT_NE(source.error().message.find("data.csv:3"), std::string::npos) << source.error().message;
}

TEST(KittiDataset, ReadsTimesAndPoses) {
  const fs::path dir = Fixture("kitti");
  WriteImage(dir / "image_0" / "000000.png");
  WriteImage(dir / "image_0" / "000001.png");
  WriteText(dir / "times.txt", "0.0\n0.1\n");
  WriteText(dir / "poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0.8\n");
  WriteText(dir / "calib.txt", "P0: 20 0 16 0 0 20 12 0 0 0 1 0\n");
  auto source = OpenDataset("kitti:" + dir.string(), std::nullopt);
  ASSERT_TRUE(source) << source.error().message;
  const auto frames = ReadAll(**source);
  ASSERT_EQ(frames.size(), 2u);
  ASSERT_TRUE(frames[1].T_W_C);
  EXPECT_DOUBLE_EQ(frames[1].T_W_C->translation().z(), 0.8);
  EXPECT_EQ((*source)->camera().width, 32);  // from the first image
  WriteText(dir / "poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0\n");
  auto bad = OpenDataset("kitti:" + dir.string(), std::nullopt);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("poses.txt:2"), std::string::npos) << bad.error().message;
}

TEST(ImageFolder, SortsByNameAndReadsTimes) {
  const fs::path dir = Fixture("images");
  WriteImage(dir / "b.png", 32, 24, 2);
  WriteImage(dir / "a.png", 32, 24, 1);
  ASSERT_TRUE(WriteRosCameraInfo(dir / "camera.yaml", SmallCamera(), "x"));
  auto source = OpenDataset("images:" + dir.string(), std::nullopt);
  ASSERT_TRUE(source) << source.error().message;
  auto frames = ReadAll(**source);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].image.at<uint8_t>(0, 0), 1);
  EXPECT_NEAR(frames[1].t, 1.0 / 30.0, 1e-12);
  WriteText(dir / "times.txt", "5.0\n4.0\n");
  auto bad = OpenDataset("images:" + dir.string(), std::nullopt);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("times.txt:2"), std::string::npos) << bad.error().message;
}

TEST(Video, ReadsFramesWrittenByOpenCv) {
  const fs::path dir = Fixture("video");
  const fs::path file = dir / "clip.avi";
  {
    cv::VideoWriter writer(file.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(32, 24));
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 5; ++i) writer.write(cv::Mat(24, 32, CV_8UC3, cv::Scalar(40 * i, 40 * i, 40 * i)));
  }
  ASSERT_TRUE(WriteRosCameraInfo(dir / "camera.yaml", SmallCamera(), "x"));
  auto source = OpenDataset("video:" + file.string(), std::nullopt);
  ASSERT_TRUE(source) << source.error().message;
  const auto frames = ReadAll(**source);
  ASSERT_EQ(frames.size(), 5u);
  EXPECT_NEAR(frames[4].t, 0.4, 1e-9);
  auto missing = OpenDataset("video:" + (dir / "none.avi").string(), std::nullopt);
  ASSERT_FALSE(missing);
}

// The real sequences in ../shared/data, read through their FORMAT files.
TEST(SharedData, EverySequenceReadsWithGroundTruth) {
  if (!fs::exists(SharedData())) GTEST_SKIP() << "../shared/data not present";
  struct Expect {
    const char* name;
    size_t frames;
    int width;
  };
  for (const Expect& e : {Expect{"tum_fr3_cabinet58", 58, 640}, Expect{"ecd_slider_hdr_close", 149, 240},
                          Expect{"euroc_v101_first30", 30, 752}, Expect{"kitti07_160", 160, 1226}}) {
    auto source = OpenDataset((SharedData() / e.name).string(), std::nullopt);
    ASSERT_TRUE(source) << e.name << ": " << source.error().message;
    std::string err;
    const auto frames = ReadAll(**source, &err);
    EXPECT_TRUE(err.empty()) << e.name << ": " << err;
    EXPECT_EQ(frames.size(), e.frames) << e.name;
    EXPECT_EQ((*source)->camera().width, e.width) << e.name;
    size_t with_gt = 0;
    for (const auto& f : frames) with_gt += f.T_W_C.has_value();
    EXPECT_GE(with_gt, e.frames - 2) << e.name;
  }
}

TEST(SharedData, EcdFirstImageBeforeGroundTruthHasNoPose) {
  if (!fs::exists(SharedData())) GTEST_SKIP() << "../shared/data not present";
  auto source = OpenDataset((SharedData() / "ecd_slider_hdr_close").string(), std::nullopt);
  ASSERT_TRUE(source);
  auto first = (*source)->Next();
  ASSERT_TRUE(first);
  ASSERT_TRUE(*first);
  EXPECT_FALSE((*first)->T_W_C.has_value());
  auto second = (*source)->Next();
  ASSERT_TRUE(second && *second);
  EXPECT_TRUE((*second)->T_W_C.has_value());
}

TEST(SharedData, EurocStaticCameraHasNoDrift) {
  if (!fs::exists(SharedData())) GTEST_SKIP() << "../shared/data not present";
  auto source = OpenDataset((SharedData() / "euroc_v101_first30").string(), std::nullopt);
  ASSERT_TRUE(source);
  const auto frames = ReadAll(**source);
  ASSERT_EQ(frames.size(), 30u);
  ASSERT_TRUE(frames.front().T_W_C && frames.back().T_W_C);
  EXPECT_LT((frames.front().T_W_C->translation() - frames.back().T_W_C->translation()).norm(), 0.05);
}

}  // namespace
}  // namespace tenax
