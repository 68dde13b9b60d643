#include "base/task_failure.hpp"

#include "base/json_fields.hpp"

namespace multigoal {

nlohmann::json task_failures_to_json(const std::vector<TaskFailure>& failures) {
  nlohmann::json tasks = nlohmann::json::array();
  for (const auto& f : failures) {
    tasks.push_back({{"task", f.ticket}, {"failure", f.failure}});
    if (!f.stage.empty()) tasks.back()["stage"] = f.stage;
  }
  return {{"count", failures.size()}, {"tasks", tasks}};
}

std::vector<TaskFailure> task_failures_from_json(const nlohmann::json& j) {
  const JsonFields record(j, "task_failures.");
  record.known({"count", "tasks"});
  std::vector<TaskFailure> out;
  if (!record.has("tasks")) return out;
  for (const nlohmann::json& t : record.array("tasks")) {
    const JsonFields task(t, "task_failures.tasks[].");
    task.known({"task", "failure", "stage"});
    TaskFailure f;
    task.get("task", f.ticket);
    task.get("failure", f.failure);
    task.get("stage", f.stage);
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace multigoal
