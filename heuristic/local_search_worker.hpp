#pragma once
// What a worker process of the order improvement does with a task: a batch of surrogate
// estimates ("surrogate"), a surrogate-only search ("surrogate_search"), or a fixed-order
// solve (a SolveTask, solve_task.hpp).

#include "base/run_control.hpp"
#include "heuristic/local_search_options.hpp"
#include "model/instance.hpp"
#include "run/worker_pool.hpp"

namespace multigoal {

// The handler of the worker processes of one order improvement run.
WorkerPool::Handler local_search_worker(const Instance& instance, const LocalSearchOptions& options,
                                        const StopToken& stop);

}  // namespace multigoal
