# Micro-benchmarks of the hot paths (Google Benchmark); not part of the test suite.
add_executable(multigoal_benchmarks bench_hot_paths.cpp)
target_link_libraries(multigoal_benchmarks PRIVATE multigoal_heuristic multigoal_core benchmark::benchmark)
target_compile_definitions(multigoal_benchmarks PRIVATE MULTIGOAL_INSTANCES_DIR="${PROJECT_SOURCE_DIR}/instances")
