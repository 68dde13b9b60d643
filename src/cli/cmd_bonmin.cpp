#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "base/file_write.hpp"
#include "cli/commands.hpp"
#include "cli/option_flags.hpp"
#include "minlp/run_bonmin.hpp"

namespace multigoal::cli {

namespace {
struct BonminArgs {
  std::string instance_path, out, start_order;
  BonminOptions options;
  bool quiet = false;
};

void print_bonmin_summary(const Result& r) {
  const auto* tree = report_as<TreeSearchReport>(r);
  if (tree == nullptr || !tree->bonmin) throw std::logic_error("bonmin: a result without Bonmin's report");
  const nlohmann::json& b = tree->bonmin->reply;
  auto number = [](const nlohmann::json& j, const char* key) { return j[key].is_number() ? j[key].get<double>() : NAN; };
  std::printf("instance:      %s (%zu waypoints)\n", r.instance.name.c_str(), r.instance.waypoints.size());
  std::printf("algorithm:     Bonmin %s (%s, heuristics %s)\n", b.value("algorithm", "").c_str(),
              b.value("variable_selection", "").c_str(), b.value("heuristics", "").c_str());
  std::printf("search:        %s (Bonmin status %s, %s)\n", r.search ? to_string(*r.search) : "-",
              b.value("status", "").c_str(), b["mip_status"].is_string() ? b["mip_status"].get<std::string>().c_str() : "-");
  std::printf("status:        %s (the solve of its order)\n", to_string(r.status));
  if (!r.order.empty()) std::printf("order:         %s\n", format_order(r.order).c_str());
  if (has_solution(r.status))
    std::printf("energy:        %.6f N^2 m^2 s (re-solved; Bonmin's objective %.6f, found at %.1f s)\n", r.energy,
                number(b, "objective"), tree->time_to_incumbent_s);
  else if (b["objective"].is_number())
    std::printf("energy:        none (not re-solved; Bonmin's objective %.6f)\n", number(b, "objective"));
  else
    std::printf("energy:        none (no order found)\n");
  std::printf("best bound:    %s (relaxation value, not a certificate); gap %s; root relaxation %s\n",
              format_value(tree->best_bound).c_str(), format_gap(tree->gap).c_str(),
              format_value(number(b, "root_relaxation")).c_str());
  std::printf("nodes:         %.0f (%.0f NLP calls)\n", tree->nodes ? static_cast<double>(*tree->nodes) : NAN,
              number(b, "nlp_calls"));
  if (b["error"].is_string()) std::printf("Bonmin error:  %s\n", b["error"].get<std::string>().c_str());
  if (b["worker_failure"].is_string()) std::printf("worker:        %s\n", b["worker_failure"].get<std::string>().c_str());
  std::printf("wall time:     %.3f s (Bonmin %.3f s wall, %.3f s CPU)\n", r.wall_time_s, number(b, "wall_time_s"),
              number(b, "cpu_time_s"));
}
}  // namespace

Action register_bonmin(CLI::App& root) {
  auto args = std::make_shared<BonminArgs>();
  CLI::App* cmd = root.add_subcommand(
      "bonmin", "The real Bonmin on the same MINLP as bnb (its best order re-solved by the fixed-order optimiser)");
  cmd->add_option("instance", args->instance_path, "Instance JSON file")->required();
  add_option_flags(cmd, bonmin_option_table(), args->options);
  cmd->add_option("--start-order", args->start_order,
                  "Order (e.g. 3,1,2 or reference:NAME) whose spline guess starts the root NLP (default: ascending ids)");
  cmd->add_option("--out", args->out, "Write the result JSON here (also on a time limit or SIGINT)");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr and no summary on stdout");

  return [args]() {
    const Instance instance = load_instance(args->instance_path);
    BonminOptions& o = args->options;
    if (!args->start_order.empty()) {
      try {
        o.start_order = parse_order(instance, args->start_order);
      } catch (const InputError& e) {
        const std::string what = e.what(), prefix = "--order: ";
        throw InputError("--start-order: " + (what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what));
      }
    }
    o.bonmin_log = !args->quiet;
    o.validate(instance);
    if (!args->out.empty()) check_output_file(args->out);
    std::function<void(const std::string&)> log;
    if (!args->quiet) log = [](const std::string& line) { std::cerr << "[bonmin] " << line << std::endl; };
    const Result r = run_bonmin(instance, o, log);
    if (!args->out.empty()) write_json_file_or_rescue(args->out, result_to_json(r));
    if (!args->quiet) print_bonmin_summary(r);
    if (!has_solution(r.status)) std::cerr << "multigoal bonmin: no solution: " << to_string(r.status) << '\n';
    return exit_code(r.status);
  };
}

}  // namespace multigoal::cli
