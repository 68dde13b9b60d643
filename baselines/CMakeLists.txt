add_library(multigoal_baselines
  order_baselines.cpp
  run_baseline.cpp
  baseline_report.cpp
)
target_include_directories(multigoal_baselines PUBLIC ${PROJECT_SOURCE_DIR})
# multigoal_heuristic: total_turning_angle and SplitMix64 (candidate_orders.hpp).
target_link_libraries(multigoal_baselines PUBLIC multigoal_heuristic multigoal_core)
