# One test executable per component file tests/test_<component>.cpp.
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
include(GoogleTest)
foreach(source ${test_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE multigoal_bonmin multigoal_minlp multigoal_baselines multigoal_heuristic multigoal_reports multigoal_core GTest::gtest_main)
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
# test_bench writes a version-1 history with SQLite itself, to test the upgrade.
target_link_libraries(test_bench PRIVATE PkgConfig::SQLITE3)
