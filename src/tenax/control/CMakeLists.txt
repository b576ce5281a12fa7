tenax_add_module(control
  SOURCES ground_segmenter.cc goal_planner.cc obstacle_memory.cc free_floor_memory.cc stuck_detector.cc confinement_detector.cc wall_follower.cc active_controller.cc
  PUBLIC_DEPS tenax::camera opencv_core
  PRIVATE_DEPS tenax::common opencv_imgproc opencv_dnn)
tenax_add_test(control_test
  SOURCES goal_planner_test.cc obstacle_memory_test.cc free_floor_memory_test.cc active_controller_test.cc ground_segmenter_test.cc stuck_detector_test.cc confinement_detector_test.cc wall_follower_test.cc
  DEPS tenax::control tenax::sim opencv_imgproc)
