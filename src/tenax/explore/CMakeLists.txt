tenax_add_module(explore
  SOURCES closed_loop.cc coverage.cc drive_runner.cc slam_runner.cc submap_revisits.cc relocalization_runner.cc explore_runner.cc termination_experiment.cc map_grading.cc relocalization_by_cell.cc
  PUBLIC_DEPS tenax::control tenax::sim tenax::vlm tenax::termination tenax::report
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs)
tenax_add_test(explore_test
  SOURCES coverage_test.cc drive_runner_test.cc map_grading_test.cc submap_revisits_test.cc
  DEPS tenax::explore)
