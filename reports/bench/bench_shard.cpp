#include "reports/bench/bench_shard.hpp"

#include <algorithm>
#include <numeric>

#include "model/instance.hpp"

namespace multigoal {

namespace {

// Shard of every task of the suite.
std::vector<int> assign(const BenchSuite& suite, int count) {
  const std::size_t n = suite.tasks.size();
  std::vector<int> by_limit(n);
  std::iota(by_limit.begin(), by_limit.end(), 0);
  auto limit = [&suite](int t) { return suite.methods[suite.tasks[t].method].time_limit_s; };
  std::stable_sort(by_limit.begin(), by_limit.end(), [&](int a, int b) { return limit(a) > limit(b); });
  std::vector<double> load(count, 0.0);
  std::vector<int> shard_of(n, 0);
  for (int t : by_limit) {
    const int s = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
    shard_of[t] = s;
    load[s] += limit(t);
  }
  return shard_of;
}

}  // namespace

ShardSpec parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  ShardSpec s;
  std::size_t used_i = 0, used_n = 0;
  try {
    if (slash == std::string::npos || text.find_first_not_of("0123456789/") != std::string::npos) throw InputError("");
    s.index = std::stoi(text.substr(0, slash), &used_i);
    s.count = std::stoi(text.substr(slash + 1), &used_n);
  } catch (const std::exception&) {
    used_i = used_n = 0;
  }
  if (used_i == 0 || used_i != slash || used_n == 0 || slash + 1 + used_n != text.size())
    throw InputError("--shard: '" + text + "' is not I/N (e.g. 0/4, the first of four shards)");
  if (s.count < 1 || s.count > kMaxShards)
    throw InputError("--shard: N must be in [1, " + std::to_string(kMaxShards) + "], got " + std::to_string(s.count));
  if (s.index < 0 || s.index >= s.count)
    throw InputError("--shard: I must be in [0, N-1] = [0, " + std::to_string(s.count - 1) + "], got " +
                     std::to_string(s.index));
  return s;
}

std::vector<int> shard_tasks(const BenchSuite& suite, const ShardSpec& shard) {
  const std::vector<int> shard_of = assign(suite, shard.count);
  std::vector<int> mine;
  for (std::size_t t = 0; t < shard_of.size(); ++t)
    if (shard_of[t] == shard.index) mine.push_back(static_cast<int>(t));
  return mine;
}

std::vector<double> shard_time_limits(const BenchSuite& suite, int count) {
  const std::vector<int> shard_of = assign(suite, count);
  std::vector<double> total(count, 0.0);
  for (std::size_t t = 0; t < shard_of.size(); ++t)
    total[shard_of[t]] += suite.methods[suite.tasks[t].method].time_limit_s;
  return total;
}

}  // namespace multigoal
