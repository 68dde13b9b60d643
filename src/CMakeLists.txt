add_library(multigoal_core
  robot_model.cpp
  status.cpp
  instance.cpp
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
  task_runner.cpp
  warm_start.cpp
  instance_families.cpp
)
target_include_directories(multigoal_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(multigoal_core
  PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE PkgConfig::IPOPT PkgConfig::NLOPT)
