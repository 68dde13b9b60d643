#pragma once
// A method's own report of its run beside the common result (result.hpp): the multi-start's
// candidates, the local search's improvements, a tree search's bound and nodes, a
// baseline's orders. The stages after it read it through its type (report_as); it becomes
// JSON only where the result is written, its keys at the file's top level
// (docs/formats.md, Result).

#include <memory>

#include <nlohmann/json.hpp>

namespace multigoal {

struct MethodReport {
  virtual ~MethodReport() = default;
  // Adds the report's keys to the result's JSON object.
  virtual void write_json(nlohmann::json& result) const = 0;
};

// The result's report when it is a T, else nullptr.
template <typename T, typename R>
const T* report_as(const R& result) {
  return dynamic_cast<const T*>(result.report.get());
}

}  // namespace multigoal
