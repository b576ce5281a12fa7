tenax_add_module(termination
  SOURCES heading_statistics.cc density_evaluation.cc distribution_evaluation.cc floor_projection.cc completeness.cc completeness_plots.cc
  PUBLIC_DEPS tenax::geometry tenax::common opencv_core
  PRIVATE_DEPS tenax::report opencv_imgproc opencv_imgcodecs)
tenax_add_test(termination_test
  SOURCES heading_statistics_test.cc density_evaluation_test.cc distribution_evaluation_test.cc floor_projection_test.cc completeness_test.cc
  DEPS tenax::termination)
