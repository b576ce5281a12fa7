tenax_add_module(report
  SOURCES plot.cc
  PUBLIC_DEPS opencv_core
  PRIVATE_DEPS opencv_imgproc)
