tenax_add_module(report
  SOURCES plot.cc html_report.cc png_file.cc
  PUBLIC_DEPS opencv_core tenax::common
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs)
tenax_add_test(report_test
  SOURCES html_report_test.cc
  DEPS tenax::report)
