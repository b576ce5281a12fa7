tenax_add_module(common
  SOURCES atomic_file.cc event_log.cc progress.cc text_lines.cc yaml_fields.cc
  PUBLIC_DEPS nlohmann_json::nlohmann_json yaml-cpp spdlog::spdlog)
tenax_add_test(common_test
  SOURCES atomic_file_test.cc yaml_fields_test.cc
  DEPS tenax::common)
