#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "base/file_write.hpp"
#include "cli/commands.hpp"
#include "cli/option_flags.hpp"
#include "reports/history_figures.hpp"
#include "reports/history_report.hpp"
#include "reports/report.hpp"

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
  HistoryView view;
};

}  // namespace

Action register_report(CLI::App& root) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = root.add_subcommand(
      "report",
      "Report on result files: DIR/index.html (self-contained, figures inline), DIR/index.md, DIR/results.csv; "
      "with --db the benchmark history's dashboard: the latest run's flags, trend plots, the tables "
      "(DIR/history.csv too; docs/benchmarks.md)");
  cmd->add_option("results", args->inputs, "Result JSON files, or folders (every *.json directly inside)");
  cmd->add_option("--out", args->out, "Folder to write the report into (created if needed)")->required();
  cmd->add_flag("--no-plots", args->no_plots, "Do not draw figures (no gnuplot run)");
  add_option_flags(cmd, report_option_table(), args->options);
  cmd->add_option("--db", args->db, "Bench history (SQLite): its dashboard (every run flagged against the one before it, trend plots)");
  cmd->add_option("--suite", args->suite, "With --db: the suite to report (default: that of the latest run)");
  cmd->add_flag("--fail-on-regression", args->fail_on_regression,
                "With --db: exit 3 when the latest run regressed against the previous one (the report is written)");
  add_option_flags(cmd, history_threshold_option_table(), args->thresholds);
  cmd->add_option("--last", args->view.last, "With --db: runs in the wide table (older ones: history.csv, the plots)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--plot-runs", args->view.plot_runs, "With --db: runs drawn in the trend plots (the latest ones)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));

  return [args]() {
    if (args->inputs.empty() && args->db.empty()) throw InputError("report: give result files or folders, or --db");
    if (args->db.empty() && (!args->suite.empty() || args->fail_on_regression))
      throw InputError(std::string(args->suite.empty() ? "--fail-on-regression" : "--suite") + " needs --db");
    check_output_dir(args->out);
    if (args->no_plots) args->options.gnuplot.clear();
    args->thresholds.validate();

    std::optional<HistoryData> history;
    if (!args->db.empty()) {
      const BenchHistory db(args->db, false);
      history = build_history(db, args->suite, args->thresholds, args->view);
      // Figures drawn before the page is written; without gnuplot the page says so.
      const HistoryFigures figs =
          draw_history_figures(*history, args->options.gnuplot, args->out, args->options.gnuplot_timeout_s);
      if (!figs.note.empty()) std::cerr << "multigoal report: " << figs.note << '\n';
      args->options.sections.push_back(
          history_section(*history, args->options.gnuplot.empty() ? nullptr : &figs.methods, figs.tasks));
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
    std::cout << comparison_summary(*history, "history: ");
    return args->fail_on_regression && history->regressions > 0 ? kExitNoSolution : kExitSolved;
  };
}

}  // namespace multigoal::cli
