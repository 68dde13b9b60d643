#include "heuristic/tradeoff.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "base/gnuplot_quote.hpp"
#include "base/number_format.hpp"
#include "solve/fixed_order_solver.hpp"  // monotonic_seconds, solve_fixed_order

namespace multigoal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The grid as the command line writes it.
std::string grid_text(const TradeoffOptions& o) {
  return format_number(o.t_final_min) + ":" + format_number(o.t_final_max) + ":" + std::to_string(o.points);
}

int phases_of(const Instance& instance) { return static_cast<int>(instance.waypoints.size()) + 1; }

}  // namespace

const OptionTable<TradeoffOptions>& tradeoff_option_table() {
  using namespace option_range;
  using O = TradeoffOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .custom(
              "t_final", "--t-final", [](const O& o) { return o.points > 0 ? grid_text(o) : std::string(); },
              [](O& o, const std::string& text) { parse_t_final_grid(text, o); },
              "The grid A:B:N: N values of t_final [s] evenly from A to B, both included (solved from B down)")
          .number("t_final_min", "", &O::t_final_min, above(0), "The grid's smallest t_final A [s]")
          .number("t_final_max", "", &O::t_final_max, above(0), "The grid's largest t_final B [s]")
          .number("points", "", &O::points, closed(2, 10000), "Grid points N")
          .flag("shortest", "--shortest,!--no-shortest", &O::shortest,
                "After the grid, search the shortest feasible cycle of the smallest feasible point's order "
                "(default), or not")
          .number("bisection_tolerance", "--bisection-tol", &O::bisection_tolerance, closed(1e-6, 0.5),
                  "Relative width (T_feasible - T_infeasible) / T_feasible the shortest-cycle bisection stops at")
          .number("step_down_factor", "--step-down-factor", &O::step_down_factor, open(0, 1),
                  "With no grid point without a motion: t_final is multiplied by this per step down")
          .number("max_steps", "--max-steps", &O::max_steps, closed(1, 1000),
                  "Step-down and bisection solves at most, in all")
          .nested(&O::heuristic, heuristic_option_table(), "heuristic");
  return table;
}

void parse_t_final_grid(const std::string& text, TradeoffOptions& o) {
  const std::string what = "t_final (--t-final): expected A:B:N (e.g. 2:6:10), got '" + text + "'";
  std::vector<std::string> parts;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ':')) parts.push_back(item);
  if (parts.size() != 3 || (!text.empty() && text.back() == ':')) throw InputError(what);
  double a = 0, b = 0;
  long n = 0;
  try {
    std::size_t used = 0;
    a = std::stod(parts[0], &used);
    if (used != parts[0].size()) throw InputError(what);
    b = std::stod(parts[1], &used);
    if (used != parts[1].size()) throw InputError(what);
    n = std::stol(parts[2], &used);
    if (used != parts[2].size()) throw InputError(what);
  } catch (const std::logic_error&) {  // stod/stol: no number, or out of range
    throw InputError(what);
  }
  if (!std::isfinite(a) || !std::isfinite(b)) throw InputError(what);
  o.t_final_min = a;
  o.t_final_max = b;
  o.points = static_cast<int>(std::clamp<long>(n, -1, 1000000));
}

void TradeoffOptions::validate(const Instance& instance) const {
  const std::string grid = "t_final (--t-final " + grid_text(*this) + "): ";
  if (!(t_final_min > 0)) throw InputError(grid + "A must be > 0, got " + format_number(t_final_min));
  if (!(t_final_max > t_final_min))
    throw InputError(grid + "B must be above A, got B = " + format_number(t_final_max) +
                     " and A = " + format_number(t_final_min));
  if (points < 2) throw InputError(grid + "N must be at least 2, got " + std::to_string(points));
  tradeoff_option_table().validate(*this);
  const double h = heuristic.multistart.solve.min_phase_duration;
  const double floor = t_final_floor(instance, h);
  if (!(t_final_min > floor))
    throw InputError(grid + "A = " + format_number(t_final_min) + " s is at or below phases * min_phase_duration = " +
                     std::to_string(phases_of(instance)) + " * " + format_number(h) + " = " + format_number(floor) +
                     " s, the shortest cycle any motion may have");
  heuristic.validate(with_t_final(instance, t_final_min));
}

nlohmann::json TradeoffOptions::to_json() const {
  nlohmann::json j = tradeoff_option_table().to_json(*this);
  j["heuristic"] = heuristic.to_json();  // jobs as resolved, the composed local search
  return j;
}

std::vector<double> TradeoffOptions::grid_descending() const {
  std::vector<double> g;
  for (int k = points - 1; k >= 0; --k)
    g.push_back(k == points - 1 ? t_final_max
                : k == 0        ? t_final_min
                                : t_final_min + (t_final_max - t_final_min) * k / (points - 1));
  return g;
}

Instance with_t_final(const Instance& instance, double t_final) {
  Instance in = instance;
  in.t_final = t_final;
  return in;
}

double t_final_floor(const Instance& instance, double min_phase_duration) {
  return phases_of(instance) * min_phase_duration;
}

MotionPeaks motion_peaks(const Result& r) {
  MotionPeaks p;
  const SampledTrajectory& tr = r.trajectory;
  const std::vector<double>* tau[2] = {&tr.tau1, &tr.tau2};
  const std::vector<double>* qd[2] = {&tr.dq1, &tr.dq2};
  const std::vector<double>* q[2] = {&tr.q1, &tr.q2};
  const JointLimits& lim = r.instance.robot.limits;
  for (int j = 0; j < 2; ++j) {
    double centre_dev = 0.0;
    const double lo = lim.position_lower[j], hi = lim.position_upper[j];
    const bool closed = std::isfinite(lo) && std::isfinite(hi);
    for (double v : *tau[j]) p.torque[j] = std::max(p.torque[j], std::abs(v));
    for (double v : *qd[j]) p.speed[j] = std::max(p.speed[j], std::abs(v));
    if (closed)
      for (double v : *q[j]) centre_dev = std::max(centre_dev, std::abs(v - 0.5 * (lo + hi)));
    p.torque_share[j] = std::isfinite(lim.torque[j]) ? p.torque[j] / lim.torque[j] : kNaN;
    p.speed_share[j] = std::isfinite(lim.speed[j]) ? p.speed[j] / lim.speed[j] : kNaN;
    p.position_share[j] = closed ? centre_dev / (0.5 * (hi - lo)) : kNaN;
  }
  return p;
}

const char* to_string(TradeoffStep step) {
  switch (step) {
    case TradeoffStep::Grid: return "grid";
    case TradeoffStep::StepDown: return "step_down";
    case TradeoffStep::Bisection: return "bisection";
  }
  return "?";
}

int TradeoffReport::feasible_points() const {
  return static_cast<int>(std::count_if(grid.begin(), grid.end(), [](const TradeoffPoint& p) { return p.feasible(); }));
}

namespace {

TradeoffPoint point_from(const Result& r, TradeoffStep kind, double t_final) {
  TradeoffPoint p;
  p.kind = kind;
  p.t_final = t_final;
  p.status = r.status;
  p.status_label = status_label(r);
  p.energy = has_solution(r.status) ? r.energy : kNaN;
  p.order = r.order;
  p.wall_time_s = r.wall_time_s;
  p.nlp_solves = r.nlp_solves;
  p.has_peaks = has_solution(r.status) && r.trajectory.size() > 0;
  if (p.has_peaks) p.peaks = motion_peaks(r);
  return p;
}

std::string point_line(const TradeoffPoint& p, int index, int count) {
  char line[512];
  const std::string where = p.kind == TradeoffStep::Grid
                                ? "point " + std::to_string(index) + "/" + std::to_string(count)
                                : std::string(to_string(p.kind)) + " " + std::to_string(index);
  std::snprintf(line, sizeof line, "%s t_final %.4f s: %s%s%s (%d NLP solves, %.2f s)", where.c_str(), p.t_final,
                p.status_label.c_str(), p.feasible() ? ", energy " : ", no feasible motion found",
                p.feasible() ? format_fixed(p.energy).c_str() : "", p.nlp_solves, p.wall_time_s);
  return line;
}

}  // namespace

TradeoffReport run_tradeoff(const Instance& instance, const TradeoffOptions& options, const TradeoffProgress& progress,
                            const StopToken& stop) {
  options.validate(instance);
  const double began = monotonic_seconds();
  TradeoffReport rep;
  rep.instance = instance;
  rep.options = options;
  const FixedOrderOptions& solve = options.heuristic.multistart.solve;
  rep.floor_t_final = t_final_floor(instance, solve.min_phase_duration);
  auto say = [&](const std::string& line) {
    if (progress.point) progress.point(line);
  };

  // The grid, largest t_final first, each point seeded with the best order found at a
  // larger one (the nearest with a motion).
  const std::vector<double> grid = options.grid_descending();
  std::vector<int> seed;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    if (stop.stop_requested()) {
      rep.interrupted = true;
      break;
    }
    const Instance at = with_t_final(instance, grid[k]);
    std::vector<std::vector<int>> seeds;
    if (!seed.empty()) seeds.push_back(seed);
    const Result r = run_heuristic(at, options.heuristic, progress.heuristic, stop, seeds);
    TradeoffPoint p = point_from(r, TradeoffStep::Grid, grid[k]);
    p.seed_orders = seeds;
    rep.nlp_solves += p.nlp_solves;
    if (p.feasible()) seed = p.order;
    if (r.status == Status::Interrupted || stop.stop_requested()) rep.interrupted = true;
    say(point_line(p, static_cast<int>(k) + 1, static_cast<int>(grid.size())));
    rep.grid.push_back(std::move(p));
  }

  // The shortest feasible cycle of the smallest feasible grid point's order.
  ShortestCycle& sc = rep.shortest;
  int smallest_feasible = -1;
  for (int k = 0; k < static_cast<int>(rep.grid.size()); ++k)
    if (rep.grid[k].feasible()) smallest_feasible = k;
  if (options.shortest && smallest_feasible >= 0 && !rep.interrupted) {
    const TradeoffPoint& top = rep.grid[smallest_feasible];
    sc.searched = true;
    sc.order = top.order;
    sc.t_feasible = top.t_final;
    sc.energy = top.energy;
    sc.feasible_status = top.status;
    sc.feasible_source = "grid";
    bool have_lower = false;
    if (smallest_feasible + 1 < static_cast<int>(rep.grid.size())) {
      // Grid points after it are smaller and all without a motion; the first is the largest.
      const TradeoffPoint& below = rep.grid[smallest_feasible + 1];
      sc.t_infeasible = below.t_final;
      sc.infeasible_status = below.status;
      sc.infeasible_source = "grid";
      have_lower = true;
    }
    int solves = 0;
    auto solve_at = [&](double t, TradeoffStep kind) {
      const Result r = solve_fixed_order(with_t_final(instance, t), sc.order, solve, stop);
      TradeoffPoint p = point_from(r, kind, t);
      rep.nlp_solves += p.nlp_solves;
      ++solves;
      say(point_line(p, solves, 0));
      rep.steps.push_back(p);
      if (r.status == Status::Interrupted || stop.stop_requested()) rep.interrupted = true;
      return p;
    };
    auto take = [&](const TradeoffPoint& p) {
      if (p.feasible()) {
        sc.t_feasible = p.t_final;
        sc.energy = p.energy;
        sc.feasible_status = p.status;
        sc.feasible_source = to_string(p.kind);
      } else {
        sc.t_infeasible = p.t_final;
        sc.infeasible_status = p.status;
        sc.infeasible_source = to_string(p.kind);
        sc.lower_is_floor = false;
      }
    };
    // Step down until a solve has no motion or the next step would reach the floor.
    while (!have_lower && !rep.interrupted) {
      const double next = sc.t_feasible * options.step_down_factor;
      if (next <= rep.floor_t_final || solves >= options.max_steps) {
        sc.t_infeasible = rep.floor_t_final;
        sc.infeasible_status = Status::NotRun;
        sc.infeasible_source = "floor";
        sc.lower_is_floor = true;
        have_lower = true;
        break;
      }
      const TradeoffPoint p = solve_at(next, TradeoffStep::StepDown);
      if (rep.interrupted) break;
      take(p);
      have_lower = !p.feasible();
    }
    auto width = [&] { return (sc.t_feasible - sc.t_infeasible) / sc.t_feasible; };
    while (!rep.interrupted && width() > options.bisection_tolerance && solves < options.max_steps) {
      const TradeoffPoint p = solve_at(0.5 * (sc.t_feasible + sc.t_infeasible), TradeoffStep::Bisection);
      if (rep.interrupted) break;
      take(p);
    }
    sc.relative_width = width();
    sc.converged = sc.relative_width <= options.bisection_tolerance;
    sc.stop_reason = rep.interrupted ? "interrupted" : sc.converged ? "tolerance" : "max_steps";
  }
  rep.wall_time_s = monotonic_seconds() - began;
  return rep;
}

namespace {

nlohmann::json pair_json(const Vec2& v) { return {finite_or_null(v[0]), finite_or_null(v[1])}; }

nlohmann::json point_json(const TradeoffPoint& p) {
  nlohmann::json j = {{"kind", to_string(p.kind)},
                      {"t_final", p.t_final},
                      {"status", to_string(p.status)},
                      {"status_label", p.status_label},
                      {"feasible", p.feasible()},
                      {"energy", p.feasible() ? nlohmann::json(p.energy) : nlohmann::json(nullptr)},
                      {"order", p.order},
                      {"wall_time_s", p.wall_time_s},
                      {"nlp_solves", p.nlp_solves}};
  if (p.kind == TradeoffStep::Grid) j["seed_orders"] = p.seed_orders;
  if (p.has_peaks) {
    j["peak_torque"] = pair_json(p.peaks.torque);
    j["peak_speed"] = pair_json(p.peaks.speed);
    j["torque_limit_share"] = pair_json(p.peaks.torque_share);
    j["speed_limit_share"] = pair_json(p.peaks.speed_share);
    j["position_limit_share"] = pair_json(p.peaks.position_share);
  } else {
    for (const char* k : {"peak_torque", "peak_speed", "torque_limit_share", "speed_limit_share",
                          "position_limit_share"})
      j[k] = nullptr;
  }
  return j;
}

nlohmann::json limits_json(const JointLimits& l) {
  nlohmann::json j = nlohmann::json::object();
  if (l.has_torque()) j["torque"] = pair_json(l.torque);
  if (l.has_speed()) j["speed"] = pair_json(l.speed);
  if (l.has_position())
    j["position"] = {pair_json({l.position_lower[0], l.position_upper[0]}),
                     pair_json({l.position_lower[1], l.position_upper[1]})};
  return j;
}

const char* kInfeasibleMeaning =
    "infeasible: no feasible motion found for that order by the NLP (status infeasible or another without a "
    "motion), not a proof that none exists";

}  // namespace

nlohmann::json tradeoff_to_json(const TradeoffReport& rep) {
  nlohmann::json j;
  j["instance"] = rep.instance.name;
  j["waypoints"] = rep.instance.waypoints.size();
  j["instance_t_final"] = rep.instance.t_final;
  j["robot"] = {{"gravity", rep.instance.robot.gravity},
                {"friction", rep.instance.robot.friction.any()},
                {"limits", limits_json(rep.instance.robot.limits)}};
  j["options"] = rep.options.to_json();
  j["floor_t_final"] = rep.floor_t_final;
  j["interrupted"] = rep.interrupted;
  j["feasible_points"] = rep.feasible_points();
  j["wall_time_s"] = rep.wall_time_s;
  j["nlp_solves"] = rep.nlp_solves;
  j["grid"] = nlohmann::json::array();
  for (const auto& p : rep.grid) j["grid"].push_back(point_json(p));
  j["steps"] = nlohmann::json::array();
  for (const auto& p : rep.steps) j["steps"].push_back(point_json(p));
  const ShortestCycle& sc = rep.shortest;
  nlohmann::json s = {{"searched", sc.searched}};
  if (sc.searched) {
    s["order"] = sc.order;
    s["method"] = "fixed-order solves of the order, by bisection on t_final";
    s["t_feasible"] = sc.t_feasible;
    s["energy"] = sc.energy;
    s["feasible_status"] = to_string(sc.feasible_status);
    s["feasible_source"] = sc.feasible_source;
    s["t_infeasible"] = sc.t_infeasible;
    s["infeasible_status"] = sc.lower_is_floor ? nlohmann::json(nullptr) : nlohmann::json(to_string(sc.infeasible_status));
    s["infeasible_source"] = sc.infeasible_source;
    s["lower_is_floor"] = sc.lower_is_floor;
    s["relative_width"] = sc.relative_width;
    s["tolerance"] = rep.options.bisection_tolerance;
    s["converged"] = sc.converged;
    s["stop_reason"] = sc.stop_reason;
    s["note"] = kInfeasibleMeaning;
  } else {
    s["reason"] = !rep.options.shortest ? "not asked (--no-shortest)"
                  : rep.interrupted     ? "interrupted"
                                        : "no grid point has a feasible motion";
  }
  j["shortest_feasible"] = s;
  return j;
}

namespace {

std::string csv_number(double v, const char* fmt = "%.9g") {
  if (!std::isfinite(v)) return "";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

}  // namespace

std::string tradeoff_csv(const TradeoffReport& rep) {
  std::ostringstream o;
  o << "kind,t_final_s,status,feasible,energy,nlp_solves,wall_time_s,peak_tau1,peak_tau2,peak_qd1,peak_qd2,"
       "torque_share1,torque_share2,speed_share1,speed_share2,position_share1,position_share2,order\n";
  auto row = [&](const TradeoffPoint& p) {
    o << to_string(p.kind) << ',' << csv_number(p.t_final) << ',' << to_string(p.status) << ','
      << (p.feasible() ? "true" : "false") << ',' << (p.feasible() ? csv_number(p.energy) : "") << ','
      << p.nlp_solves << ',' << csv_number(p.wall_time_s, "%.4f");
    const MotionPeaks& k = p.peaks;
    for (const Vec2* v : {&k.torque, &k.speed, &k.torque_share, &k.speed_share, &k.position_share})
      for (int j = 0; j < 2; ++j) o << ',' << (p.has_peaks ? csv_number((*v)[j]) : "");
    o << ",\"" << format_order(p.order) << "\"\n";
  };
  for (const auto& p : rep.grid) row(p);
  for (const auto& p : rep.steps) row(p);
  return o.str();
}

std::string tradeoff_table(const TradeoffReport& rep) {
  std::ostringstream o;
  const auto& in = rep.instance;
  const JointLimits& lim = in.robot.limits;
  char line[1024];
  std::snprintf(line, sizeof line, "tradeoff: %s (%zu waypoints), t_final %s s to %s s in %d points, the heuristic at each\n",
                in.name.c_str(), in.waypoints.size(), format_number(rep.options.t_final_min).c_str(),
                format_number(rep.options.t_final_max).c_str(), rep.options.points);
  o << line;
  std::string robot = "robot: gravity " + format_number(in.robot.gravity) + " m/s^2, friction " +
                      (in.robot.friction.any() ? "yes" : "none") + ", limits";
  if (!lim.any()) robot += " none";
  if (lim.has_torque())
    robot += " torque " + format_number(lim.torque[0]) + ", " + format_number(lim.torque[1]) + " N m;";
  if (lim.has_speed()) robot += " speed " + format_number(lim.speed[0]) + ", " + format_number(lim.speed[1]) + " rad/s;";
  if (lim.has_position()) robot += " position;";
  if (robot.back() == ';') robot.pop_back();
  o << robot << "\n";
  const bool shares = lim.has_torque() || lim.has_speed();
  std::snprintf(line, sizeof line, "%10s  %-28s %14s %6s %9s  %-21s %-21s%s  %s\n", "t_final[s]", "status", "energy",
                "NLPs", "time[s]", "peak |tau1|,|tau2|", "peak |qd1|,|qd2|", shares ? "  limit share (tau; qd)" : "",
                "order");
  o << line;
  auto share_text = [](const Vec2& s) {
    std::string t;
    for (int j = 0; j < 2; ++j) t += (j ? "," : "") + (std::isfinite(s[j]) ? format_fixed(s[j], 2) : std::string("-"));
    return t;
  };
  auto print = [&](const TradeoffPoint& p) {
    std::string tau = "-", qd = "-", share;
    if (p.has_peaks) {
      tau = format_fixed(p.peaks.torque[0], 3) + "," + format_fixed(p.peaks.torque[1], 3);
      qd = format_fixed(p.peaks.speed[0], 3) + "," + format_fixed(p.peaks.speed[1], 3);
      if (shares) share = share_text(p.peaks.torque_share) + "; " + share_text(p.peaks.speed_share);
    } else if (shares) {
      share = "-";
    }
    if (shares) share = "  " + share + std::string(share.size() < 22 ? 22 - share.size() : 0, ' ');
    std::snprintf(line, sizeof line, "%10.4f  %-28s %14s %6d %9.2f  %-21s %-21s%s  %s\n", p.t_final,
                  p.status_label.c_str(), p.feasible() ? format_fixed(p.energy).c_str() : "none", p.nlp_solves,
                  p.wall_time_s, tau.c_str(), qd.c_str(), share.c_str(), format_order(p.order).c_str());
    o << line;
  };
  for (const auto& p : rep.grid) print(p);
  o << "feasible points: " << rep.feasible_points() << " of " << rep.grid.size();
  if (rep.interrupted)
    o << " solved (interrupted: " << rep.options.points - static_cast<int>(rep.grid.size()) << " of "
      << rep.options.points << " not solved)";
  o << "\n";
  const ShortestCycle& sc = rep.shortest;
  if (!sc.searched) {
    o << "shortest feasible cycle: not searched ("
      << (!rep.options.shortest ? "--no-shortest" : rep.interrupted ? "interrupted" : "no grid point has a feasible motion")
      << ")\n";
  } else {
    o << "shortest-cycle steps (fixed-order solves of " << format_order(sc.order) << "):\n";
    for (const auto& p : rep.steps) {
      std::snprintf(line, sizeof line, "  %-10s %10.4f  %-28s %14s %6d %9.2f\n", to_string(p.kind), p.t_final,
                    p.status_label.c_str(), p.feasible() ? format_fixed(p.energy).c_str() : "none", p.nlp_solves,
                    p.wall_time_s);
      o << line;
    }
    if (rep.steps.empty()) o << "  none (the grid brackets it)\n";
    std::snprintf(line, sizeof line, "shortest feasible cycle: t_final %.4f s (%s, energy %s, from %s)\n", sc.t_feasible,
                  to_string(sc.feasible_status), format_fixed(sc.energy).c_str(), sc.feasible_source.c_str());
    o << line;
    const std::string lower =
        sc.lower_is_floor ? "the floor phases * min_phase_duration (no motion can be shorter)"
                          : std::string("no feasible motion found (") + to_string(sc.infeasible_status) + ", from " +
                                sc.infeasible_source + ")";
    std::snprintf(line, sizeof line, "bracket: [%.4f, %.4f] s, %.4f s: %s; width %s of T (tolerance %s)%s\n",
                  sc.t_infeasible, sc.t_feasible, sc.t_infeasible, lower.c_str(),
                  format_percent(sc.relative_width).c_str(), format_percent(rep.options.bisection_tolerance).c_str(),
                  sc.converged ? "" : (", NOT converged: " + sc.stop_reason).c_str());
    o << line;
    const bool any_infeasible =
        std::any_of(rep.grid.begin(), rep.grid.end(), [](const TradeoffPoint& p) { return !p.feasible(); }) ||
        std::any_of(rep.steps.begin(), rep.steps.end(), [](const TradeoffPoint& p) { return !p.feasible(); });
    if (any_infeasible) o << "(" << kInfeasibleMeaning << ")\n";
  }
  std::snprintf(line, sizeof line, "NLP solves: %d, wall time %.2f s\n", rep.nlp_solves, rep.wall_time_s);
  o << line;
  return o.str();
}

namespace {


std::string gp_num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

}  // namespace

std::string tradeoff_gnuplot_script(const TradeoffReport& rep, const std::string& svg_file) {
  std::ostringstream o;
  o << "set terminal svg size 800,500 noenhanced font \"sans-serif,12\" background \"#ffffff\"\n"
       "set encoding utf8\n"
       "set output "
    << gnuplot_quote(svg_file) << "\n";
  o << "set title " << gnuplot_quote(rep.instance.name + ": energy against cycle time t_final") << "\n";
  o << "set xlabel \"t_final [s]\"\nset ylabel \"energy J [N^2 m^2 s]\"\n";
  o << "set grid\nset key top right opaque box\nset logscale y\n";
  std::vector<const TradeoffPoint*> feasible_grid, infeasible_grid, feasible_steps, infeasible_steps;
  double e_min = INFINITY, t_lo = INFINITY, t_hi = -INFINITY;
  for (const auto& p : rep.grid) (p.feasible() ? feasible_grid : infeasible_grid).push_back(&p);
  for (const auto& p : rep.steps) (p.feasible() ? feasible_steps : infeasible_steps).push_back(&p);
  for (const auto* v : {&rep.grid, &rep.steps})
    for (const auto& p : *v) {
      t_lo = std::min(t_lo, p.t_final);
      t_hi = std::max(t_hi, p.t_final);
      if (p.feasible() && p.energy > 0) e_min = std::min(e_min, p.energy);
    }
  if (rep.shortest.searched) t_lo = std::min(t_lo, rep.shortest.t_infeasible);
  if (std::isfinite(t_lo) && std::isfinite(t_hi)) {
    const double pad = 0.04 * std::max(t_hi - t_lo, 1e-3);
    o << "set xrange [" << gp_num(t_lo - pad) << ":" << gp_num(t_hi + pad) << "]\n";
  }
  // Points without a motion sit on the bottom axis (no energy to plot).
  const double y_none = std::isfinite(e_min) ? e_min / 2 : 1.0;
  o << "set yrange [" << gp_num(y_none / 1.25) << ":*]\n";
  auto block = [&](const char* name, const std::vector<const TradeoffPoint*>& pts, bool energy) {
    o << "$" << name << " << EOD\n";
    for (const auto* p : pts) o << gp_num(p->t_final) << " " << gp_num(energy ? p->energy : y_none) << "\n";
    if (pts.empty()) o << "NaN NaN\n";
    o << "EOD\n";
  };
  block("grid", feasible_grid, true);
  block("steps", feasible_steps, true);
  block("nogrid", infeasible_grid, false);
  block("nosteps", infeasible_steps, false);
  const ShortestCycle& sc = rep.shortest;
  if (sc.searched) {
    o << "set object 1 rect from " << gp_num(sc.t_infeasible) << ", graph 0 to " << gp_num(sc.t_feasible)
      << ", graph 1 fillcolor rgb \"#d62728\" fillstyle solid 0.15 noborder behind\n";
    o << "set arrow 1 from " << gp_num(sc.t_feasible) << ", graph 0 to " << gp_num(sc.t_feasible)
      << ", graph 1 nohead linecolor rgb \"#d62728\" dashtype 2 linewidth 1.5\n";
  }
  std::vector<std::string> plots;
  if (!feasible_grid.empty())
    plots.push_back("$grid using 1:2 with linespoints linecolor rgb \"#1f77b4\" pointtype 7 linewidth 1.5 "
                    "title \"grid point (heuristic)\"");
  if (!feasible_steps.empty())
    plots.push_back("$steps using 1:2 with points linecolor rgb \"#2ca02c\" pointtype 9 pointsize 1.2 "
                    "title \"shortest-cycle solve, feasible\"");
  if (!infeasible_grid.empty())
    plots.push_back("$nogrid using 1:2 with points linecolor rgb \"#7f7f7f\" pointtype 2 pointsize 1.4 "
                    "title \"grid point, no motion found (no energy)\"");
  if (!infeasible_steps.empty())
    plots.push_back("$nosteps using 1:2 with points linecolor rgb \"#d62728\" pointtype 2 pointsize 1.0 "
                    "title \"shortest-cycle solve, no motion found (no energy)\"");
  if (sc.searched) {
    char label[256];
    std::snprintf(label, sizeof label, "shortest feasible T = %.4g s, bracket [%.4g, %.4g] s%s", sc.t_feasible,
                  sc.t_infeasible, sc.t_feasible, sc.lower_is_floor ? " (lower end: the floor)" : "");
    plots.push_back("NaN with lines linecolor rgb \"#d62728\" dashtype 2 linewidth 1.5 title " + gnuplot_quote(label));
  }
  if (plots.empty()) plots.push_back("NaN notitle");
  o << "plot ";
  for (std::size_t k = 0; k < plots.size(); ++k) o << (k ? ", \\\n     " : "") << plots[k];
  o << "\n";
  return o.str();
}

}  // namespace multigoal
