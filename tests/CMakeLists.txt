# One test executable per component file tests/test_<component>.cpp.
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
include(GoogleTest)
foreach(source ${test_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE multigoal_bonmin multigoal_minlp multigoal_baselines multigoal_heuristic multigoal_reports multigoal_core GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MULTIGOAL_INSTANCES_DIR="${PROJECT_SOURCE_DIR}/instances"
    MULTIGOAL_BINARY="$<TARGET_FILE:multigoal>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
# test_bench writes a version-1 history with SQLite itself, to test the upgrade.
target_link_libraries(test_bench PRIVATE PkgConfig::SQLITE3)
