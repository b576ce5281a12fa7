tenax_add_module(report
  SOURCES plot.cc html_report.cc
  PUBLIC_DEPS opencv_core
  PRIVATE_DEPS opencv_imgproc)
tenax_add_test(report_test
  SOURCES html_report_test.cc
  DEPS tenax::report)
