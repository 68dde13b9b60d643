#include "solve/solve_record.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "base/input_error.hpp"
#include "base/json_fields.hpp"

namespace multigoal {

using nlohmann::json;

namespace {

constexpr const char* kRefinedPrefix = "refined_solve_";

const char* outcome_name(MeshOutcome o) {
  switch (o) {
    case MeshOutcome::Met: return "met";
    case MeshOutcome::Off: return "off";
    case MeshOutcome::NotSolved: return "not_solved";
    case MeshOutcome::SegmentCap: return "segment_cap";
    case MeshOutcome::PassCap: return "pass_cap";
    case MeshOutcome::TimeLimit: return "time_limit";
    case MeshOutcome::Interrupted: return "interrupted";
    case MeshOutcome::RefinedSolveFailed: return kRefinedPrefix;
  }
  return "?";
}

void outcome_from_string(const std::string& name, MeshRecord& mesh) {
  for (MeshOutcome o : {MeshOutcome::Met, MeshOutcome::Off, MeshOutcome::NotSolved, MeshOutcome::SegmentCap,
                        MeshOutcome::PassCap, MeshOutcome::TimeLimit, MeshOutcome::Interrupted})
    if (name == outcome_name(o)) {
      mesh.outcome = o;
      return;
    }
  if (name.rfind(kRefinedPrefix, 0) == 0) {
    try {
      mesh.refined_status = status_from_string(name.substr(std::string(kRefinedPrefix).size()));
      mesh.outcome = MeshOutcome::RefinedSolveFailed;
      return;
    } catch (const std::invalid_argument&) {
    }
  }
  throw InputError("result: solver.mesh.outcome: unknown outcome \"" + name + "\"");
}

json status_energy(Status s, double e) { return {{"status", to_string(s)}, {"energy", has_solution(s) ? json(e) : json(nullptr)}}; }

void read_status_energy(const JsonFields& r, const char* key, Status& s, double& e) {
  if (!r.has(key)) return;
  const JsonFields sub = r.fields(key);
  sub.known({"status", "energy"});
  std::string name = to_string(s);
  sub.get("status", name);
  try {
    s = status_from_string(name);
  } catch (const std::invalid_argument& ex) {
    throw InputError(sub.path() + "status: " + ex.what());
  }
  e = std::nan("");
  sub.get("energy", e);
}

std::string segments_range(const std::vector<int>& segments) {
  if (segments.empty()) return "?";
  const auto [lo, hi] = std::minmax_element(segments.begin(), segments.end());
  return *lo == *hi ? std::to_string(*lo) : std::to_string(*lo) + "-" + std::to_string(*hi);
}

}  // namespace

std::string to_string(const MeshRecord& mesh) {
  if (mesh.outcome == MeshOutcome::RefinedSolveFailed) return kRefinedPrefix + std::string(to_string(mesh.refined_status));
  return outcome_name(mesh.outcome);
}

json solve_record_to_json(const SolveRecord& s) {
  json j = json::object();
  if (!s.name.empty()) {
    j = {{"name", s.name},
         {"ipopt_status", s.ipopt_status},
         {"iterations", s.iterations},
         {"inertia_corrections", s.inertia_corrections},
         {"initial_guess", s.initial_guess},
         {"objective", s.objective},
         {"constraint_violation", s.constraint_violation},
         {"variables", s.variables},
         {"constraints", s.constraints},
         {"solve_time_s", s.solve_time_s}};
  }
  if (!s.options.empty()) j["options"] = s.options;
  if (s.mesh) {
    const MeshRecord& m = *s.mesh;
    json passes = json::array();
    for (const MeshPass& p : m.passes)
      passes.push_back({{"segments", p.segments},
                        {"energy", p.energy},
                        {"iterations", p.iterations},
                        {"max_drift_m", p.max_drift_m},
                        {"energy_gap_relative", p.energy_gap_relative},
                        {"worst_ratio", p.worst_ratio},
                        {"limit_violation_relative", p.limit_violation_relative},
                        {"phases_over", p.phases_over}});
    j["mesh"] = {{"outcome", to_string(m)},
                 {"tolerance", m.tolerance},
                 {"worst_ratio", m.worst_ratio},
                 {"segments", m.segments},
                 {"segments_range", segments_range(m.segments)},
                 {"cold_restarts", m.cold_restarts},
                 {"passes", passes}};
  }
  if (s.branches) {
    const BranchChoice& b = *s.branches;
    j["branches"] = {{"chosen", b.nearest_chosen ? "nearest" : "instance"},
                     {"instance", status_energy(b.instance_status, b.instance_energy)},
                     {"nearest", status_energy(b.nearest_status, b.nearest_energy)}};
  }
  return j;
}

SolveRecord solve_record_from_json(const json& j) {
  SolveRecord s;
  const JsonFields r(j, "result: solver.");
  r.known({"name", "ipopt_status", "iterations", "inertia_corrections", "initial_guess", "objective",
           "constraint_violation", "variables", "constraints", "solve_time_s", "options", "mesh", "branches"});
  r.get("name", s.name);
  r.get("ipopt_status", s.ipopt_status);
  r.get("iterations", s.iterations);
  r.get("inertia_corrections", s.inertia_corrections);
  r.get("initial_guess", s.initial_guess);
  r.get("objective", s.objective);
  r.get("constraint_violation", s.constraint_violation);
  r.get("variables", s.variables);
  r.get("constraints", s.constraints);
  r.get("solve_time_s", s.solve_time_s);
  if (r.has("options")) s.options = r.object("options");
  if (r.has("mesh")) {
    const JsonFields m = r.fields("mesh");
    m.known({"outcome", "tolerance", "worst_ratio", "segments", "segments_range", "cold_restarts", "passes"});
    MeshRecord mesh;
    std::string outcome = "off";
    m.get("outcome", outcome);
    outcome_from_string(outcome, mesh);
    m.get("tolerance", mesh.tolerance);
    m.get("worst_ratio", mesh.worst_ratio);
    m.get("segments", mesh.segments);
    m.get("cold_restarts", mesh.cold_restarts);
    if (m.has("passes")) {
      for (const json& pj : m.array("passes")) {
        const JsonFields p(pj, m.path() + "passes[].");
        p.known({"segments", "energy", "iterations", "max_drift_m", "energy_gap_relative", "worst_ratio",
                 "limit_violation_relative", "phases_over"});
        MeshPass pass;
        p.get("segments", pass.segments);
        p.get("energy", pass.energy);
        p.get("iterations", pass.iterations);
        p.get("max_drift_m", pass.max_drift_m);
        p.get("energy_gap_relative", pass.energy_gap_relative);
        p.get("worst_ratio", pass.worst_ratio);
        p.get("limit_violation_relative", pass.limit_violation_relative);
        p.get("phases_over", pass.phases_over);
        mesh.passes.push_back(std::move(pass));
      }
    }
    s.mesh = std::move(mesh);
  }
  if (r.has("branches")) {
    const JsonFields b = r.fields("branches");
    b.known({"chosen", "instance", "nearest"});
    BranchChoice choice;
    std::string chosen = "instance";
    b.get("chosen", chosen);
    if (chosen != "instance" && chosen != "nearest")
      throw InputError("result: solver.branches.chosen: expected \"instance\" or \"nearest\", got \"" + chosen + "\"");
    choice.nearest_chosen = chosen == "nearest";
    read_status_energy(b, "instance", choice.instance_status, choice.instance_energy);
    read_status_energy(b, "nearest", choice.nearest_status, choice.nearest_energy);
    s.branches = choice;
  }
  return s;
}

std::string describe_mesh(const MeshRecord& mesh) {
  if (mesh.outcome == MeshOutcome::Off) return "uniform (refinement off), no accuracy check";
  const int passes = static_cast<int>(mesh.passes.size());
  const std::string outcome = to_string(mesh);
  char line[256];
  std::snprintf(line, sizeof line, "tolerance %.3g %s after %d pass%s, segments %s per phase (worst phase at %.2g of tolerance)",
                mesh.tolerance, mesh.outcome == MeshOutcome::Met ? "met" : ("NOT met: " + outcome).c_str(), passes,
                passes == 1 ? "" : "es", segments_range(mesh.segments).c_str(), mesh.worst_ratio);
  return line;
}

}  // namespace multigoal
