#include "results_table.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "report_common.hpp"

namespace multigoal {

namespace {

ResultRow verified_row(const std::string& file, Result result, const VerifyOptions& verify) {
  ResultRow row;
  row.file = file;
  row.result = std::move(result);
  row.solved = has_solution(row.result.status) && std::isfinite(row.result.energy);
  if (!row.solved) {
    row.verify_note = std::string("no solution (status ") + to_string(row.result.status) + ")";
    return row;
  }
  try {
    const VerifyReport rep = verify_result(row.result, verify);
    row.verified = rep.passed;
    if (!rep.passed) row.verify_note = "verify failed: " + (rep.failures.empty() ? "" : rep.failures.front());
  } catch (const std::exception& e) {
    row.verify_note = std::string("verify failed: ") + e.what();
  }
  return row;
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
  apply_gap_rule(table);
  return table;
}

std::string results_markdown(const ResultsTable& table) {
  std::ostringstream out;
  out << "| instance | method | status | energy | gap to best verified accurate | wall time [s] | NLP solves | verify "
         "| order |\n"
      << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : table.rows) {
    const Result& r = row.result;
    out << "| " << r.instance.name << " | " << label_of(r) << " | " << status_label(r) << " | "
        << (row.solved ? format_number("%.6f", r.energy) : "") << " | "
        << (row.gap_percent ? format_number("%.2f%%", *row.gap_percent) : "") << " | "
        << format_number("%.2f", r.wall_time_s) << " | " << r.nlp_solves << " | " << verify_text(row) << " | "
        << order_text(r.order) << " |\n";
  }
  out << '\n' << kGapRule << '\n';
  if (!table.skipped.empty()) out << '\n';
  for (const auto& s : table.skipped) out << "- skipped: " << s << '\n';
  return out.str();
}

std::string results_csv(const ResultsTable& table) {
  std::ostringstream out;
  out << "instance,method,status,energy,gap_percent,wall_time_s,nlp_solves,verified,order,file\n";
  for (const auto& row : table.rows) {
    const Result& r = row.result;
    out << r.instance.name << ',' << label_of(r) << ',' << status_label(r) << ','
        << (row.solved ? format_number("%.9g", r.energy) : "") << ','
        << (row.gap_percent ? format_number("%.6f", *row.gap_percent) : "") << ','
        << format_number("%.4f", r.wall_time_s) << ',' << r.nlp_solves << ',' << (row.verified ? "true" : "false")
        << ',' << order_text(r.order) << ',' << row.file << '\n';
  }
  return out.str();
}

}  // namespace multigoal
