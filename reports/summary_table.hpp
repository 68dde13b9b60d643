#pragma once
// A plain table of result files: per result the instance, method, status, energy, gap
// to the best energy of the same instance, wall time, NLP solves and whether the
// independent replay (verify) passes. Markdown for people, CSV for programs.

#include <string>
#include <vector>

#include "result.hpp"
#include "verify.hpp"

namespace multigoal {

struct SummaryRow {
  std::string file;
  Result result;
  bool verified = false;      // verify ran and passed
  std::string verify_note;    // why it did not pass, or empty
};

// Loads and verifies each file; a file that cannot be read becomes a row with
// status not_run and its error as the note, so one bad file does not hide the others.
std::vector<SummaryRow> summarize_results(const std::vector<std::string>& files, const VerifyOptions& verify);

std::string summary_markdown(const std::vector<SummaryRow>& rows);
std::string summary_csv(const std::vector<SummaryRow>& rows);

}  // namespace multigoal
