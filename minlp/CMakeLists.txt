add_library(multigoal_minlp
  assignment_relaxation.cpp
  branch_and_bound.cpp
)
target_include_directories(multigoal_minlp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(multigoal_minlp PUBLIC multigoal_core)
