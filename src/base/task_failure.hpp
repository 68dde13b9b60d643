#pragma once
// A task a worker pool lost (its worker died or broke the protocol), as the searches'
// reports list them: the search goes on without it and says so.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace multigoal {

struct TaskFailure {
  int ticket = -1;
  std::string failure;  // the pool's words: "worker process killed by signal 9 (Killed)", ...
  std::string stage;    // of a search of stages ("local search"); empty when it has one
};

// {"count": n, "tasks": [{"task", "failure"[, "stage"]}...]}
nlohmann::json task_failures_to_json(const std::vector<TaskFailure>& failures);
std::vector<TaskFailure> task_failures_from_json(const nlohmann::json& j);  // throws InputError

}  // namespace multigoal
