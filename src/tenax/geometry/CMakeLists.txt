tenax_add_module(geometry
  SOURCES se3.cc alignment.cc trajectory.cc
  PUBLIC_DEPS tenax::common Eigen3::Eigen)
tenax_add_test(geometry_test
  SOURCES se3_test.cc alignment_test.cc trajectory_test.cc
  DEPS tenax::geometry)
