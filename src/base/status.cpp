#include "base/status.hpp"

#include <stdexcept>

namespace multigoal {

namespace {
struct Name {
  Status status;
  const char* name;
};
constexpr Name kNames[] = {
    {Status::Optimal, "optimal"},
    {Status::Acceptable, "acceptable"},
    {Status::Inaccurate, "inaccurate"},
    {Status::Infeasible, "infeasible"},
    {Status::IterationLimit, "iteration_limit"},
    {Status::TimeLimit, "time_limit"},
    {Status::NumericalFailure, "numerical_failure"},
    {Status::Interrupted, "interrupted"},
    {Status::NotRun, "not_run"},
};
}  // namespace

const char* to_string(Status status) {
  for (const auto& n : kNames)
    if (n.status == status) return n.name;
  return "unknown";
}

Status status_from_string(const std::string& name) {
  for (const auto& n : kNames)
    if (name == n.name) return n.status;
  throw std::invalid_argument("unknown status '" + name + "'");
}

}  // namespace multigoal
