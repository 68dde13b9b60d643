#include "solve/result.hpp"

#include <unistd.h>

#include <algorithm>
#include <utility>
#include <cerrno>
#include <climits>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>

#include "base/build_info.hpp"
#include "base/file_write.hpp"
#include "base/known_keys.hpp"
#include "solve/tree_search_report.hpp"

namespace multigoal {

using nlohmann::json;

Result unsolved_result(const Instance& instance, std::vector<int> order, Status status) {
  Result r;
  r.instance = instance;
  r.status = status;
  r.order = std::move(order);
  r.energy = std::nan("");
  return r;
}

std::string status_label(const Result& r) {
  // Without a solution the status already says why (time_limit, interrupted, ...).
  if (!r.search || *r.search == SearchOutcome::Complete || !has_solution(r.status)) return to_string(r.status);
  return std::string(to_string(*r.search)) + " (order " + to_string(r.status) + ")";
}

json result_to_json(const Result& r) {
  json j;
  j["instance"] = instance_to_json(r.instance);
  j["instance_fingerprint"] = instance_fingerprint(r.instance);
  j["provenance"] = {{"program", "multigoal"}, {"version", build_version()}, {"commit", build_commit()}};
  j["method"] = r.method;
  j["status"] = to_string(r.status);
  if (r.search) j["search_outcome"] = to_string(*r.search);
  j["order"] = r.order;
  j["energy"] = r.energy;
  j["passage_times"] = r.passage_times;
  if (!r.visit_elbows.empty()) {
    json elbows = json::array();
    for (Elbow e : r.visit_elbows) elbows.push_back(to_string(e));
    j["visit_elbows"] = elbows;
  }
  j["wall_time_s"] = r.wall_time_s;
  j["nlp_solves"] = r.nlp_solves;
  j["solver"] = solve_record_to_json(r.solver);
  if (!r.order_source.empty()) j["order_source"] = r.order_source;
  const auto& tr = r.trajectory;
  j["trajectory"] = {{"t", tr.t},       {"q1", tr.q1},     {"q2", tr.q2},    {"dq1", tr.dq1},
                     {"dq2", tr.dq2},   {"tau1", tr.tau1}, {"tau2", tr.tau2}};
  if (r.report) r.report->write_json(j);
  return j;
}

namespace {

const json& field(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end()) throw InputError(std::string("result: missing field '") + key + "'");
  return *it;
}

template <typename T>
T get_as(const json& j, const char* key) {
  try {
    return field(j, key).get<T>();
  } catch (const json::exception& e) {
    throw InputError(std::string("result: field '") + key + "' has the wrong type: " + e.what());
  }
}

// An int field: an integer in int's range. nlohmann's get<int>() converts any number,
// and converting a double out of int's range is undefined behaviour.
int int_of(const json& v, const std::string& key) {
  if (!v.is_number_integer() || (v.is_number_unsigned() && v.get<std::uint64_t>() > INT_MAX) ||
      (!v.is_number_unsigned() && (v.get<std::int64_t>() < INT_MIN || v.get<std::int64_t>() > INT_MAX)))
    throw InputError("result: field '" + key + "' must be an integer, got " + v.dump());
  return static_cast<int>(v.get<std::int64_t>());
}

std::vector<int> int_list_of(const json& j, const char* key) {
  const json& v = field(j, key);
  if (!v.is_array()) throw InputError(std::string("result: field '") + key + "' must be an array of integers");
  std::vector<int> out;
  for (const json& item : v) out.push_back(int_of(item, key));
  return out;
}

// Every field but the instance, which `r` holds already.
Result result_fields_from_json(const json& j, Result r) {
  // Older results have no fingerprint; one that is there must be the instance's own, or
  // the instance was edited after the run and the numbers belong to another problem.
  if (j.contains("instance_fingerprint")) {
    const std::string written = get_as<std::string>(j, "instance_fingerprint");
    const std::string actual = instance_fingerprint(r.instance);
    if (written != actual)
      throw InputError("result: instance_fingerprint " + written + " is not that of its instance (" + actual +
                       "): the instance was changed after the run");
  }
  r.method = get_as<std::string>(j, "method");
  try {
    r.status = status_from_string(get_as<std::string>(j, "status"));
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("result: status: ") + e.what());
  }
  if (j.contains("search_outcome")) {
    try {
      r.search = search_outcome_from_string(get_as<std::string>(j, "search_outcome"));
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("result: search_outcome: ") + e.what());
    }
  }
  r.order = int_list_of(j, "order");
  // An unsolved result has no energy: written as null, read back as NaN.
  r.energy = field(j, "energy").is_null() ? std::nan("") : get_as<double>(j, "energy");
  r.passage_times = get_as<std::vector<double>>(j, "passage_times");
  if (j.contains("visit_elbows")) {
    for (const auto& name : get_as<std::vector<std::string>>(j, "visit_elbows")) {
      if (name != "down" && name != "up")
        throw InputError("result: visit_elbows: expected \"down\" or \"up\", got \"" + name + "\"");
      r.visit_elbows.push_back(name == "down" ? Elbow::Down : Elbow::Up);
    }
  }
  if (j.contains("wall_time_s")) r.wall_time_s = get_as<double>(j, "wall_time_s");
  if (j.contains("nlp_solves")) r.nlp_solves = int_of(j["nlp_solves"], "nlp_solves");
  if (j.contains("solver")) r.solver = solve_record_from_json(j["solver"]);
  if (j.contains("order_source")) r.order_source = get_as<std::string>(j, "order_source");
  const json& tj = field(j, "trajectory");
  if (!tj.is_object()) throw InputError("result: trajectory must be an object");
  reject_unknown_keys(tj, {"t", "q1", "q2", "dq1", "dq2", "tau1", "tau2"}, "result: trajectory.");
  auto& tr = r.trajectory;
  tr.t = get_as<std::vector<double>>(tj, "t");
  tr.q1 = get_as<std::vector<double>>(tj, "q1");
  tr.q2 = get_as<std::vector<double>>(tj, "q2");
  tr.dq1 = get_as<std::vector<double>>(tj, "dq1");
  tr.dq2 = get_as<std::vector<double>>(tj, "dq2");
  tr.tau1 = get_as<std::vector<double>>(tj, "tau1");
  tr.tau2 = get_as<std::vector<double>>(tj, "tau2");
  // Methods add their own top-level keys (docs/formats.md, Result), so an unknown key is
  // let be; one a letter or two away from a contract key is a typo of it and refused.
  static const std::initializer_list<const char*> kKnown = {
      "instance",    "instance_fingerprint", "provenance", "method",     "status", "search_outcome",
      "order",       "energy",               "passage_times", "visit_elbows", "wall_time_s", "nlp_solves",
      "solver",      "trajectory",           "order_source"};
  for (const auto& [key, value] : j.items()) {
    if (std::any_of(kKnown.begin(), kKnown.end(), [&key = key](const char* k) { return key == k; })) continue;
    // The one method key near a contract key: the baseline's count of orders solved.
    const char* typo_of = key == "solved" ? nullptr : nearest_key(key, kKnown);
    if (typo_of)
      throw InputError("result: " + key + ": unknown key (did you mean \"" + typo_of + "\"?)");
  }
  if (is_tree_search_method(r.method)) r.report = std::make_shared<TreeSearchReport>(tree_search_report_from_json(j));
  return r;
}

}  // namespace

Result result_from_json(const json& j) {
  if (!j.is_object()) throw InputError("result: expected a JSON object");
  Result r;
  r.instance = instance_from_json(field(j, "instance"));
  return result_fields_from_json(j, std::move(r));
}

Result result_from_json(const json& j, const Instance& instance) {
  if (!j.is_object()) throw InputError("result: expected a JSON object");
  if (j.contains("instance")) throw InputError("result: instance: not expected here, the reader has it");
  Result r;
  r.instance = instance;
  return result_fields_from_json(j, std::move(r));
}

json read_json_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(what + " '" + path + "' is a folder");
  std::ifstream in(path);
  if (!in) throw InputError("cannot read " + what + " '" + path + "': " + std::strerror(errno));
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw InputError(what + " '" + path + "' is not valid JSON: " + e.what());
  }
  return j;
}

Result load_result(const std::string& path) {
  const json j = read_json_file(path, "result file");
  try {
    return result_from_json(j);
  } catch (const InputError& e) {
    throw InputError("'" + path + "': " + e.what());
  }
}

void write_json_file(const std::string& path, const json& j) { write_file_atomically(path, j.dump(1) + "\n"); }

void write_json_file_or_rescue(const std::string& path, const json& j) { write_file_or_rescue(path, j.dump(1) + "\n"); }

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace multigoal
