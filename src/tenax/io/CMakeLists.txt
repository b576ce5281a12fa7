tenax_add_module(io
  SOURCES list_frame_source.cc datasets.cc tum_dataset_writer.cc
  PUBLIC_DEPS tenax::camera opencv_core
  PRIVATE_DEPS opencv_imgcodecs opencv_imgproc opencv_videoio)
tenax_add_test(io_test
  SOURCES datasets_test.cc tum_dataset_writer_test.cc
  DEPS tenax::io opencv_imgcodecs opencv_videoio)
