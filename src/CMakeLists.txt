# The core in layers, one library each; a layer links only the layers below it, so an
# upward call fails to link (tests/check_include_layers.sh checks the includes):
#   base <- model <- nlp <- collocation <- solve,   base <- run
add_library(multigoal_base
  base/status.cpp
  base/search_outcome.cpp
  base/run_control.cpp
  base/option_table.cpp
  base/number_format.cpp
  base/file_write.cpp
  base/known_keys.cpp
  base/gnuplot_quote.cpp
  base/json_fields.cpp
  base/task_failure.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp
)
# The commit is read at every build, not at configure time, so that it follows the tree.
add_custom_target(multigoal_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp -P ${CMAKE_CURRENT_SOURCE_DIR}/base/build_info.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp
  COMMENT "Reading the source commit")
add_dependencies(multigoal_base multigoal_build_info)
target_include_directories(multigoal_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(multigoal_base PUBLIC nlohmann_json::nlohmann_json)
multigoal_light_optimisation(multigoal_base)

add_library(multigoal_model
  model/robot_model.cpp
  model/torque_effort.cpp
  model/instance.cpp
  model/instance_families.cpp
)
target_link_libraries(multigoal_model PUBLIC multigoal_base Eigen3::Eigen)

# Ipopt only here.
add_library(multigoal_nlp nlp/nlp_solve.cpp)
target_link_libraries(multigoal_nlp PUBLIC multigoal_base PRIVATE PkgConfig::IPOPT)

add_library(multigoal_collocation
  collocation/gauss_lobatto.cpp
  collocation/clamped_spline.cpp
  collocation/transcription.cpp
  collocation/mesh_refinement.cpp
  collocation/warm_start.cpp
)
target_link_libraries(multigoal_collocation PUBLIC multigoal_model multigoal_nlp)

# NLopt only here (the surrogate's durations).
add_library(multigoal_solve
  solve/result.cpp
  solve/solve_record.cpp
  solve/tree_search_report.cpp
  solve/energy_surrogate.cpp
  solve/fixed_order_solver.cpp
  solve/verify.cpp
  solve/solve_task.cpp
)
target_link_libraries(multigoal_solve PUBLIC multigoal_collocation PRIVATE PkgConfig::NLOPT)

add_library(multigoal_run
  run/worker_pool.cpp
  run/worker_message.cpp
  run/task_runner.cpp
  run/slurm_jobs.cpp
)
target_link_libraries(multigoal_run PUBLIC multigoal_base)
multigoal_light_optimisation(multigoal_run)

# What the methods build on: every core layer.
add_library(multigoal_core INTERFACE)
target_link_libraries(multigoal_core INTERFACE multigoal_solve multigoal_run)
