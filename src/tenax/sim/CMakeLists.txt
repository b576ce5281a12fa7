tenax_add_module(sim
  SOURCES sim_options.cc simulator.cc free_space.cc textures.cc drivers.cc faults.cc world_generator.cc floor_plan.cc sim_frame_source.cc recorder.cc query_renderer.cc
  PUBLIC_DEPS tenax::io opencv_core
  PRIVATE_DEPS mujoco::mujoco PkgConfig::OSMESA opencv_imgproc opencv_imgcodecs)
target_compile_definitions(tenax_sim PRIVATE TENAX_SOURCE_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
tenax_add_test(sim_test
  SOURCES simulator_test.cc floor_plan_test.cc faults_test.cc world_generator_test.cc textures_test.cc sim_frame_source_test.cc drivers_test.cc free_space_test.cc
  DEPS tenax::sim opencv_imgproc)
