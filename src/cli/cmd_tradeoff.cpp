#include <filesystem>
#include <iostream>
#include <memory>
#include <system_error>

#include "base/file_write.hpp"
#include "cli/commands.hpp"
#include "cli/option_flags.hpp"
#include "heuristic/tradeoff.hpp"
#include "reports/report_figures.hpp"  // GnuplotRunner

namespace multigoal::cli {

namespace {
struct TradeoffArgs {
  std::string instance_path, out, gnuplot = "gnuplot";
  TradeoffOptions options;
  bool quiet = false, verbose = false, no_plots = false;
};

namespace fs = std::filesystem;

// DIR exists or can be made, is a folder, and takes the three files; before any solving.
void check_out_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError("--out: cannot use '" + dir + "' as a folder" + (ec ? ": " + ec.message() : ": not a folder"));
  for (const char* name : {"tradeoff.json", "tradeoff.csv", "tradeoff.svg"}) check_output_file(dir + "/" + name);
}
}  // namespace

Action register_tradeoff(CLI::App& root) {
  auto args = std::make_shared<TradeoffArgs>();
  CLI::App* cmd = root.add_subcommand(
      "tradeoff",
      "Energy against cycle time: the heuristic at each t_final of a grid (largest first, each seeded with the "
      "previous point's best order), then the shortest feasible cycle of the smallest feasible point's order by "
      "bisection");
  cmd->add_option("instance", args->instance_path, "Instance JSON file")->required();
  add_option_flags(cmd, tradeoff_option_table(), args->options);
  cmd->get_option("--t-final")->required();
  cmd->add_option("--out", args->out,
                  "Folder (created if needed) for tradeoff.json, tradeoff.csv and tradeoff.svg (with tradeoff.gp)");
  cmd->add_option("--gnuplot", args->gnuplot, "The gnuplot program to draw tradeoff.svg with (PATH lookup, or a path)")
      ->capture_default_str();
  cmd->add_flag("--no-plots", args->no_plots, "Do not draw tradeoff.svg (no gnuplot run)");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr (the table is still printed)");
  cmd->add_flag("--verbose", args->verbose, "The heuristic's own progress lines too");

  return [args]() {
    const Instance instance = load_instance(args->instance_path);
    args->options.validate(instance);
    if (!args->out.empty()) check_out_dir(args->out);
    TradeoffProgress progress;
    if (!args->quiet) {
      progress.point = [](const std::string& line) { std::cerr << "[tradeoff] " << line << std::endl; };
      if (args->verbose) {
        progress.heuristic.multistart = [](const std::string& line) { std::cerr << "[multistart] " << line << std::endl; };
        progress.heuristic.improve = [](const std::string& line) { std::cerr << "[improve] " << line << std::endl; };
      }
    }
    const TradeoffReport report = run_tradeoff(instance, args->options, progress);
    std::string written_line;
    if (!args->out.empty()) {
      write_json_file_or_rescue(args->out + "/tradeoff.json", tradeoff_to_json(report));
      write_file_atomically(args->out + "/tradeoff.csv", tradeoff_csv(report));
      std::string written = "tradeoff.json, tradeoff.csv";
      bool drawn = false;
      if (report.feasible_points() > 0 && !args->no_plots) {
        GnuplotRunner gp(args->gnuplot, args->out, 30.0);
        const Figure fig = gp.draw("tradeoff", tradeoff_gnuplot_script(report, "tradeoff.svg"));
        drawn = fig.drawn();
        if (!drawn) std::cerr << "multigoal tradeoff: " << fig.note << '\n';
      } else if (!args->no_plots) {
        std::cerr << "multigoal tradeoff: tradeoff.svg not drawn: no point has a feasible motion\n";
      }
      std::error_code ec;
      if (drawn) written += ", tradeoff.svg (script tradeoff.gp)";
      else fs::remove(args->out + "/tradeoff.svg", ec);  // not one from an earlier run
      written_line = "written: " + args->out + ": " + written + "\n";
    }
    std::cout << tradeoff_table(report);
    std::cout << written_line;
    if (report.feasible_points() == 0)
      std::cerr << "multigoal tradeoff: no grid point has a feasible motion (the NLP found none for the orders "
                   "tried)\n";
    return report.feasible_points() > 0 ? kExitSolved : kExitNoSolution;
  };
}

}  // namespace multigoal::cli
