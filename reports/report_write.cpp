// The report's files: index.html (self-contained), index.md and results.csv, from one
// set of tables so that the HTML and the Markdown say the same.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include <unistd.h>

#include "base/file_write.hpp"
#include "base/number_format.hpp"
#include "reports/report.hpp"
#include "reports/report_common.hpp"
#include "reports/report_figures.hpp"
#include "solve/tree_search_report.hpp"

namespace multigoal {

namespace fs = std::filesystem;

namespace {

// ---- one table, two renderings ----

struct Cell {
  Cell(std::string t, bool n = false, std::string c = {}) : text(std::move(t)), num(n), cls(std::move(c)) {}
  std::string text;
  bool num = false;       // right-aligned
  std::string cls;        // extra CSS class: "bad", "good", "order", "dim", "strong"
};

struct Table {
  std::vector<std::string> head;
  std::vector<std::vector<Cell>> rows;
  std::vector<bool> group_start;  // per row: first row of a group (a rule above it)
  std::string cls;

  void add(std::vector<Cell> row, bool starts_group = false) {
    rows.push_back(std::move(row));
    group_start.push_back(starts_group);
  }
};

// "1.2325/1.5569": joint 1 / joint 2, "none" for an infinite (absent) value.
std::string pair_text(const Vec2& v) {
  auto one = [](double x) { return std::isfinite(x) ? format_number("%g", x) : std::string("none"); };
  return one(v[0]) + "/" + one(v[1]);
}

}  // namespace

std::string robot_summary(const Instance& instance) {
  const RobotParams& robot = instance.robot;
  const JointLimits& lim = robot.limits;
  std::vector<std::string> parts;
  std::string limits;
  auto add = [&limits](const std::string& s) { limits += (limits.empty() ? "" : ", ") + s; };
  if (lim.has_torque()) add("torque " + pair_text(lim.torque) + " N m");
  if (lim.has_speed()) add("speed " + pair_text(lim.speed) + " rad/s");
  if (lim.has_position()) {
    std::string pos = "position";
    for (int j = 0; j < 2; ++j)
      if (std::isfinite(lim.position_lower[j]) || std::isfinite(lim.position_upper[j]))
        pos += " q" + std::to_string(j + 1) + " [" + format_number("%g", lim.position_lower[j]) + ", " +
               format_number("%g", lim.position_upper[j]) + "]";
    add(pos + " rad");
  }
  if (!limits.empty()) parts.push_back("limits: " + limits);
  if (robot.gravity != 0.0) parts.push_back("gravity " + format_number("%g", robot.gravity) + " m/s^2");
  if (robot.friction.any())
    parts.push_back("friction viscous " + pair_text(robot.friction.viscous) + " N m s/rad, Coulomb " +
                    pair_text(robot.friction.coulomb) + " N m");
  std::string line;
  for (const auto& p : parts) line += (line.empty() ? "" : "; ") + p;
  return line;
}

namespace {

std::string html_table(const Table& t) {
  std::ostringstream o;
  o << "<table" << (t.cls.empty() ? "" : " class=\"" + t.cls + "\"") << ">\n<thead><tr>";
  for (std::size_t c = 0; c < t.head.size(); ++c) {
    const bool num = !t.rows.empty() && c < t.rows.front().size() && t.rows.front()[c].num;
    o << (num ? "<th class=\"num\">" : "<th>") << html_escape(t.head[c]) << "</th>";
  }
  o << "</tr></thead>\n<tbody>\n";
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    o << (t.group_start[r] ? "<tr class=\"group\">" : "<tr>");
    for (const auto& c : t.rows[r]) {
      std::string cls = c.num ? "num" : "";
      if (!c.cls.empty()) cls += (cls.empty() ? "" : " ") + c.cls;
      o << "<td" << (cls.empty() ? "" : " class=\"" + cls + "\"") << ">" << html_escape(c.text) << "</td>";
    }
    o << "</tr>\n";
  }
  o << "</tbody>\n</table>\n";
  return o.str();
}

std::string md_table(const Table& t) {
  std::ostringstream o;
  o << "|";
  for (const auto& h : t.head) o << ' ' << md_escape(h) << " |";
  o << "\n|";
  for (std::size_t c = 0; c < t.head.size(); ++c) {
    const bool num = !t.rows.empty() && c < t.rows.front().size() && t.rows.front()[c].num;
    o << (num ? "---:|" : "---|");
  }
  o << '\n';
  for (const auto& row : t.rows) {
    o << "|";
    for (const auto& c : row) o << ' ' << md_escape(c.text) << " |";
    o << '\n';
  }
  return o.str();
}

// ---- numbers as text ----

std::string energy_text(double e) { return format_number("%.6f", e); }
std::string time_text(double t) { return format_number("%.3f", t); }
std::string gap_text(double g) { return format_number("%.2f%%", g); }
std::string opt_time(const std::optional<double>& t) { return t ? time_text(*t) : ""; }

// A search's own gap, (incumbent - its best bound) / incumbent, and what the bound is: the
// subset bound of bnb, or a relaxation solved locally (bnb --bound relaxation, Bonmin).
std::string search_gap_text(const ReportEntry& e) {
  const auto* tree = e.present ? report_as<TreeSearchReport>(e.result) : nullptr;
  if (tree == nullptr || !std::isfinite(tree->gap)) return "";
  std::string text = gap_text(100.0 * tree->gap);
  if (std::isfinite(tree->best_bound)) text += " against " + format_number("%.6g", tree->best_bound);
  text += tree->subset_bound ? " (subset bound)" : " (local relaxation)";
  // How far the tree is from closing, where it did not.
  if (e.result.search != SearchOutcome::Complete && tree->bnb) {
    const TreeEstimate& t = tree->bnb->estimate;
    if (std::isfinite(t.nodes) && std::isfinite(t.projected_time_s))
      text += "; tree of about " + format_number("%.2g", t.nodes) + " nodes (" + std::to_string(tree->bnb->tree_nodes) +
              " so far), about " + multigoal::format_duration(t.projected_time_s) + " at this rate";
  }
  return text;
}

std::string status_text(const ReportEntry& e) {
  return e.present ? status_label(e.result) : "missing";
}

std::string verify_text(const ReportEntry& e) {
  if (!e.present) return "no result";
  if (e.verified) return "pass";
  if (!e.solved) return "no solution";
  return "FAIL: " + e.verify_note;
}

std::string nodes_text(const std::optional<double>& n) { return n ? format_number("%.0f", *n) : ""; }

// ---- the tables ----

Table methods_table(const ReportData& d) {
  Table t;
  t.head = {"method", "instances with a result", "solved", "verified", "wins",
            "shifted geometric mean of wall time [s] (shift 1 s)"};
  auto row = [](const MethodSummary& m, const std::string& cls) {
    return std::vector<Cell>{{m.label, false, cls},
                             {std::to_string(m.results), true, cls},
                             {std::to_string(m.solved), true, cls},
                             {std::to_string(m.verified), true, cls},
                             {std::to_string(m.wins), true, cls},
                             {opt_time(m.sgm_time_s), true, cls}};
  };
  for (const auto& m : d.methods) t.add(row(m, ""));
  t.add(row(d.virtual_best, "strong"), true);
  return t;
}

Table instances_table(const ReportData& d) {
  Table t;
  t.head = {"instance", "waypoints", "t_final [s]", "robot: limits, gravity, friction"};
  for (const auto& inst : d.instances) {
    const std::string robot = robot_summary(inst.instance);
    t.add({{inst.name}, {std::to_string(inst.instance.waypoints.size()), true},
           {format_number("%g", inst.instance.t_final), true},
           {robot.empty() ? "none (no limits, no gravity, no friction)" : robot, false, robot.empty() ? "dim" : ""}});
  }
  return t;
}

Table virtual_best_table(const ReportData& d) {
  Table t;
  t.head = {"instance", "best known energy", "method", "wall time [s]", "order"};
  for (const auto& inst : d.instances) {
    if (inst.best_entry < 0) {
      t.add({{inst.name}, {"none verified", true, "bad"}, {""}, {"", true}, {""}});
      continue;
    }
    const ReportEntry& b = inst.entries[inst.best_entry];
    std::string who;
    for (const auto& w : inst.winners) who += (who.empty() ? "" : ", ") + w;
    t.add({{inst.name}, {energy_text(b.result.energy), true}, {who},
           {time_text(b.result.wall_time_s), true}, {order_text(b.result.order), false, "order"}});
  }
  return t;
}

std::string peak_text(const std::optional<double>& v) { return v ? format_number("%.3f", *v) : ""; }

bool any_limits(const ReportData& d) {
  return std::any_of(d.instances.begin(), d.instances.end(),
                     [](const InstanceReport& i) { return i.instance.robot.limits.any(); });
}

Table results_table(const ReportData& d) {
  Table t;
  t.cls = "results";
  // the share and limit columns only when some instance has limits (otherwise all empty)
  const bool limits = any_limits(d);
  t.head = {"instance", "method", "status", "energy", "gap to best verified accurate", "own bound gap (bound; projected tree)", "wall time [s]",
            "NLP solves", "nodes", "peak torque [N m]"};
  if (limits) t.head.push_back("torque share");
  t.head.push_back("peak speed [rad/s]");
  if (limits) {
    t.head.push_back("speed share");
    t.head.push_back("limits");
  }
  t.head.push_back("verify");
  t.head.push_back("order");
  for (const auto& inst : d.instances) {
    bool first = true;
    for (const auto& e : inst.entries) {
      const bool bad_status = !e.solved;
      const std::string dup = e.files > 1 ? " (best of " + std::to_string(e.files) + " files)" : "";
      std::vector<Cell> row{
          {first ? inst.name : "", false, first ? "" : "dim"},
          {e.label + dup},
          {status_text(e), false, bad_status ? "bad" : ""},
          {e.solved ? energy_text(e.result.energy) : "", true},
          {e.gap_percent ? gap_text(*e.gap_percent) : "", true,
           e.gap_percent && *e.gap_percent <= 1e-4 ? "good" : ""},
          {search_gap_text(e), true},
          {e.present ? time_text(e.result.wall_time_s) : "", true},
          {e.present ? std::to_string(e.result.nlp_solves) : "", true},
          {nodes_text(e.nodes), true},
          {peak_text(e.peak_torque), true}};
      // red where verify found that limit violated (a share a hair above 100% may be within its tolerance)
      const auto share_cls = [&e](const char* kind) {
        return std::find(e.limits_violated.begin(), e.limits_violated.end(), kind) != e.limits_violated.end() ? "bad"
                                                                                                                : "";
      };
      if (limits) row.push_back({share_text(e.torque_share), true, share_cls("torque")});
      row.push_back({peak_text(e.peak_speed), true});
      if (limits) {
        row.push_back({share_text(e.speed_share), true, share_cls("speed")});
        row.push_back({limits_text(e), false, e.limits_violated.empty() ? "" : "bad"});
      }
      row.push_back({verify_text(e), false, e.verified ? "" : "bad"});
      row.push_back({order_text(e.result.order), false, "order"});
      t.add(std::move(row), first);
      first = false;
    }
  }
  return t;
}

std::string paper_energy_text(const PaperEnergy& p) {
  if (!p.run) return "not run";
  if (!p.solved) return "no solution (" + p.status + ")";
  return energy_text(p.energy) + (p.verified ? "" : " (not verified)");
}

Table paper_table(const ReportData& d) {
  Table t;
  t.cls = "paper";
  t.head = {"instance", "order", "visit order", "energy under our model", "gap to our best",
            "same as our best order"};
  for (const auto& row : d.paper) {
    const std::string best_name = row.best_label.empty() ? "our best" : "our best (" + row.best_label + ")";
    t.add({{row.instance}, {best_name}, {row.best_order.empty() ? "none verified" : order_text(row.best_order), false, "order"},
           {row.best_energy ? energy_text(*row.best_energy) : "", true}, {"", true}, {""}},
          true);
    auto paper_row = [&](const char* name, const std::vector<int>& order, const PaperEnergy& pe, bool matches) {
      std::string gap;
      if (pe.solved && row.best_energy) gap = gap_text(100.0 * (pe.energy - *row.best_energy) / *row.best_energy);
      const std::string same = order.empty() || row.best_order.empty() ? "" : matches ? "yes" : "no";
      t.add({{"", false, "dim"}, {name}, {order.empty() ? "not given" : order_text(order), false, "order"},
             {paper_energy_text(pe), true, pe.solved ? "" : "bad"}, {gap, true}, {same, false, matches ? "good" : ""}});
    };
    paper_row("paper multi-start", row.paper_multistart, row.multistart, row.matches_multistart);
    paper_row("paper Bonmin", row.paper_bonmin, row.bonmin, row.matches_bonmin);
  }
  return t;
}

Table claims_table(const ReportData& d) {
  Table t;
  t.head = {"instance", "the paper states", "quotient (denominator)", "paper", "measured (our model)", "verdict"};
  for (const auto& c : d.claims)
    t.add({{c.instance}, {c.paper_statement}, {c.formula}, {c.paper_value, true},
           {c.measured_percent ? gap_text(*c.measured_percent) : "", true}, {c.verdict}});
  return t;
}

Table profile_table(const ReportData& d) {
  Table t;
  t.head = {"method", "energy: ρ(1)", "ρ(1.01)", "ρ(1.05)", "ρ(∞)", "time: ρ(1)", "ρ(2)", "ρ(10)", "ρ(∞)"};
  auto f = [](double v) { return format_number("%.2f", v); };
  for (std::size_t k = 0; k < d.labels.size(); ++k) {
    const ProfileCurve& e = d.energy_profile[k];
    const ProfileCurve& tm = d.time_profile[k];
    t.add({{d.labels[k]}, {f(profile_fraction(e, 1.0)), true}, {f(profile_fraction(e, 1.01)), true},
           {f(profile_fraction(e, 1.05)), true}, {f(profile_fraction(e, INFINITY)), true},
           {f(profile_fraction(tm, 1.0)), true}, {f(profile_fraction(tm, 2.0)), true},
           {f(profile_fraction(tm, 10.0)), true}, {f(profile_fraction(tm, INFINITY)), true}});
  }
  return t;
}

// ---- figures ----

struct InstanceFigures {
  Figure workspace, motion;
  std::string caption;  // which result is drawn
};

struct AllFigures {
  std::vector<InstanceFigures> per_instance;  // parallel to ReportData::instances
  Figure energy_profile, time_profile;
  std::string note;   // the program is not there / disabled; empty otherwise
  bool all_drawn = true;
  std::string first_failure;
};

AllFigures draw_figures(const ReportData& d, const std::string& out_dir, const ReportOptions& options) {
  const std::string fig_dir = out_dir + "/figures";
  if (!options.gnuplot.empty()) {
    std::error_code ec;
    fs::create_directories(fig_dir, ec);
  }
  GnuplotRunner gp(options.gnuplot, fig_dir, options.gnuplot_timeout_s);
  AllFigures all;
  std::set<std::string> stems;
  auto unique_stem = [&stems](const std::string& base) {
    std::string s = base;
    for (int i = 2; !stems.insert(s).second; ++i) s = base + "-" + std::to_string(i);
    return s;
  };
  auto track = [&all](const Figure& f) {
    if (f.drawn()) return;
    all.all_drawn = false;
    if (all.first_failure.empty()) all.first_failure = f.note;
  };
  for (const auto& inst : d.instances) {
    InstanceFigures f;
    const std::string stem = unique_stem(figure_stem(inst.name));
    f.workspace.name = "workspace-" + stem;
    f.motion.name = "motion-" + stem;
    if (inst.figure_entry < 0) {
      f.workspace.note = f.motion.note = "no figure: no result with a solution for " + inst.name;
    } else {
      const ReportEntry& e = inst.entries[inst.figure_entry];
      f.caption = e.label + ", energy " + energy_text(e.result.energy) + (e.verified ? "" : " (not verified)") +
                  ", order " + order_text(e.result.order);
      f.workspace = gp.draw(f.workspace.name, workspace_script(inst, e, f.workspace.name + ".svg"));
      f.motion = gp.draw(f.motion.name, motion_script(inst, e, f.motion.name + ".svg"));
      track(f.workspace);
      track(f.motion);
    }
    all.per_instance.push_back(std::move(f));
  }
  if (!d.instances.empty() && !d.labels.empty()) {
    // energy ratios are usually within a few % of 1: a linear axis, unless they spread wider
    double largest = 1.0;
    for (const auto& c : d.energy_profile)
      for (double r : c.ratios) largest = std::max(largest, r);
    const bool log_energy = largest > 2.0;
    all.energy_profile = gp.draw(
        "profile-energy",
        profile_script(d.energy_profile, "Performance profile: energy",
                       std::string("τ  (energy / best known energy") + (log_energy ? ", log scale)" : ")"),
                       log_energy, "profile-energy.svg"));
    all.time_profile = gp.draw("profile-time", profile_script(d.time_profile,
                               "Performance profile: wall time", "τ  (wall time / fastest verified solution, log scale)", true,
                               "profile-time.svg"));
    track(all.energy_profile);
    track(all.time_profile);
  } else {
    all.energy_profile.note = all.time_profile.note = "no profile: no results";
  }
  if (!gp.available()) all.note = gp.unavailable_note();
  return all;
}

// ---- the words around the tables ----

std::string definitions(const ReportOptions& o) {
  const VerifyOptions& v = o.verify;
  return "Every result is replayed by verify (RK4 phase by phase, each from the result's own state at its "
         "start, under gravity restarted every 0.25 s; tolerances: waypoint " +
         format_number("%g", v.waypoint_tolerance) + " m, goal " + format_number("%g", v.goal_tolerance) +
         " m, final speed " + format_number("%g", v.final_speed_tolerance) + " rad/s, energy " +
         (v.energy_relative_tolerance > 0.0
              ? format_number("%g", v.energy_relative_tolerance) + " relative"
              : std::string("twice the result's mesh accuracy plus twice the samples' quadrature error, relative")) +
         ", joint limits " +
         format_number("%g", v.limit_relative_tolerance) +
         " relative). Status is that of the NLP solve of the order a result returns; a search stopped "
         "short (by its time or node limit, an interrupt, or a limit of Bonmin's own) shows how it stopped "
         "first, e.g. \"time_limit (order optimal)\"; bnb's and Bonmin's trees count as complete when "
         "exhausted: for bnb's subset bound, optimal as far as each fixed-order NLP reaches its global optimum; "
         "for a relaxation solved locally (bnb --bound relaxation, Bonmin) not a proof of optimality. " +
         std::string(kGapRule) +
         " The own bound gap is a search's (incumbent - its best bound) / incumbent, with that bound and "
         "which it is; for a bnb tree a limit stopped, also the tree's size as estimated from the leaves it "
         "closed (the tree-weight estimate: nodes so far over the share of the tree the closed leaves hold) "
         "and how long the whole tree would take at the rate so far." +
         " A method wins an instance when its accurate verified energy is within 1e-6 (relative) of the best "
         "known. The virtual best takes, per instance, the winning result of any method. Wall times "
         "are summarised by the shifted geometric mean exp(mean(ln(t + 1 s))) - 1 s over the instances where "
         "the method has a result (any status).";
}

const char* kPeakText =
    "Peak torque and peak speed: the largest |tau_j| [N m] and |qd_j| [rad/s] over both joints and every sample "
    "of the result's trajectory. Share: the peak as a share of its limit, the largest over the joints that have "
    "that limit (empty when the instance has none; above 100% when exceeded). Limits: whether verify found every "
    "limit of the instance (torque, speed, position) kept, on the samples and, for speed and position, in its "
    "replay between them; \"VIOLATED\" names the kinds exceeded beyond verify's tolerance.";

const char* kProfileText =
    "Dolan-Moré performance profiles over all instances of the report: rho_s(tau) is the fraction of "
    "instances on which method s has a ratio <= tau. Energy: ratio E / E_best (best known energy). Time: "
    "ratio t / t_min, t_min the least wall time among the verified solutions of the instance (times below 1 ms "
    "count as 1 ms); logarithmic tau axis. A missing, failed or unverified result never reaches any tau.";

const char* kCss = R"(body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:1.5em auto;max-width:1200px;padding:0 1em;color:#222;line-height:1.4}
h1{font-size:1.6em;margin-bottom:.2em}h2{margin-top:1.8em;border-bottom:1px solid #ccc;padding-bottom:.2em}h3{margin-top:1.4em}
nav a{margin-right:1em}
table{border-collapse:collapse;margin:.6em 0 1.2em;font-size:.9em}
th,td{padding:.25em .6em;border-bottom:1px solid #e4e4e4;vertical-align:top}
th{background:#f3f4f6;text-align:left;border-bottom:2px solid #bbb}th.num{text-align:right}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
td.order{font-family:ui-monospace,Menlo,Consolas,monospace;font-size:.85em}
td.bad{color:#b00020}td.good{color:#1b7a1b}td.dim{color:#999}td.strong{font-weight:bold}
tr.group td{border-top:2px solid #bbb}
figure{display:inline-block;margin:.5em 1em .5em 0;vertical-align:top}
figure svg{max-width:100%;height:auto;border:1px solid #ddd}
figcaption{font-size:.85em;color:#444;max-width:640px}
.note,.nofig{background:#fff6e0;border-left:4px solid #e0a000;padding:.4em .8em}
ul.notes li{margin:.2em 0}
p.small{font-size:.9em;color:#444}
)";

// The page up to and including its title heading.
std::string html_head(const std::string& title) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
         html_escape(title) + "</title>\n<style>\n" + kCss + "</style>\n</head>\n<body>\n<h1>" + html_escape(title) +
         "</h1>\n";
}


}  // namespace

std::string report_csv(const ReportData& d) {
  std::ostringstream o;
  o << "instance,method,status,energy,gap_percent,wall_time_s,nlp_solves,nodes,verified,order,file,"
       "peak_torque,peak_speed,torque_share,speed_share,limits_violated\n";
  for (const auto& inst : d.instances)
    for (const auto& e : inst.entries) {
      o << csv_field(inst.name) << ',' << csv_field(e.label) << ',' << status_text(e) << ','
        << (e.solved ? format_number("%.9g", e.result.energy) : "") << ','
        << (e.gap_percent ? format_number("%.6f", *e.gap_percent) : "") << ','
        << (e.present ? format_number("%.4f", e.result.wall_time_s) : "") << ','
        << (e.present ? std::to_string(e.result.nlp_solves) : "") << ',' << nodes_text(e.nodes) << ','
        << (e.verified ? "true" : "false") << ',' << csv_field(order_text(e.result.order)) << ','
        << csv_field(e.file) << ',' << optional_csv("%.9g", e.peak_torque) << ','
        << optional_csv("%.9g", e.peak_speed) << ',' << optional_csv("%.6g", e.torque_share) << ','
        << optional_csv("%.6g", e.speed_share) << ',' << limits_violated_csv(e) << '\n';
    }
  return o.str();
}

const OptionTable<ReportOptions>& report_option_table() {
  using namespace option_range;
  using O = ReportOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .text("gnuplot", "--gnuplot", &O::gnuplot,
                "The gnuplot program to draw figures with (PATH lookup, or a path; empty: no figures)")
          .text("title", "", &O::title, "The report's title")
          .number("gnuplot_timeout_s", "", &O::gnuplot_timeout_s, above(0),
                  "Seconds per figure before gnuplot is stopped")
          .nested(&O::verify, verify_option_table(), "verify", FlagFilter::none());
  return table;
}

void ReportOptions::validate() const {
  report_option_table().validate(*this);
  verify.validate();
}

ReportSummary write_report(const std::vector<std::string>& inputs, const std::string& out_dir,
                           const ReportOptions& options) {
  options.validate();
  if (out_dir.empty()) throw InputError("report: --out: no output folder given");
  const std::vector<std::string> files = expand_report_inputs(inputs);
  {
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec || !fs::is_directory(out_dir))
      throw InputError("report: --out: cannot create folder '" + out_dir + "'" + (ec ? ": " + ec.message() : ""));
    for (const char* name : {"index.html", "index.md", "results.csv"}) check_output_file(out_dir + "/" + name);
  }
  const ReportData d = build_report_data(files, options.verify);
  const AllFigures figs = draw_figures(d, out_dir, options);

  ReportSummary summary;
  summary.files = d.files;
  summary.results = d.results;
  summary.instances = static_cast<int>(d.instances.size());
  summary.methods = static_cast<int>(d.labels.size());
  summary.skipped = d.skipped;
  summary.notes = d.notes;
  summary.figures_drawn = figs.all_drawn;
  summary.figures_note = figs.note.empty() ? figs.first_failure : figs.note;
  if (!summary.figures_note.empty()) summary.notes.push_back(summary.figures_note);

  const std::string overview = std::to_string(d.files) + " input files, " + std::to_string(d.results) +
                               " results read" +
                               (d.skipped.empty() ? "" : ", " + std::to_string(d.skipped.size()) + " skipped") +
                               "; " + std::to_string(d.instances.size()) + " instances, " +
                               std::to_string(d.labels.size()) + " methods.";
  const Table t_instances = instances_table(d);
  const Table t_methods = methods_table(d), t_best = virtual_best_table(d), t_results = results_table(d),
              t_paper = paper_table(d), t_claims = claims_table(d), t_profile = profile_table(d);

  // ---- HTML ----
  std::ostringstream h;
  h << html_head(options.title) << "<p>" << html_escape(overview) << "</p>\n"
    << "<nav><a href=\"#summary\">Summary</a><a href=\"#instances\">Per instance</a>"
       "<a href=\"#paper\">Paper reproduction</a><a href=\"#profiles\">Profiles</a>"
       "<a href=\"#figures\">Figures</a>";
  for (const auto& section : options.sections)
    h << "<a href=\"#" << html_escape(section.id) << "\">" << html_escape(section.title) << "</a>";
  h << "<a href=\"#notes\">Notes</a></nav>\n";
  if (!figs.note.empty()) h << "<p class=\"note\">" << html_escape(figs.note) << "</p>\n";
  h << "<h2 id=\"summary\">Summary</h2>\n<p class=\"small\">" << html_escape(definitions(options)) << "</p>\n"
    << html_table(t_methods) << "<h3>Virtual best per instance</h3>\n" << html_table(t_best);
  h << "<h2 id=\"instances\">Results per instance</h2>\n<h3>Instances</h3>\n" << html_table(t_instances)
    << "<h3>Results</h3>\n<p class=\"small\">" << html_escape(kPeakText) << "</p>\n" << html_table(t_results);
  h << "<h2 id=\"paper\">Paper reproduction</h2>\n"
    << "<p class=\"small\">Our best order (the virtual best) next to the paper's two orders, each solved by our "
       "fixed-order optimiser (results labelled fixed-order reference:paper-multistart / "
       "reference:paper-bonmin; \"not run\" when there is none).</p>\n"
    << html_table(t_paper) << "<h3>The paper's stated comparisons</h3>\n" << html_table(t_claims);
  h << "<h2 id=\"profiles\">Performance profiles</h2>\n<p class=\"small\">" << html_escape(kProfileText) << "</p>\n"
    << html_table(t_profile) << html_figure(figs.energy_profile, "profile", "Performance profile of energy")
    << html_figure(figs.time_profile, "profile", "Performance profile of wall time");
  h << "<h2 id=\"figures\">Figures per instance</h2>\n"
    << "<p class=\"small\">For each instance its best result: the workspace (waypoints numbered by id, start "
       "and goal, the end-effector path, the arm drawn at each passage time; equal axis scales), and the joint "
       "velocities and torques against time with the passage times dashed.</p>\n";
  for (std::size_t i = 0; i < d.instances.size(); ++i) {
    const auto& f = figs.per_instance[i];
    h << "<h3 id=\"fig-" << html_escape(f.workspace.name.substr(10)) << "\">" << html_escape(d.instances[i].name)
      << "</h3>\n";
    const std::string robot = robot_summary(d.instances[i].instance);
    if (!robot.empty()) h << "<p class=\"small\">" << html_escape(robot) << "</p>\n";
    if (!f.caption.empty()) h << "<p class=\"small\">" << html_escape(f.caption) << "</p>\n";
    h << html_figure(f.workspace, "workspace", d.instances[i].name + ": workspace")
      << html_figure(f.motion, "motion", d.instances[i].name + ": joint velocities and torques");
  }
  for (const auto& section : options.sections)
    h << "<h2 id=\"" << html_escape(section.id) << "\">" << html_escape(section.title) << "</h2>\n" << section.html;
  h << "<h2 id=\"notes\">Notes</h2>\n";
  if (summary.notes.empty()) {
    h << "<p>None: every result was read and passed verify, and no method is missing.</p>\n";
  } else {
    h << "<ul class=\"notes\">\n";
    for (const auto& n : summary.notes) h << "<li>" << html_escape(n) << "</li>\n";
    h << "</ul>\n";
  }
  h << "</body>\n</html>\n";

  // ---- Markdown ----
  std::ostringstream m;
  m << "# " << options.title << "\n\n" << overview << "\n\n";
  if (!figs.note.empty()) m << "> " << figs.note << "\n\n";
  m << "## Summary\n\n" << definitions(options) << "\n\n" << md_table(t_methods) << "\n### Virtual best per instance\n\n"
    << md_table(t_best) << "\n## Results per instance\n\n### Instances\n\n" << md_table(t_instances)
    << "\n### Results\n\n" << kPeakText << "\n\n" << md_table(t_results)
    << "\n## Paper reproduction\n\n" << md_table(t_paper) << "\n### The paper's stated comparisons\n\n"
    << md_table(t_claims) << "\n## Performance profiles\n\n" << kProfileText << "\n\n" << md_table(t_profile) << '\n'
    << md_figure(figs.energy_profile, "performance profile of energy")
    << md_figure(figs.time_profile, "performance profile of wall time") << "## Figures per instance\n\n";
  for (std::size_t i = 0; i < d.instances.size(); ++i) {
    const auto& f = figs.per_instance[i];
    m << "### " << d.instances[i].name << "\n\n";
    const std::string robot = robot_summary(d.instances[i].instance);
    if (!robot.empty()) m << robot << "\n\n";
    if (!f.caption.empty()) m << f.caption << "\n\n";
    m << md_figure(f.workspace, d.instances[i].name + " workspace")
      << md_figure(f.motion, d.instances[i].name + " joint velocities and torques");
  }
  for (const auto& section : options.sections) m << "## " << section.title << "\n\n" << section.markdown << '\n';
  m << "## Notes\n\n";
  if (summary.notes.empty()) m << "None.\n";
  for (const auto& n : summary.notes) m << "- " << md_escape(n) << '\n';

  summary.html_path = out_dir + "/index.html";
  summary.markdown_path = out_dir + "/index.md";
  summary.csv_path = out_dir + "/results.csv";
  write_file_atomically(summary.html_path, h.str());
  write_file_atomically(summary.markdown_path, m.str());
  write_file_atomically(summary.csv_path, report_csv(d));
  return summary;
}

ReportSummary write_sections_report(const std::string& out_dir, const ReportOptions& options) {
  options.validate();
  if (out_dir.empty()) throw InputError("report: --out: no output folder given");
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir))
    throw InputError("report: --out: cannot create folder '" + out_dir + "'" + (ec ? ": " + ec.message() : ""));
  for (const char* name : {"index.html", "index.md"}) check_output_file(out_dir + "/" + name);
  std::ostringstream h, m;
  h << html_head(options.title);
  m << "# " << options.title << "\n\n";
  for (const auto& section : options.sections) {
    h << "<h2 id=\"" << html_escape(section.id) << "\">" << html_escape(section.title) << "</h2>\n" << section.html;
    m << "## " << section.title << "\n\n" << section.markdown << '\n';
  }
  h << "</body>\n</html>\n";
  ReportSummary summary;
  summary.html_path = out_dir + "/index.html";
  summary.markdown_path = out_dir + "/index.md";
  write_file_atomically(summary.html_path, h.str());
  write_file_atomically(summary.markdown_path, m.str());
  return summary;
}

}  // namespace multigoal
