add_library(multigoal_heuristic
  candidate_orders.cpp
  multistart.cpp
  multistart_report.cpp
  local_search_report.cpp
  surrogate_study.cpp
  order_moves.cpp
  local_search.cpp
  local_search_worker.cpp
  neighbours_by_length.cpp
  surrogate_search.cpp
  window_cache.cpp
  windowed_surrogate.cpp
  local_search_options.cpp
  heuristic.cpp
  tradeoff.cpp
)
target_include_directories(multigoal_heuristic PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(multigoal_heuristic PUBLIC multigoal_core)
