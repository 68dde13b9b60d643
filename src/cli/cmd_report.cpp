#include <iostream>
#include <memory>

#include "commands.hpp"
#include "report.hpp"

namespace multigoal::cli {

namespace {
struct ReportArgs {
  std::vector<std::string> inputs;
  std::string out;
  bool no_plots = false;
  ReportOptions options;
};
}  // namespace

Action register_report(CLI::App& root) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = root.add_subcommand(
      "report",
      "Report on result files: DIR/index.html (self-contained, figures inline), DIR/index.md, DIR/results.csv");
  cmd->add_option("results", args->inputs, "Result JSON files, or folders (every *.json directly inside)")
      ->required();
  cmd->add_option("--out", args->out, "Folder to write the report into (created if needed)")->required();
  cmd->add_flag("--no-plots", args->no_plots, "Do not draw figures (no gnuplot run)");
  cmd->add_option("--gnuplot", args->options.gnuplot, "The gnuplot program to draw figures with")
      ->capture_default_str();

  return [args]() {
    if (args->no_plots) args->options.gnuplot.clear();
    const ReportSummary s = write_report(args->inputs, args->out, args->options);
    for (const auto& skipped : s.skipped) std::cerr << "multigoal report: skipped: " << skipped << '\n';
    if (!s.figures_note.empty()) std::cerr << "multigoal report: " << s.figures_note << '\n';
    std::cout << "report: " << s.html_path << ", " << s.markdown_path << ", " << s.csv_path << " (" << s.results
              << " results, " << s.instances << " instances, " << s.methods << " methods"
              << (s.skipped.empty() ? "" : ", " + std::to_string(s.skipped.size()) + " files skipped") << ")\n";
    return kExitSolved;
  };
}

}  // namespace multigoal::cli
