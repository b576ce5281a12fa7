# Benchmark programs: they print figures; they are not tests (see docs/BENCHMARKS.md).
add_executable(sim_throughput_bench sim_throughput_bench.cc)
target_link_libraries(sim_throughput_bench PRIVATE tenax::sim)
target_compile_options(sim_throughput_bench PRIVATE -Wall -Wextra -Wno-restrict)
set_target_properties(sim_throughput_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
