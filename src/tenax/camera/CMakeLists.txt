tenax_add_module(camera
  SOURCES pinhole_camera.cc calibration_io.cc
  PUBLIC_DEPS tenax::geometry
  PRIVATE_DEPS opencv_core opencv_calib3d yaml-cpp)
tenax_add_test(camera_test
  SOURCES pinhole_camera_test.cc calibration_io_test.cc
  DEPS tenax::camera opencv_core opencv_calib3d)
