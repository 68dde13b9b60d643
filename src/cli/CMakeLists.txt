add_executable(multigoal
  main.cpp
  cmd_solve.cpp
  cmd_verify.cpp
  cmd_heuristic.cpp
  cmd_summary.cpp
  cmd_baseline.cpp
  cmd_report.cpp
  cmd_paper.cpp
  cmd_bnb.cpp
  cmd_check_certificate.cpp
  cmd_bonmin.cpp
  cmd_surrogate.cpp
  cmd_generate.cpp
  cmd_bench.cpp
  cmd_tradeoff.cpp
)
target_link_libraries(multigoal PRIVATE multigoal_bonmin multigoal_minlp multigoal_baselines multigoal_heuristic
  multigoal_reports multigoal_core CLI11::CLI11)
multigoal_light_optimisation(multigoal)
# The executable sits at the top of the build tree: build/multigoal.
set_target_properties(multigoal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# The shipped instances and suites, so that `paper` and `bench --suite NAME` find them from
# any working folder (the checkout is where the binary was built from).
target_compile_definitions(multigoal PRIVATE MULTIGOAL_SOURCE_INSTANCES_DIR="${PROJECT_SOURCE_DIR}/instances")
