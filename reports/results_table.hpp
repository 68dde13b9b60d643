#pragma once
// The results table of a set of result files, shared by `multigoal summary` and the report
// so that both give every result the same gap: each file read and replayed (verify), the
// best known energy of each instance, and each result's gap to it, by one rule (kGapRule).
// The summary prints the table as it is (Markdown for people, CSV for programs); the report
// groups its rows per (instance, method label) (report_data.cpp).

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "result.hpp"
#include "verify.hpp"

namespace multigoal {

// The one rule, in words, for the tables that show it.
inline constexpr const char* kGapRule =
    "The best known energy E_best of an instance is the lowest energy among its accurate results "
    "(status optimal or acceptable) that pass verify; gap = (E - E_best) / E_best, for every result that "
    "passes verify (an inaccurate one too). A failed or unverified result has no gap.";

// One file that is a result.
struct ResultRow {
  std::string file;
  Result result;
  bool solved = false;      // status carries a solution (has_solution) and the energy is a number
  bool verified = false;    // solved and the replay passed
  std::string verify_note;  // why it is not verified; empty when verified
  std::optional<double> gap_percent;  // (E - E_best) / E_best * 100 by kGapRule; verified rows only
};

struct ResultsTable {
  std::vector<ResultRow> rows;                // the files that are results, in input order
  std::vector<std::string> skipped;           // "file: why", one per file that is not a result
  std::map<std::string, double> best_energy;  // instance name -> E_best, for the instances that have one
};

// Reads and verifies each file. A file that cannot be read is skipped with its reason, so
// that one bad file does not hide the others.
ResultsTable load_results_table(const std::vector<std::string>& files, const VerifyOptions& verify);

// One line per result (the skipped files and kGapRule below the table).
std::string results_markdown(const ResultsTable& table);
// instance,method,status,energy,gap_percent,wall_time_s,nlp_solves,verified,order,file
std::string results_csv(const ResultsTable& table);

}  // namespace multigoal
