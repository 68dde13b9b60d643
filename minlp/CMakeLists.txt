add_library(multigoal_minlp
  assignment_relaxation.cpp
  assignment_state.cpp
  branch_and_bound.cpp
  branch_and_bound_options.cpp
  branch_and_bound_worker.cpp
  relaxation_rounding.cpp
  certificate_check.cpp
  restriction_bound.cpp
  shared_incumbent.cpp
  subset_bound.cpp
  tree_certificate.cpp
  tree_merge.cpp
  tree_on_slurm.cpp
)
target_include_directories(multigoal_minlp PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(multigoal_minlp PUBLIC multigoal_core multigoal_heuristic)

# The real Bonmin on the same MINLP, kept in its own library so that only the parts that
# need it link CoinOR's branch-and-bound stack.
add_library(multigoal_bonmin
  bonmin_minlp.cpp
  run_bonmin.cpp
  bonmin_options.cpp
  bonmin_worker.cpp
)
target_include_directories(multigoal_bonmin PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(multigoal_bonmin PUBLIC multigoal_minlp PRIVATE PkgConfig::BONMIN PkgConfig::IPOPT)
