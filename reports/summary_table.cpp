#include "summary_table.hpp"

#include "report_common.hpp"

#include <cmath>
#include <map>
#include <sstream>

namespace multigoal {

namespace {

std::map<std::string, double> best_energy_by_instance(const std::vector<SummaryRow>& rows) {
  std::map<std::string, double> best;
  for (const auto& row : rows) {
    if (!is_accurate(row.result.status) || !row.verified) continue;
    auto [it, fresh] = best.try_emplace(row.result.instance.name, row.result.energy);
    if (!fresh) it->second = std::min(it->second, row.result.energy);
  }
  return best;
}

}  // namespace

std::vector<SummaryRow> summarize_results(const std::vector<std::string>& files, const VerifyOptions& verify) {
  std::vector<SummaryRow> rows;
  for (const auto& file : files) {
    SummaryRow row;
    row.file = file;
    try {
      row.result = load_result(file);
    } catch (const InputError& e) {
      row.result.status = Status::NotRun;
      row.result.instance.name = "?";
      row.verify_note = e.what();
      rows.push_back(std::move(row));
      continue;
    }
    if (has_solution(row.result.status)) {
      try {
        const VerifyReport rep = verify_result(row.result, verify);
        row.verified = rep.passed;
        if (!rep.passed) row.verify_note = rep.failures.empty() ? "failed" : rep.failures.front();
      } catch (const InputError& e) {
        row.verify_note = e.what();
      }
    } else {
      row.verify_note = "no solution to verify";
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string summary_markdown(const std::vector<SummaryRow>& rows) {
  const auto best = best_energy_by_instance(rows);
  std::ostringstream out;
  out << "| instance | method | status | energy | gap to best | wall time [s] | NLP solves | verify | order |\n"
      << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : rows) {
    const Result& r = row.result;
    const bool solved = has_solution(r.status);
    const auto b = best.find(r.instance.name);
    const std::string gap = solved && b != best.end() ? format_number("%.2f%%", 100.0 * (r.energy - b->second) / b->second) : "";
    out << "| " << r.instance.name << " | " << label_of(r) << " | " << to_string(r.status) << " | "
        << (solved ? format_number("%.6f", r.energy) : "") << " | " << gap << " | " << format_number("%.2f", r.wall_time_s) << " | "
        << r.nlp_solves << " | " << (row.verified ? "pass" : "FAIL: " + row.verify_note) << " | "
        << order_text(r.order) << " |\n";
  }
  return out.str();
}

std::string summary_csv(const std::vector<SummaryRow>& rows) {
  const auto best = best_energy_by_instance(rows);
  std::ostringstream out;
  out << "instance,method,status,energy,gap_percent,wall_time_s,nlp_solves,verified,order,file\n";
  for (const auto& row : rows) {
    const Result& r = row.result;
    const bool solved = has_solution(r.status);
    const auto b = best.find(r.instance.name);
    out << r.instance.name << ',' << label_of(r) << ',' << to_string(r.status) << ','
        << (solved ? format_number("%.9g", r.energy) : "") << ','
        << (solved && b != best.end() ? format_number("%.6f", 100.0 * (r.energy - b->second) / b->second) : "") << ','
        << format_number("%.4f", r.wall_time_s) << ',' << r.nlp_solves << ',' << (row.verified ? "true" : "false") << ','
        << order_text(r.order) << ',' << row.file << '\n';
  }
  return out.str();
}

}  // namespace multigoal
