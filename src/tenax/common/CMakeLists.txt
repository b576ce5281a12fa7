tenax_add_module(common
  SOURCES atomic_file.cc byte_io.cc event_log.cc progress.cc shipped_file.cc text_lines.cc yaml_fields.cc
  PUBLIC_DEPS nlohmann_json::nlohmann_json yaml-cpp spdlog::spdlog
  PRIVATE_DEPS ZLIB::ZLIB)
target_compile_definitions(tenax_common PRIVATE TENAX_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
tenax_add_test(common_test
  SOURCES atomic_file_test.cc yaml_fields_test.cc
  DEPS tenax::common)
