# Integration tests that cross modules.
tenax_add_test(integration_test
  SOURCES simulate_roundtrip_test.cc cli_test.cc
  DEPS tenax::sim tenax::io)
target_compile_definitions(integration_test PRIVATE TENAX_BINARY="$<TARGET_FILE:tenax>")
add_dependencies(integration_test tenax)
