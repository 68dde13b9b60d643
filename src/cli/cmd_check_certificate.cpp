#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "base/number_format.hpp"
#include "cli/commands.hpp"
#include "cli/option_flags.hpp"
#include "minlp/certificate_check.hpp"

namespace multigoal::cli {

namespace {
struct CheckArgs {
  std::string path;
  CertificateCheckOptions options;
  bool quiet = false;
};

std::string count_text(long double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, x < 1e15L ? "%.0Lf" : "%.4Le", x);
  return buffer;
}
}  // namespace

Action register_check_certificate(CLI::App& root) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* cmd = root.add_subcommand(
      "check-certificate",
      "Re-derive a bnb certificate: its leaves cover every order, and every bound holds when its orders are solved "
      "again on a finer mesh from another initial guess (exit 0: it holds; 3: it does not, naming the first node)");
  cmd->add_option("certificate", args->path, "Certificate JSON file (bnb --certificate)")->required();
  add_option_flags(cmd, certificate_check_option_table(), args->options);
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr");

  return [args]() {
    args->options.validate();
    const TreeCertificate c = load_certificate(args->path);
    std::function<void(const std::string&)> log;
    if (!args->quiet) log = [](const std::string& line) { std::cerr << "[check-certificate] " << line << std::endl; };
    const CertificateCheck k = check_certificate(c, args->options, log);
    std::printf("certificate:    %s (%s, %d waypoints)\n", args->path.c_str(), c.instance.name.c_str(), k.waypoints);
    if (k.orders > 0)
      std::printf("leaves:         %d (%d closed, %d open), standing for %s of the %s orders\n", k.nodes,
                  k.closed_nodes, k.open_nodes, count_text(k.completions).c_str(), count_text(k.orders).c_str());
    else
      std::printf("leaves:         %d; their coverage failed (below)\n", k.nodes);
    if (k.restriction_waypoints > 0)
      std::printf("restriction:    a tree on %d of the waypoints, %d leaves, nested; %d leaves rest on it\n",
                  k.restriction_waypoints, k.restriction_nodes, k.restricted_nodes);
    if (k.parts > 1)
      std::printf("part:           %d of %d: the leaves i with i %% %d == %d re-solved and held against the "
                  "incumbent; the whole check is every part holding\n",
                  k.part, k.parts, k.parts, k.part);
    std::printf("re-solved:      %d orders (%d infeasible) of %d enumerations, %d segments per phase first, mesh "
                "tolerance %s; largest change of a stated energy %s\n",
                k.orders_resolved, k.infeasible_orders, k.enumerations_used, args->options.segments,
                format_number(args->options.mesh_tolerance).c_str(), format_number(k.largest_energy_difference, 3).c_str());
    if (k.holds) {
      std::printf("incumbent:      %s (stated %s): %s\n", format_fixed(k.incumbent_energy).c_str(),
                  format_fixed(c.incumbent_energy).c_str(), format_order(c.incumbent_order).c_str());
      if (k.parts > 1)
        std::printf("holds:          for the leaves of part %d of %d (least re-solved bound among its open leaves "
                    "and the incumbent: %s)\n",
                    k.part, k.parts, format_fixed(k.lower_bound).c_str());
      else if (k.complete)
        std::printf("holds:          every order is within %s of the incumbent or above it (prune tolerance %s + "
                    "energy tolerance %s)\n",
                    format_percent(k.tolerance).c_str(), format_number(c.prune_tolerance).c_str(),
                    format_number(c.energy_tolerance).c_str());
      else
        std::printf("holds:          no order is below %s (open leaves remain); gap %s\n",
                    format_fixed(k.lower_bound).c_str(),
                    std::isfinite(k.lower_bound) && std::isfinite(k.incumbent_energy)
                        ? format_percent((k.incumbent_energy - k.lower_bound) / k.incumbent_energy).c_str()
                        : "inf");
    } else {
      std::printf("FAILS:          %s\n", k.failure.c_str());
    }
    std::printf("wall time:      %.1f s\n", k.wall_time_s);
    return k.holds ? kExitSolved : kExitNoSolution;
  };
}

}  // namespace multigoal::cli
