# One test executable per component file tests/test_<component>.cpp, linked with the
# library it tests and no more (each library brings what it depends on), so that a test
# reaching past its layer fails to link. test_support.hpp needs multigoal_heuristic
# (SplitMix64), and tests of the command line only run the binary.
set(links_test_assignment_state multigoal_minlp)
set(links_test_bad_input multigoal_heuristic)  # test_support.hpp
set(links_test_baselines multigoal_baselines)
set(links_test_bench multigoal_reports multigoal_heuristic PkgConfig::SQLITE3)  # SQLite: writes a version-1 history itself
set(links_test_bench_tools multigoal_reports multigoal_heuristic)  # test_support.hpp
set(links_test_bench_shard multigoal_bench multigoal_heuristic)
set(links_test_bnb_cli multigoal_heuristic)
set(links_test_bonmin multigoal_bonmin)
set(links_test_browser multigoal_heuristic)  # test_support.hpp; runs the binary and Chromium
set(links_test_branch_and_bound multigoal_minlp)
set(links_test_candidate_orders multigoal_heuristic)
set(links_test_certificate multigoal_minlp)
set(links_test_cli multigoal_heuristic)
set(links_test_collocation multigoal_core)
set(links_test_energy_surrogate multigoal_heuristic)  # test_support.hpp; the surrogate itself is in multigoal_core
set(links_test_history_dashboard multigoal_reports multigoal_heuristic)  # test_support.hpp
set(links_test_instance multigoal_core)
set(links_test_instance_families multigoal_core)
set(links_test_limits multigoal_core)
set(links_test_local_search multigoal_heuristic)
set(links_test_mesh_refinement multigoal_heuristic)
set(links_test_minlp_relaxation multigoal_minlp)
set(links_test_multistart multigoal_heuristic)
set(links_test_option_table multigoal_bonmin multigoal_baselines multigoal_reports CLI11::CLI11)  # every method's and tool's table, and the flags
set(links_test_order_moves multigoal_heuristic)
set(links_test_quoted_energies multigoal_heuristic)  # test_support.hpp; runs the binary
set(links_test_paper_suite multigoal_bench multigoal_baselines multigoal_heuristic)
set(links_test_report multigoal_reports)
set(links_test_restriction_bound multigoal_minlp)
set(links_test_robot_model multigoal_core)
set(links_test_robustness multigoal_bench multigoal_heuristic)
set(links_test_slurm multigoal_reports multigoal_heuristic)
set(links_test_solve multigoal_heuristic)
set(links_test_solve_task multigoal_core)
set(links_test_subset_bound multigoal_minlp)
set(links_test_surrogate_study multigoal_heuristic)
set(links_test_windowed_surrogate multigoal_heuristic)
set(links_test_tradeoff multigoal_heuristic)
set(links_test_tree_merge multigoal_minlp)
set(links_test_verify multigoal_core)
set(links_test_warm_start multigoal_heuristic)
set(links_test_worker_pool multigoal_core)

file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
include(GoogleTest)
foreach(source ${test_sources})
  get_filename_component(name ${source} NAME_WE)
  if(NOT DEFINED links_${name})
    message(FATAL_ERROR "tests/CMakeLists.txt: say what ${name} links (set(links_${name} ...))")
  endif()
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${links_${name}} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MULTIGOAL_INSTANCES_DIR="${PROJECT_SOURCE_DIR}/instances"
    MULTIGOAL_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    MULTIGOAL_BINARY="$<TARGET_FILE:multigoal>")
  if(name STREQUAL "test_slurm")
    # A real Slurm runs array tasks on every core of this machine: alone, so that neither
    # it nor the tests beside it are starved.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()

if(MULTIGOAL_FUZZ)
  add_subdirectory(fuzz)
endif()

# The include rule of docs/architecture.md: includes name their folder and none runs upward.
add_test(NAME include_layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_include_layers.sh ${PROJECT_SOURCE_DIR})
