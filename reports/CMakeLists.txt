add_subdirectory(bench)

add_library(multigoal_reports
  results_table.cpp
  report_data.cpp
  report_figures.cpp
  report_write.cpp
  text_escape.cpp
  history_report.cpp
  history_figures.cpp
)
target_include_directories(multigoal_reports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(multigoal_reports PUBLIC multigoal_bench multigoal_core)
multigoal_light_optimisation(multigoal_reports)
