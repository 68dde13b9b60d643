add_library(multigoal_core
  robot_model.cpp
  status.cpp
  instance.cpp
  known_keys.cpp
  result.cpp
  file_write.cpp
  number_format.cpp
  gnuplot_quote.cpp
  option_table.cpp
  search_outcome.cpp
  run_control.cpp
  clamped_spline.cpp
  gauss_lobatto.cpp
  torque_effort.cpp
  transcription.cpp
  nlp_solve.cpp
  energy_surrogate.cpp
  fixed_order_solver.cpp
  mesh_refinement.cpp
  verify.cpp
  worker_pool.cpp
  worker_message.cpp
  task_runner.cpp
  slurm_jobs.cpp
  warm_start.cpp
  instance_families.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp
)
# The commit is read at every build, not at configure time, so that it follows the tree.
add_custom_target(multigoal_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp
  COMMENT "Reading the source commit")
add_dependencies(multigoal_core multigoal_build_info)
target_include_directories(multigoal_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(multigoal_core
  PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE PkgConfig::IPOPT PkgConfig::NLOPT)
