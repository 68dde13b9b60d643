#pragma once
// Shards of a suite (`bench --shard I/N`): a fixed partition of its tasks into N parts,
// so that N benches, on one machine or as the tasks of a Slurm job array, together run
// every task exactly once.
//
// The partition depends on the suite alone (its tasks and their time limits), never on
// the machine or the moment, so every array task computes the same one. Tasks are dealt
// longest time limit first, each to the shard with the least time-limit total so far
// (ties: the lower shard index; among tasks of equal limit, suite order): shards end up
// within one task's limit of each other, which keeps the array's slowest task, and so the
// whole sweep, short.

#include <string>
#include <vector>

#include "reports/bench/bench_suite.hpp"

namespace multigoal {

struct ShardSpec {
  int index = 0;  // 0 <= index < count
  int count = 1;
  bool whole() const { return count == 1; }
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
};

// "I/N" with 0 <= I < N <= kMaxShards. Throws InputError naming --shard.
ShardSpec parse_shard(const std::string& text);
constexpr int kMaxShards = 10000;

// Indices into suite.tasks of the tasks of `shard`, in suite order.
std::vector<int> shard_tasks(const BenchSuite& suite, const ShardSpec& shard);
// Time-limit total of each of `count` shards (what the Slurm time limit is derived from).
std::vector<double> shard_time_limits(const BenchSuite& suite, int count);

}  // namespace multigoal
