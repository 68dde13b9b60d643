#include <fstream>
#include <iostream>
#include <memory>

#include "base/file_write.hpp"
#include "cli/commands.hpp"
#include "reports/results_table.hpp"

namespace multigoal::cli {

namespace {
struct SummaryArgs {
  std::vector<std::string> files;
  std::string csv;
};
}  // namespace

Action register_summary(CLI::App& root) {
  auto args = std::make_shared<SummaryArgs>();
  CLI::App* cmd = root.add_subcommand(
      "summary",
      "Verify result files and tabulate them (Markdown on stdout): energy, gap to the best verified accurate "
      "energy, time");
  cmd->add_option("results", args->files, "Result JSON files")->required();
  cmd->add_option("--csv", args->csv, "Also write the table as CSV here");

  return [args]() {
    if (!args->csv.empty()) check_output_file(args->csv);
    // A typo in a path is an error, not a table that looks complete without it; a file
    // that is there but is not a result is skipped and listed.
    for (const auto& file : args->files) check_input_file(file, "result file");
    const ResultsTable table = load_results_table(args->files, VerifyOptions{});
    std::cout << results_markdown(table);
    if (!args->csv.empty()) write_file_or_rescue(args->csv, results_csv(table));
    for (const auto& s : table.skipped) std::cerr << "multigoal summary: skipped: " << s << '\n';
    for (const auto& n : table.notes) std::cerr << "multigoal summary: " << n << '\n';
    for (const auto& row : table.rows)
      if (!row.verified) std::cerr << "multigoal summary: " << row.file << ": " << row.verify_note << '\n';
    return kExitSolved;
  };
}

}  // namespace multigoal::cli
