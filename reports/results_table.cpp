#include "reports/results_table.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "reports/report_common.hpp"
#include "reports/text_escape.hpp"

namespace multigoal {

namespace {

double peak_abs(const std::vector<double>& v) {
  double peak = 0.0;
  for (double x : v) peak = std::isnan(x) || std::isnan(peak) ? NAN : std::max(peak, std::abs(x));
  return peak;
}

// The peaks and shares of a solved row, from its samples; none when the samples are not
// one consistent set.
void add_peaks(ResultRow& row) {
  const SampledTrajectory& tr = row.result.trajectory;
  const std::size_t n = tr.size();
  if (n == 0 || tr.tau1.size() != n || tr.tau2.size() != n || tr.dq1.size() != n || tr.dq2.size() != n) return;
  const JointLimits& limits = row.result.instance.robot.limits;
  row.peak_torque = peak_of(tr.tau1, tr.tau2);
  row.peak_speed = peak_of(tr.dq1, tr.dq2);
  row.torque_share = share_of_limit(tr.tau1, tr.tau2, limits.torque);
  row.speed_share = share_of_limit(tr.dq1, tr.dq2, limits.speed);
}

ResultRow verified_row(const std::string& file, Result result, const VerifyOptions& verify) {
  ResultRow row;
  row.file = file;
  row.result = std::move(result);
  row.solved = has_solution(row.result.status) && std::isfinite(row.result.energy);
  if (!row.solved) {
    row.verify_note = std::string("no solution (status ") + to_string(row.result.status) + ")";
    return row;
  }
  add_peaks(row);
  try {
    const VerifyReport rep = verify_result(row.result, verify);
    row.verified = rep.passed;
    if (!rep.passed) row.verify_note = "verify failed: " + (rep.failures.empty() ? "" : rep.failures.front());
    row.limits_checked = rep.torque_limit || rep.speed_limit || rep.position_limit;
    const std::pair<const char*, const std::optional<LimitCheck>*> checks[] = {
        {"torque", &rep.torque_limit}, {"speed", &rep.speed_limit}, {"position", &rep.position_limit}};
    for (const auto& [kind, check] : checks)
      if (*check && !(*check)->passed) row.limits_violated.push_back(kind);
  } catch (const std::exception& e) {
    row.verify_note = std::string("verify failed: ") + e.what();
  }
  return row;
}

// Two different problems under one name (a t_final edited, a waypoint moved) must not
// share a best known energy: each gets its own name.
void separate_instances_sharing_a_name(ResultsTable& table) {
  std::map<std::string, std::vector<std::string>> fingerprints;  // name -> distinct, in input order
  std::vector<std::string> of_row;
  for (const auto& row : table.rows) {
    of_row.push_back(instance_fingerprint(row.result.instance));
    auto& seen = fingerprints[row.result.instance.name];
    if (std::find(seen.begin(), seen.end(), of_row.back()) == seen.end()) seen.push_back(of_row.back());
  }
  for (const auto& [name, seen] : fingerprints) {
    if (seen.size() < 2) continue;
    std::string list;
    for (const auto& f : seen) list += (list.empty() ? "" : ", ") + name + "@" + f.substr(0, 8);
    table.notes.push_back("instance " + name + ": the results are of " + std::to_string(seen.size()) +
                          " different instances (their content differs), compared apart as " + list);
  }
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    std::string& name = table.rows[i].result.instance.name;
    if (fingerprints[name].size() > 1) name += "@" + of_row[i].substr(0, 8);
  }
}

// kGapRule: an inaccurate energy (mesh error over its tolerance) or one the replay does
// not reproduce is not trusted to be the best known, whatever its number.
void apply_gap_rule(ResultsTable& table) {
  for (const auto& row : table.rows) {
    if (!row.verified || !is_accurate(row.result.status)) continue;
    auto [it, fresh] = table.best_energy.try_emplace(row.result.instance.name, row.result.energy);
    if (!fresh) it->second = std::min(it->second, row.result.energy);
  }
  for (auto& row : table.rows) {
    const auto best = table.best_energy.find(row.result.instance.name);
    if (row.verified && best != table.best_energy.end())
      row.gap_percent = 100.0 * (row.result.energy - best->second) / best->second;
  }
}

std::string verify_text(const ResultRow& row) {
  if (row.verified) return "pass";
  if (!row.solved) return "no solution";
  return "FAIL: " + row.verify_note;
}

}  // namespace

double peak_of(const std::vector<double>& joint1, const std::vector<double>& joint2) {
  const double a = peak_abs(joint1), b = peak_abs(joint2);
  return std::isnan(a) || std::isnan(b) ? NAN : std::max(a, b);
}

std::optional<double> share_of_limit(const std::vector<double>& joint1, const std::vector<double>& joint2,
                                     const Vec2& limit) {
  std::optional<double> share;
  const double peaks[2] = {peak_abs(joint1), peak_abs(joint2)};
  for (int j = 0; j < 2; ++j) {
    if (!std::isfinite(limit[j])) continue;
    const double s = limit[j] > 0.0 ? peaks[j] / limit[j] : (peaks[j] > 0.0 ? INFINITY : 0.0);
    if (!share || std::isnan(s) || s > *share) share = s;
    if (std::isnan(s)) break;
  }
  return share;
}

std::string limits_violated_csv(const ResultRow& row) {
  if (!row.limits_checked) return "";
  std::string s;
  for (const auto& kind : row.limits_violated) s += (s.empty() ? "" : " ") + kind;
  return s.empty() ? "none" : s;
}

std::string limits_text(const ResultRow& row) {
  if (!row.limits_checked) return "";
  if (row.limits_violated.empty()) return "within";
  std::string s;
  for (const auto& kind : row.limits_violated) s += (s.empty() ? "" : ", ") + kind;
  return "VIOLATED: " + s;
}

ResultsTable load_results_table(const std::vector<std::string>& files, const VerifyOptions& verify) {
  ResultsTable table;
  for (const auto& file : files) {
    Result result;
    try {
      result = load_result(file);
    } catch (const std::exception& e) {
      const std::string why = e.what();
      table.skipped.push_back(why.find(file) != std::string::npos ? why : file + ": " + why);
      continue;
    }
    table.rows.push_back(verified_row(file, std::move(result), verify));
  }
  separate_instances_sharing_a_name(table);
  apply_gap_rule(table);
  return table;
}

std::string results_markdown(const ResultsTable& table) {
  std::ostringstream out;
  out << "| instance | method | status | energy | gap to best verified accurate | wall time [s] | NLP solves "
         "| peak torque [N m] | torque share | peak speed [rad/s] | speed share | limits | verify | order |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : table.rows) {
    const Result& r = row.result;
    out << "| " << r.instance.name << " | " << label_of(r) << " | " << status_label(r) << " | "
        << (row.solved ? format_number("%.6f", r.energy) : "") << " | "
        << (row.gap_percent ? format_number("%.2f%%", *row.gap_percent) : "") << " | "
        << format_number("%.2f", r.wall_time_s) << " | " << r.nlp_solves << " | "
        << (row.peak_torque ? format_number("%.3f", *row.peak_torque) : "") << " | " << share_text(row.torque_share)
        << " | " << (row.peak_speed ? format_number("%.3f", *row.peak_speed) : "") << " | "
        << share_text(row.speed_share) << " | " << limits_text(row) << " | " << verify_text(row) << " | "
        << order_text(r.order) << " |\n";
  }
  out << '\n' << kGapRule << '\n';
  if (!table.skipped.empty() || !table.notes.empty()) out << '\n';
  for (const auto& s : table.skipped) out << "- skipped: " << s << '\n';
  for (const auto& n : table.notes) out << "- " << n << '\n';
  return out.str();
}

std::string results_csv(const ResultsTable& table) {
  std::ostringstream out;
  out << "instance,method,status,energy,gap_percent,wall_time_s,nlp_solves,verified,order,file,"
         "peak_torque,peak_speed,torque_share,speed_share,limits_violated\n";
  for (const auto& row : table.rows) {
    const Result& r = row.result;
    out << csv_field(r.instance.name) << ',' << csv_field(label_of(r)) << ',' << csv_field(status_label(r)) << ','
        << (row.solved ? format_number("%.9g", r.energy) : "") << ','
        << (row.gap_percent ? format_number("%.6f", *row.gap_percent) : "") << ','
        << format_number("%.4f", r.wall_time_s) << ',' << r.nlp_solves << ',' << (row.verified ? "true" : "false")
        << ',' << order_text(r.order) << ',' << csv_field(row.file) << ',' << optional_csv("%.9g", row.peak_torque) << ','
        << optional_csv("%.9g", row.peak_speed) << ',' << optional_csv("%.6g", row.torque_share) << ','
        << optional_csv("%.6g", row.speed_share) << ',' << limits_violated_csv(row) << '\n';
  }
  return out.str();
}

}  // namespace multigoal
