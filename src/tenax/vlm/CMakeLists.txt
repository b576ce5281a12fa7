tenax_add_module(vlm
  SOURCES features.cc two_view.cc bundle_adjustment.cc map.cc ground_scale.cc front_end.cc vocabulary.cc vocabulary_training.cc keyframe_database.cc constraint_builder.cc pose_graph.cc pnp.cc back_end.cc map_file.cc planar_pose.cc relocalizer.cc plane_support.cc point_support.cc map_refinement.cc epipolar_search.cc ground_motion_prior.cc floor_scale.cc leftover_merges.cc floor_points.cc pure_rotation.cc
  PUBLIC_DEPS tenax::camera tenax::geometry tenax::io tenax::common opencv_core opencv_features2d
  PRIVATE_DEPS tenax::report opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_video Ceres::ceres ZLIB::ZLIB TBB::tbb)
tenax_add_test(vlm_test
  SOURCES two_view_test.cc front_end_test.cc ground_scale_test.cc features_test.cc vocabulary_test.cc constraint_builder_test.cc planar_pose_test.cc place_recognition_test.cc pose_graph_test.cc back_end_test.cc map_file_test.cc map_refinement_test.cc epipolar_search_test.cc plane_support_test.cc ground_motion_prior_test.cc floor_scale_test.cc floor_points_test.cc pure_rotation_test.cc
  DEPS tenax::vlm tenax::sim opencv_imgproc opencv_imgcodecs opencv_calib3d)
