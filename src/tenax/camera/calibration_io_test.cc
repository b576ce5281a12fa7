#include "tenax/camera/calibration_io.h"

#include <gtest/gtest.h>

#include <fstream>

namespace tenax {
namespace {

namespace fs = std::filesystem;

fs::path Write(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "tenax_calib_test";
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

fs::path SharedData() { return fs::path(TENAX_SOURCE_DIR) / ".." / "shared" / "data"; }

TEST(Calibration, RosCameraInfoRoundTrip) {
  PinholeCamera c;
  c.width = 640;
  c.height = 480;
  c.fx = 500.5;
  c.fy = 501.25;
  c.cx = 319.5;
  c.cy = 239.5;
  c.distortion = {0.1, -0.05, 0.001, -0.002, 0.01};
  const fs::path p = fs::temp_directory_path() / "tenax_caminfo.yaml";
  ASSERT_TRUE(WriteRosCameraInfo(p, c, "test"));
  const auto back = ReadCalibration(p);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->camera.width, 640);
  EXPECT_EQ(back->camera.height, 480);
  EXPECT_DOUBLE_EQ(back->camera.fy, 501.25);
  EXPECT_DOUBLE_EQ(back->camera.distortion[4], 0.01);
}

TEST(Calibration, OrbSlamSettings) {
  const auto p = Write("orb.yaml",
                       "%YAML:1.0\nCamera.type: \"PinHole\"\nCamera.fx: 517.306408\nCamera.fy: 516.469215\n"
                       "Camera.cx: 318.643040\nCamera.cy: 255.313989\nCamera.k1: 0.262383\nCamera.k2: -0.953104\n"
                       "Camera.p1: -0.005358\nCamera.p2: 0.002628\nCamera.k3: 1.163314\nCamera.width: 640\n"
                       "Camera.height: 480\nCamera.fps: 30.0\n");
  const auto c = ReadCalibration(p);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_DOUBLE_EQ(c->camera.fx, 517.306408);
  EXPECT_DOUBLE_EQ(c->camera.distortion[4], 1.163314);
  EXPECT_EQ(c->camera.width, 640);
}

TEST(Calibration, OrbSlamSettingsMissingKeyIsAnError) {
  const auto p = Write("orb_bad.yaml", "%YAML:1.0\nCamera.fx: 517.3\nCamera.fy: 516.4\nCamera.cx: 318.6\n");
  const auto c = ReadOrbSlamSettings(p);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("Camera.cy"), std::string::npos) << c.error().message;
}

TEST(Calibration, KittiCalibAndPlain) {
  const auto k = ReadCalibration(Write("calib.txt", "P0: 7.07e+02 0 6.01e+02 0 0 7.07e+02 1.83e+02 0 0 0 1 0\n"));
  ASSERT_TRUE(k) << k.error().message;
  EXPECT_DOUBLE_EQ(k->camera.cx, 601.0);
  EXPECT_EQ(k->camera.width, 0);
  const auto p = ReadCalibration(Write("plain.txt", "335.4 335.3 129.9 99.2 -0.13 0.09 -0.0003 0.0001 0.0\n"));
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_DOUBLE_EQ(p->camera.distortion[0], -0.13);
  const auto bad = ReadKittiCalib(Write("calib_bad.txt", "P0: 1 2 3\n"));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("calib_bad.txt:1:"), std::string::npos) << bad.error().message;
}

TEST(Calibration, EurocSensorYaml) {
  const auto p = Write("sensor.yaml",
                       "%YAML:1.0\nsensor_type: camera\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0, 0, 0.5, 0, 1, 0, 0, "
                       "0, 0, 1, 0, 0, 0, 0, 1]\nrate_hz: 20\nresolution: [752, 480]\ncamera_model: pinhole\n"
                       "intrinsics: [458.654, 457.296, 367.215, 248.375]\ndistortion_model: radial-tangential\n"
                       "distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n");
  const auto c = ReadCalibration(p);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->camera.width, 752);
  EXPECT_DOUBLE_EQ(c->camera.distortion[0], -0.28340811);
  ASSERT_TRUE(c->T_B_C);
  EXPECT_DOUBLE_EQ(c->T_B_C->translation().x(), 0.5);
}

TEST(Calibration, BadInputErrorsNameTheFile) {
  const auto missing = ReadCalibration("/nonexistent/camera.yaml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/camera.yaml"), std::string::npos);
  const auto wrong = ReadRosCameraInfo(Write("short.yaml", "image_width: 10\nimage_height: 10\ncamera_matrix:\n  data: [1, 0, 0]\n"));
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("short.yaml:4"), std::string::npos) << wrong.error().message;
  const auto unknown = ReadCalibration(Write("nothing.yaml", "hello: world\n"));
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("not a calibration format"), std::string::npos);
}

TEST(Calibration, SharedDatasetCalibrations) {
  if (!fs::exists(SharedData())) GTEST_SKIP() << "../shared/data not present";
  const auto euroc = ReadCalibration(SharedData() / "euroc_v101_first30/mav0/cam0/sensor.yaml");
  ASSERT_TRUE(euroc) << euroc.error().message;
  EXPECT_EQ(euroc->camera.width, 752);
  EXPECT_TRUE(euroc->T_B_C.has_value());
  const auto kitti = ReadCalibration(SharedData() / "kitti07_160/calib.txt");
  ASSERT_TRUE(kitti) << kitti.error().message;
  EXPECT_NEAR(kitti->camera.fx, 707.0912, 1e-9);
  const auto ecd = ReadCalibration(SharedData() / "ecd_slider_hdr_close/calib.txt");
  ASSERT_TRUE(ecd) << ecd.error().message;
  const auto ros = ReadCalibration(SharedData() / "tum_fr3_cabinet58/camera.yaml");
  ASSERT_TRUE(ros) << ros.error().message;
  EXPECT_DOUBLE_EQ(ros->camera.fy, 539.2);
}

}  // namespace
}  // namespace tenax
