# The benchmark system: suites (what to run), the runner (child processes under time
# limits), the SQLite history (what ran), shards and their merge, Slurm job arrays.
add_library(multigoal_bench
  bench_suite.cpp
  bench_history.cpp
  bench_runner.cpp
  child_process.cpp
  machine_info.cpp
  bench_shard.cpp
  bench_merge.cpp
  slurm_array.cpp
)
target_include_directories(multigoal_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(multigoal_bench PUBLIC multigoal_core PRIVATE PkgConfig::SQLITE3)
multigoal_light_optimisation(multigoal_bench)
