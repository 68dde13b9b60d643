#pragma once
// The energy / cycle-time trade-off (`multigoal tradeoff`): the heuristic on the instance
// at each t_final of a grid, largest first, each point seeded with the best order of the
// point before it; then the shortest feasible cycle of the smallest feasible point's
// order, by bisection on t_final with fixed-order solves.
//
// Without limits, gravity and friction the fixed-order optimum scales exactly as T^-3
// (a motion timed by T/T' needs (T/T')^2 the torques over T'/T the time), so the curve
// is E(T) = E(T0) (T0/T)^3 and ends only at the floor phases * min_phase_duration. With
// torque or speed limits it ends at a shortest feasible cycle, and with gravity or
// friction the energy has parts that do not fall with T.
//
// "Infeasible" here is an NLP's word for one order: no feasible motion found for that
// order by the solver (status infeasible, or another status without a motion), not a
// proof that none exists, and another order may have one.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/option_table.hpp"
#include "base/run_control.hpp"
#include "heuristic/heuristic.hpp"
#include "solve/result.hpp"

namespace multigoal {

struct TradeoffOptions {
  // The grid: `points` values of t_final evenly from t_final_min to t_final_max, both
  // included [s] (the command line's --t-final A:B:N).
  double t_final_min = 0.0, t_final_max = 0.0;
  int points = 0;
  bool shortest = true;  // search the shortest feasible cycle after the grid
  // The bisection stops when (T_feasible - T_infeasible) / T_feasible is at most this.
  double bisection_tolerance = 0.01;
  // With no grid point without a motion: the factor t_final is multiplied by per step
  // down (not below the floor) until a solve has none.
  double step_down_factor = 0.5;
  int max_steps = 60;    // step-down and bisection solves in all
  HeuristicOptions heuristic;  // per grid point; its time limit is each point's

  // Throws InputError naming the option: the table's ranges, B > A, and every grid point
  // above the floor phases * min_phase_duration.
  void validate(const Instance& instance) const;
  nlohmann::json to_json() const;
  // The grid, t_final_max first.
  std::vector<double> grid_descending() const;
};
// The grid ("t_final", flag --t-final, text A:B:N; its numbers t_final_min, t_final_max,
// points in JSON), the bisection's options and the heuristic's beside them.
const OptionTable<TradeoffOptions>& tradeoff_option_table();
// Parses "A:B:N" into the options' grid; throws InputError on anything else (ranges are
// validate()'s).
void parse_t_final_grid(const std::string& text, TradeoffOptions& options);

// The instance with another t_final (its name kept).
Instance with_t_final(const Instance& instance, double t_final);
// The shortest t_final any motion may have: phases * min_phase_duration (every phase
// lasts at least min_phase_duration).
double t_final_floor(const Instance& instance, double min_phase_duration);

// Peaks over a result's trajectory samples, and their share of the robot's limits.
struct MotionPeaks {
  Vec2 torque{0.0, 0.0};  // max |tau_j| [N m]
  Vec2 speed{0.0, 0.0};   // max |qd_j| [rad/s]
  // peak / limit per joint; NaN for a joint without that limit. Position: the peak
  // |q_j - centre_j| over the half range (closed ranges only), 1 at a bound.
  Vec2 torque_share{0.0, 0.0}, speed_share{0.0, 0.0}, position_share{0.0, 0.0};
};
MotionPeaks motion_peaks(const Result& result);

// One solve on the curve: a grid point (the heuristic) or a step of the shortest-cycle
// search (one fixed-order solve).
enum class TradeoffStep { Grid, StepDown, Bisection };
const char* to_string(TradeoffStep step);

struct TradeoffPoint {
  TradeoffStep kind = TradeoffStep::Grid;
  double t_final = 0.0;
  Status status = Status::NotRun;
  std::string status_label;  // status_label(result): a search cut short says so
  double energy = 0.0;       // meaningful only when has_solution(status)
  std::vector<int> order;    // the best order (grid), the order solved (steps)
  std::vector<std::vector<int>> seed_orders;  // grid points: what the heuristic was seeded with
  double wall_time_s = 0.0;
  int nlp_solves = 0;
  bool has_peaks = false;    // a motion to take peaks from
  MotionPeaks peaks;
  bool feasible() const { return has_solution(status); }
};

// The shortest feasible cycle of one order: the bracket [infeasible, feasible] on t_final.
struct ShortestCycle {
  bool searched = false;         // false: no feasible grid point, or options.shortest off
  std::vector<int> order;        // the smallest feasible grid point's best order
  double t_feasible = 0.0;       // shortest t_final with a motion found
  double energy = 0.0;           // its energy
  Status feasible_status = Status::NotRun;
  std::string feasible_source;   // "grid", "step_down" or "bisection"
  // Longest t_final without one: a solve's (infeasible_status), or the floor
  // phases * min_phase_duration (lower_is_floor), below which no motion can exist.
  double t_infeasible = 0.0;
  Status infeasible_status = Status::NotRun;
  std::string infeasible_source;  // "grid", "step_down", "bisection" or "floor"
  bool lower_is_floor = false;
  double relative_width = 0.0;   // (t_feasible - t_infeasible) / t_feasible
  bool converged = false;        // relative_width <= bisection_tolerance
  std::string stop_reason;       // "tolerance", "max_steps", "interrupted"
};

struct TradeoffReport {
  Instance instance;              // as given (its own t_final)
  TradeoffOptions options;
  std::vector<TradeoffPoint> grid;   // t_final_max first
  std::vector<TradeoffPoint> steps;  // step-down and bisection solves, in order
  ShortestCycle shortest;
  double floor_t_final = 0.0;     // phases * min_phase_duration
  bool interrupted = false;
  double wall_time_s = 0.0;
  int nlp_solves = 0;
  int feasible_points() const;
};

// Progress lines: one per grid point and per step; the heuristic's own lines when set.
struct TradeoffProgress {
  ProgressSink point;
  HeuristicProgress heuristic;
};

// Validates the options (InputError). A stop requested on `stop` ends the run after the
// solve in progress; the report then has what was done (interrupted set).
TradeoffReport run_tradeoff(const Instance& instance, const TradeoffOptions& options,
                            const TradeoffProgress& progress = {}, const StopToken& stop = StopToken::signals());

// Everything, machine-readable: instance name, options, grid points, steps, the bracket.
nlohmann::json tradeoff_to_json(const TradeoffReport& report);
// One row per grid point, then one per step (column kind: grid, step_down, bisection).
std::string tradeoff_csv(const TradeoffReport& report);
// The table for people: one line per grid point, then the shortest feasible cycle.
std::string tradeoff_table(const TradeoffReport& report);
// A gnuplot script (svg terminal) that writes `svg_file`: energy against t_final, the
// feasible grid points joined, the feasible steps as points, grid points without a
// motion marked on the axis, the shortest feasible cycle and its bracket marked.
std::string tradeoff_gnuplot_script(const TradeoffReport& report, const std::string& svg_file);

}  // namespace multigoal
