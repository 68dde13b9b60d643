add_executable(multigoal
  main.cpp
  cmd_solve.cpp
  cmd_verify.cpp
)
target_link_libraries(multigoal PRIVATE multigoal_core CLI11::CLI11)
