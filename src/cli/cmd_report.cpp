#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "file_write.hpp"
#include "history_report.hpp"
#include "option_flags.hpp"
#include "report.hpp"

namespace multigoal::cli {

namespace {
struct ReportArgs {
  std::vector<std::string> inputs;
  std::string out;
  bool no_plots = false;
  ReportOptions options;
  std::string db, suite;
  bool fail_on_regression = false;
  HistoryThresholds thresholds;
};

}  // namespace

Action register_report(CLI::App& root) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = root.add_subcommand(
      "report",
      "Report on result files: DIR/index.html (self-contained, figures inline), DIR/index.md, DIR/results.csv; "
      "with --db the benchmark history (DIR/history.csv too)");
  cmd->add_option("results", args->inputs, "Result JSON files, or folders (every *.json directly inside)");
  cmd->add_option("--out", args->out, "Folder to write the report into (created if needed)")->required();
  cmd->add_flag("--no-plots", args->no_plots, "Do not draw figures (no gnuplot run)");
  add_option_flags(cmd, report_option_table(), args->options);
  cmd->add_option("--db", args->db, "Bench history (SQLite): add energy and time across its runs, regression flags");
  cmd->add_option("--suite", args->suite, "With --db: the suite to report (default: that of the latest run)");
  cmd->add_flag("--fail-on-regression", args->fail_on_regression,
                "With --db: exit 3 when the latest run regressed against the previous one (the report is written)");
  add_option_flags(cmd, history_threshold_option_table(), args->thresholds);

  return [args]() {
    if (args->inputs.empty() && args->db.empty()) throw InputError("report: give result files or folders, or --db");
    if (args->db.empty() && (!args->suite.empty() || args->fail_on_regression))
      throw InputError(std::string(args->suite.empty() ? "--fail-on-regression" : "--suite") + " needs --db");
    if (args->no_plots) args->options.gnuplot.clear();
    args->thresholds.validate();

    std::optional<HistoryData> history;
    if (!args->db.empty()) {
      const BenchHistory db(args->db, false);
      history = build_history(db, args->suite, args->thresholds);
      args->options.sections.push_back(history_section(*history));
    }
    if (args->inputs.empty()) {
      args->options.title = "multigoal benchmark history: suite " + history->suite;
      const ReportSummary s = write_sections_report(args->out, args->options);
      std::cout << "report: " << s.html_path << ", " << s.markdown_path << '\n';
    } else {
      const ReportSummary s = write_report(args->inputs, args->out, args->options);
      for (const auto& skipped : s.skipped) std::cerr << "multigoal report: skipped: " << skipped << '\n';
      if (!s.figures_note.empty()) std::cerr << "multigoal report: " << s.figures_note << '\n';
      std::cout << "report: " << s.html_path << ", " << s.markdown_path << ", " << s.csv_path << " (" << s.results
                << " results, " << s.instances << " instances, " << s.methods << " methods"
                << (s.skipped.empty() ? "" : ", " + std::to_string(s.skipped.size()) + " files skipped") << ")\n";
    }
    if (!history) return kExitSolved;

    const std::string csv = args->out + "/history.csv";
    write_file_atomically(csv, history_csv(*history));
    std::cout << "history: suite " << history->suite << ", " << history->runs.size() << " runs shown, " << csv << '\n';
    if (history->previous == 0) {
      std::cout << "history: one run only, nothing to compare\n";
      return kExitSolved;
    }
    std::cout << "history: run " << history->latest << " against run " << history->previous << ": "
              << history->regressions << " regression(s)\n";
    if (history->run_sigma)
      std::printf("history: run-to-run time noise %.3f (log sd over %d tasks), median time ratio %.3f (CPU %s): "
                  "time flags need more than +%.0f%%\n",
                  *history->run_sigma, history->run_noise_tasks, *history->run_drift,
                  history->run_cpu_drift ? std::to_string(*history->run_cpu_drift).substr(0, 5).c_str() : "not measured",
                  100 * std::max(history->thresholds.time_relative,
                                 std::exp(history->thresholds.spread_factor * *history->run_sigma) - 1));
    if (history->run_regression) std::cout << "  REGRESSION " << history->run_regression->text << '\n';
    for (const auto& row : history->rows)
      for (const auto& r : row.regressions)
        std::cout << "  REGRESSION " << row.instance << " " << row.method
                  << (row.seed ? " seed=" + std::to_string(*row.seed) : "") << ": " << r.text << '\n';
    return args->fail_on_regression && history->regressions > 0 ? kExitNoSolution : kExitSolved;
  };
}

}  // namespace multigoal::cli
