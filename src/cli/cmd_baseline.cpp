#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "base/file_write.hpp"
#include "baselines/order_baselines.hpp"
#include "cli/commands.hpp"
#include "cli/option_flags.hpp"

namespace multigoal::cli {

namespace {
struct BaselineArgs {
  std::string instance_path, out;
  BaselineOptions options;
  bool quiet = false;
};

void print_baseline_summary(const Result& r) {
  const auto* b = report_as<BaselineReport>(r);
  if (b == nullptr) throw std::logic_error("baseline: a result without its report");
  std::printf("instance:      %s (%zu waypoints)\n", r.instance.name.c_str(), r.instance.waypoints.size());
  std::printf("method:        %s (ordering step %.3f s)\n", r.method.c_str(), b->ordering_time_s);
  std::printf("order:         %s\n", format_order(r.order).c_str());
  std::printf("geometry:      path length %.6f m, turning angle %.6f rad\n", b->path_length, b->turning_angle);
  std::printf("status:        %s\n", to_string(r.status));
  if (has_solution(r.status)) std::printf("energy:        %.6f N^2 m^2 s\n", r.energy);
  else std::printf("energy:        none (no solution)\n");
  if (b->batch) {
    const OrderBatchRecord& batch = *b->batch;
    if (batch.best_found)
      std::printf("best found:    %.6f N^2 m^2 s (not every order was solved)\n", batch.best_found->energy);
    std::printf("orders:        %d evaluated of %d (%d solved, %d failed)\n", batch.evaluated, batch.total,
                batch.solved, batch.failed);
    if (batch.random) {
      const RandomFloor& f = *batch.random;
      std::printf("random floor:  best %.6f, median %.6f, worst %.6f over %d solved draws (seed %llu)\n", f.best,
                  f.median, f.worst, f.solved, static_cast<unsigned long long>(f.seed));
    }
  }
  std::printf("NLP solves:    %d\n", r.nlp_solves);
  std::printf("wall time:     %.3f s\n", r.wall_time_s);
}
}  // namespace

Action register_baseline(CLI::App& root) {
  auto args = std::make_shared<BaselineArgs>();
  CLI::App* cmd = root.add_subcommand("baseline", "Ordering baselines, each order solved by the fixed-order optimiser");
  cmd->add_option("instance", args->instance_path, "Instance JSON file")->required();
  add_option_flags(cmd, baseline_option_table(), args->options);
  cmd->get_option("--method")->required();
  cmd->add_option("--out", args->out, "Write the result JSON here");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr and no summary on stdout");

  return [args]() {
    const Instance instance = load_instance(args->instance_path);
    args->options.validate(instance);
    if (!args->out.empty()) check_output_file(args->out);
    BaselineProgress progress;
    if (!args->quiet) progress = [](const std::string& line) { std::cerr << "[baseline] " << line << std::endl; };
    const Result r = run_baseline(instance, args->options, progress);
    if (!args->out.empty()) write_json_file_or_rescue(args->out, result_to_json(r));
    if (!args->quiet) print_baseline_summary(r);
    if (!has_solution(r.status))
      std::cerr << "multigoal baseline: no solution: " << to_string(r.status) << '\n';
    return exit_code(r.status);
  };
}

}  // namespace multigoal::cli
