#pragma once
// The command line: one subcommand per use. Each registers its options on the root
// app and returns the action to run when it was chosen. Actions return exit codes:
// 0 solved, 1 internal error, 2 bad input, 3 no feasible point / check failed.

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "base/status.hpp"
#include "model/instance.hpp"
#include "solve/fixed_order_solver.hpp"

namespace multigoal::cli {

enum ExitCode { kExitSolved = 0, kExitInternal = 1, kExitBadInput = 2, kExitNoSolution = 3 };

inline int exit_code(Status s) { return has_solution(s) ? kExitSolved : kExitNoSolution; }

using Action = std::function<int()>;

Action register_solve(CLI::App& root);
Action register_verify(CLI::App& root);
Action register_heuristic(CLI::App& root);
Action register_summary(CLI::App& root);
Action register_baseline(CLI::App& root);
Action register_report(CLI::App& root);
Action register_paper(CLI::App& root);
Action register_bnb(CLI::App& root);
Action register_check_certificate(CLI::App& root);
Action register_bonmin(CLI::App& root);
Action register_surrogate(CLI::App& root);
Action register_generate(CLI::App& root);
Action register_bench(CLI::App& root);
Action register_tradeoff(CLI::App& root);

// This very executable (/proc/self/exe), for the child processes and jobs a command starts:
// they then run the build the user ran.
std::string own_executable();

// Waypoint ids joined by commas ("12,11,10"); throws InputError naming `option` and
// showing `example` on an item that is not an integer.
std::vector<int> parse_ids(const std::string& text, const std::string& option, const std::string& example);

// "12,11,10" or "reference:NAME" (an order stored in the instance). Throws InputError.
std::vector<int> parse_order(const Instance& instance, const std::string& text);

using multigoal::format_order;  // "12 11 10", from instance.hpp

// A search's relative gap as "12.34%", or "none (no incumbent)" when it has none (NaN).
std::string format_gap(double fraction);
// A bound or energy as "1.234568", or "none" when there is none (NaN: not computed).
std::string format_value(double v);

}  // namespace multigoal::cli
