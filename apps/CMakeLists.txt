# The tenax command line: one file per subcommand, wiring only.
add_executable(tenax main.cc simulate_command.cc world_command.cc dataset_command.cc segment_command.cc drive_command.cc slam_command.cc vocabulary_command.cc relocalize_command.cc explore_command.cc experiment_command.cc closed_loop_args.cc completeness_args.cc fault_tolerance_args.cc map_command.cc)
target_link_libraries(tenax PRIVATE tenax::explore tenax::vlm tenax::sim tenax::io CLI11::CLI11 opencv_imgcodecs)
target_compile_options(tenax PRIVATE -Wall -Wextra -Wno-restrict)
set_target_properties(tenax PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS tenax RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/worlds/ DESTINATION share/tenax/worlds FILES_MATCHING PATTERN "*.xml")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION share/tenax/models FILES_MATCHING PATTERN "*.onnx" PATTERN "*.json" PATTERN "*.tnxv")
