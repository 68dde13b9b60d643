#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "branch_and_bound.hpp"
#include "commands.hpp"
#include "local_search.hpp"
#include "fixed_order_solver.hpp"
#include "multistart.hpp"
#include "nlp_solve.hpp"
#include "order_baselines.hpp"
#include "report.hpp"
#include "run_bonmin.hpp"

namespace multigoal::cli {

namespace {

const char* const kPaperInstances[] = {"LIN-12A", "LIN-12B", "LIN-18A", "LIN-18B", "LIN-18C", "LAT-12", "LAT-18"};
// Geometric baselines run on every instance; the paper's own orders come from the
// instance's reference_orders.
const char* const kBaselines[] = {"shortest-path", "min-turn", "nearest", "random"};

struct PaperArgs {
  std::string out = "out/paper";
  std::string instances_dir = "instances";
  double time_limit_s = 60.0;
  double minlp_time_limit_s = 30.0;
  int jobs = 0;
  bool no_plots = false;
};

std::string file_name(const std::string& instance, const std::string& label) {
  std::string s = instance + "--" + label + ".json";
  for (char& c : s)
    if (c == ':' || c == '/' || c == ' ') c = '_';
  return s;
}

}  // namespace

Action register_paper(CLI::App& root) {
  auto args = std::make_shared<PaperArgs>();
  CLI::App* cmd = root.add_subcommand(
      "paper", "The main job: every method on the paper's seven instances, verified, into a report");
  cmd->add_option("--out", args->out, "Report folder (results in OUT/results/)")->capture_default_str();
  cmd->add_option("--instances", args->instances_dir, "Folder with the paper's instance files")->capture_default_str();
  cmd->add_option("--time-limit", args->time_limit_s, "Wall-clock limit per method and instance [s]")
      ->capture_default_str();
  cmd->add_option("--minlp-time-limit", args->minlp_time_limit_s,
                  "Wall-clock limit of the branch-and-bound runs (bnb, bonmin) per instance [s]")
      ->capture_default_str();
  cmd->add_option("--jobs", args->jobs, "Worker processes (0: number of cores)")->capture_default_str();
  cmd->add_flag("--no-plots", args->no_plots, "Do not draw figures");

  return [args]() {
    namespace fs = std::filesystem;
    if (!(args->time_limit_s > 0)) throw InputError("--time-limit must be > 0");
    if (!(args->minlp_time_limit_s > 0)) throw InputError("--minlp-time-limit must be > 0");
    if (args->jobs < 0) throw InputError("--jobs must be >= 0");
    std::vector<Instance> instances;
    for (const char* name : kPaperInstances)
      instances.push_back(load_instance((fs::path(args->instances_dir) / (std::string(name) + ".json")).string()));
    const fs::path results_dir = fs::path(args->out) / "results";
    std::error_code ec;
    fs::create_directories(results_dir, ec);
    if (ec) throw InputError("cannot create '" + results_dir.string() + "': " + ec.message());
    check_writable((results_dir / "probe.json").string());

    const auto began = std::chrono::steady_clock::now();
    auto elapsed = [&]() { return std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count(); };
    const int runs_per_instance = 1 + 2 + static_cast<int>(std::size(kBaselines)) + 3;
    const int total = runs_per_instance * static_cast<int>(instances.size());
    int done = 0;
    auto record = [&](const Result& r, const std::string& label) {
      write_json_file((results_dir / file_name(r.instance.name, label)).string(), result_to_json(r));
      ++done;
      std::fprintf(stderr, "[paper] %3d/%d %-8s %-40s %-17s %12s  %6.1f s  (elapsed %.0f s)\n", done, total,
                   r.instance.name.c_str(), label.c_str(), to_string(r.status),
                   has_solution(r.status) ? std::to_string(r.energy).c_str() : "-", r.wall_time_s, elapsed());
    };

    for (const Instance& instance : instances) {
      if (interrupt_requested().load()) break;
      MultistartOptions ms;
      ms.jobs = args->jobs;
      ms.time_limit_s = args->time_limit_s;
      const Result multistart = run_multistart(instance, ms);
      record(multistart, "multistart");
      if (interrupt_requested().load()) break;
      // The improved heuristic (issue 7): local search from the paper-faithful result, so
      // the report shows both stages side by side.
      LocalSearchOptions ls;
      ls.jobs = args->jobs;
      ls.time_limit_s = std::min(ls.time_limit_s, args->time_limit_s);
      ls.seed = ms.candidates.seed;
      ls.solve = ms.solve;
      Result improved = improve_multistart(instance, multistart, ls);
      record(improved, "multistart+ls");

      for (const char* ref : {"paper-multistart", "paper-bonmin"}) {
        if (interrupt_requested().load() || !instance.reference_orders.count(ref)) continue;
        FixedOrderOptions fo;
        fo.nlp.time_limit_s = args->time_limit_s;
        Result r = solve_fixed_order(instance, instance.reference_orders.at(ref), fo);
        r.extra["order_source"] = std::string("reference:") + ref;
        record(r, std::string("fixed-order reference:") + ref);
      }

      for (const char* method : kBaselines) {
        if (interrupt_requested().load()) break;
        BaselineOptions bo;
        bo.method = method;
        bo.jobs = args->jobs;
        bo.time_limit_s = args->time_limit_s;
        try {
          bo.validate(instance);
        } catch (const InputError& e) {  // a refusal (too large for this method) is a note
          std::fprintf(stderr, "[paper] %s %s refused: %s\n", instance.name.c_str(), method, e.what());
          ++done;
          continue;
        }
        record(run_baseline(instance, bo), std::string("baseline:") + method);
      }

      if (interrupt_requested().load()) break;
      BranchAndBoundOptions bb;
      bb.time_limit_s = args->minlp_time_limit_s;
      bb.jobs = args->jobs > 0 ? args->jobs : MultistartOptions{}.resolved_jobs();
      record(run_branch_and_bound(instance, bb), "bnb");

      if (interrupt_requested().load()) break;
      BonminOptions bm;
      bm.time_limit_s = args->minlp_time_limit_s;
      // Bonmin's root heuristics found nothing within 60 s on any paper instance; without
      // them its tree search finds orders on some (README, "Bonmin reference").
      bm.heuristics = BonminOptions::Heuristics::None;
      bm.bonmin_log = false;
      record(run_bonmin(instance, bm), "bonmin");
    }
    if (interrupt_requested().load()) std::fprintf(stderr, "[paper] interrupted: reporting what has finished\n");

    ReportOptions ro;
    if (args->no_plots) ro.gnuplot.clear();
    ro.title = "multigoal: the paper's seven instances";
    const ReportSummary s = write_report({results_dir.string()}, args->out, ro);
    for (const auto& k : s.skipped) std::fprintf(stderr, "[paper] skipped %s\n", k.c_str());
    if (!s.figures_note.empty()) std::fprintf(stderr, "[paper] %s\n", s.figures_note.c_str());
    std::printf("report: %s (also %s, %s); %d results, %.0f s\n", s.html_path.c_str(), s.markdown_path.c_str(),
                s.csv_path.c_str(), s.results, elapsed());
    return kExitSolved;
  };
}

}  // namespace multigoal::cli
