#include <limits.h>
#include <malloc.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <iostream>
#include <sstream>

#include "base/build_info.hpp"
#include "base/number_format.hpp"
#include "cli/commands.hpp"
#include "nlp/nlp_solve.hpp"

namespace multigoal::cli {

std::string format_gap(double fraction) {
  return std::isfinite(fraction) ? format_percent(fraction) : "none (no incumbent)";
}

std::string format_value(double v) { return std::isnan(v) ? "none" : format_fixed(v); }

std::string own_executable() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find the multigoal executable (/proc/self/exe)");
  return std::string(buf, static_cast<std::size_t>(n));
}

std::vector<int> parse_ids(const std::string& text, const std::string& option, const std::string& example) {
  std::vector<int> ids;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    std::size_t used = 0;
    int id = 0;
    try {
      id = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw InputError(option + ": '" + item + "' is not a waypoint id (expected e.g. " + example + ")");
    ids.push_back(id);
  }
  return ids;
}

std::vector<int> parse_order(const Instance& instance, const std::string& text) {
  std::vector<int> order;
  const std::string prefix = "reference:";
  if (text.rfind(prefix, 0) == 0) {
    const std::string name = text.substr(prefix.size());
    auto it = instance.reference_orders.find(name);
    if (it == instance.reference_orders.end()) {
      std::string known;
      for (const auto& [k, v] : instance.reference_orders) known += (known.empty() ? "" : ", ") + k;
      throw InputError("--order: instance '" + instance.name + "' has no reference order '" + name +
                       "' (it has: " + (known.empty() ? "none" : known) + ")");
    }
    order = it->second;
  } else {
    order = parse_ids(text, "--order", "12,11,10");
  }
  try {
    check_visit_order(instance, order);
  } catch (const InputError& e) {
    throw InputError(std::string("--order: ") + e.what());
  }
  return order;
}

}  // namespace multigoal::cli

namespace {
extern "C" void on_interrupt(int) { multigoal::StopToken::signal_stop(); }
}  // namespace

int main(int argc, char** argv) {
  using namespace multigoal::cli;
  // Ipopt and MUMPS allocate and free blocks of megabytes in every solve. By default glibc
  // maps such blocks fresh and returns them to the kernel when freed, so every solve paid
  // page faults and zeroing again: at 40 waypoints the heuristic spent 5 of its 38 CPU
  // seconds in the kernel. Keeping freed memory in the heap took it from 22.9 s to 15.0 s
  // (the same 379 NLP solves; docs/numerics.md, Speed). The worker processes inherit this.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  CLI::App root{"multigoal: energy-optimal motion of a planar RR arm through waypoints in a free order"};
  root.require_subcommand(1);
  root.set_version_flag("--version", std::string("multigoal ") + multigoal::build_version() + " (commit " +
                                          multigoal::build_commit() + ")");
  const Action solve = register_solve(root);
  const Action verify = register_verify(root);
  const Action heuristic = register_heuristic(root);
  const Action summary = register_summary(root);
  const Action baseline = register_baseline(root);
  const Action report = register_report(root);
  const Action paper = register_paper(root);
  const Action bnb = register_bnb(root);
  const Action check_certificate = register_check_certificate(root);
  const Action bonmin = register_bonmin(root);
  const Action surrogate = register_surrogate(root);
  const Action generate = register_generate(root);
  const Action bench = register_bench(root);
  const Action tradeoff = register_tradeoff(root);
  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = root.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  try {
    if (root.got_subcommand("solve")) return solve();
    if (root.got_subcommand("verify")) return verify();
    if (root.got_subcommand("heuristic")) return heuristic();
    if (root.got_subcommand("summary")) return summary();
    if (root.got_subcommand("baseline")) return baseline();
    if (root.got_subcommand("report")) return report();
    if (root.got_subcommand("paper")) return paper();
    if (root.got_subcommand("bnb")) return bnb();
    if (root.got_subcommand("check-certificate")) return check_certificate();
    if (root.got_subcommand("bonmin")) return bonmin();
    if (root.got_subcommand("surrogate")) return surrogate();
    if (root.got_subcommand("generate")) return generate();
    if (root.got_subcommand("bench")) return bench();
    if (root.got_subcommand("tradeoff")) return tradeoff();
    return kExitBadInput;
  } catch (const multigoal::InputError& e) {
    std::cerr << "multigoal: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "multigoal: internal error: " << e.what() << '\n';
    return kExitInternal;
  }
}
