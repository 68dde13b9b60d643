# libFuzzer harnesses (README.md here): one executable per reader, built with
# MULTIGOAL_FUZZ=ON, which also instruments the libraries for coverage.
set(links_fuzz_instance multigoal_core)
set(links_fuzz_result multigoal_core)
set(links_fuzz_suite multigoal_bench)
set(links_fuzz_worker_message multigoal_core)

foreach(name fuzz_instance fuzz_result fuzz_suite fuzz_worker_message)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${links_${name}})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_compile_definitions(fuzz_suite PRIVATE MULTIGOAL_SUITES_DIR="${PROJECT_SOURCE_DIR}/instances/suites")
add_custom_target(multigoal_fuzzers DEPENDS fuzz_instance fuzz_result fuzz_suite fuzz_worker_message)
