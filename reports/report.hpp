#pragma once
// The report of a set of result files (`multigoal report RESULTS... --out DIR`):
// DIR/index.html (self-contained, figures inline), DIR/index.md (figures linked from
// DIR/figures/), DIR/results.csv.
//
// The files are read, verified and given their gaps by the results table
// (results_table.hpp, the rule kGapRule, shared with `multigoal summary`). One row per
// (instance, method label); several files for one pair: the best is kept and a note says
// so.
// Figures are drawn by gnuplot (svg terminal) run as a subprocess; without it the
// report is still written, with a note where the figures would be.

#include <optional>
#include <string>
#include <vector>

#include "base/option_table.hpp"
#include "reports/results_table.hpp"
#include "reports/text_escape.hpp"
#include "solve/result.hpp"
#include "solve/verify.hpp"

namespace multigoal {

// A section added by another part (the bench history, history_report.hpp): rendered
// after the figures and before the notes, in both files; `html` and `markdown` are its
// body, already escaped.
struct ReportSection {
  std::string id, title;
  std::string html, markdown;
};

struct ReportOptions {
  std::string gnuplot = "gnuplot";  // program (PATH lookup) or path; empty: no figures
  VerifyOptions verify;             // tolerances for the replay of every result
  std::string title = "multigoal report";
  double gnuplot_timeout_s = 60.0;  // per figure; a gnuplot that takes longer is killed
  std::vector<ReportSection> sections;  // extra sections (see ReportSection)

  void validate() const;            // throws InputError naming the option
};
// The report's options (the sections are content, not options; verify's tolerances have
// no flags here).
const OptionTable<ReportOptions>& report_option_table();

// What was written, for the caller to print.
struct ReportSummary {
  std::string html_path, markdown_path, csv_path;
  int files = 0;        // input files considered (folders expanded)
  int results = 0;      // of those, files read as results
  int instances = 0;
  int methods = 0;      // distinct method labels
  std::vector<std::string> skipped;  // "file: why", one per input that is not a result
  std::vector<std::string> notes;    // everything the report's notes section says
  bool figures_drawn = false;        // every figure was drawn
  std::string figures_note;          // why figures are missing; empty when all drawn
};

// Throws InputError (exit 2 on the command line) before any work when there are no
// inputs, an input folder holds no *.json, or out_dir cannot be created or written.
// Inputs that are not result files become notes, never exceptions.
ReportSummary write_report(const std::vector<std::string>& inputs, const std::string& out_dir,
                           const ReportOptions& options);

// A report of `options.sections` alone, in the same style: DIR/index.html and DIR/index.md
// (report --db without result files). Throws InputError when out_dir cannot be written.
ReportSummary write_sections_report(const std::string& out_dir, const ReportOptions& options);


// An instance's robot beyond the default arm, in one short line: its joint limits, gravity
// and friction, e.g. "limits: torque 1.2325/1.5569 N m, speed 3/3 rad/s; gravity 9.81 m/s^2;
// friction viscous 0.1/0.1 N m s/rad, Coulomb 0.05/0.05 N m" (joint 1/joint 2, "none" for
// a joint without that limit). Empty when it has none of them.
std::string robot_summary(const Instance& instance);

// ---- The data behind the report (exposed for tests and for other commands) ----

// One (instance, method label): the results-table row of the file kept for the pair, with
// its gap as the table gave it. `present` is false for a label that other instances have
// and this one does not (a missing method; the row is empty).
struct ReportEntry : ResultRow {
  std::string instance, label;
  bool present = false;
  std::optional<double> nodes;  // the result's "nodes" field, if any
  int files = 0;                // how many files gave this pair
};

struct InstanceReport {
  std::string name;
  Instance instance;                 // as embedded in the first result read for it
  std::vector<ReportEntry> entries;  // one per label of ReportData::labels, same order
  std::optional<double> best_energy; // best known, by kGapRule (ResultsTable::best_energy)
  int best_entry = -1;               // the virtual best in entries (one of the winners), or -1;
                                     // among ties a method without "order_source"
  std::vector<std::string> winners;  // labels of accurate verified results within 1e-6 relative
                                     // of the best
  int figure_entry = -1;             // the result drawn: the virtual best, else the
                                     // lowest-energy solved (unverified) result, or -1
};

struct MethodSummary {
  std::string label;
  int results = 0;    // instances with a result of this method (any status)
  int solved = 0;     // of those, with a solution
  int verified = 0;   // of those, passing verify
  int wins = 0;       // instances where its accurate verified energy is within 1e-6 rel. of the best
  std::optional<double> sgm_time_s;  // shifted geometric mean of wall time, shift 1 s,
                                     // over the instances with a result of this method
};

// One reference row of the paper-reproduction table.
struct PaperEnergy {
  bool run = false;              // a result labelled "fixed-order reference:<name>" exists
  bool solved = false, verified = false;
  double energy = 0.0;
  std::string status;            // status text, or "not run"
};

struct PaperRow {
  std::string instance;
  std::vector<int> best_order;   // the virtual best's order (empty: none)
  std::string best_label;
  std::optional<double> best_energy;
  std::vector<int> paper_multistart, paper_bonmin;  // empty when the instance lacks it
  bool matches_multistart = false, matches_bonmin = false;
  PaperEnergy multistart, bonmin;  // the paper's orders solved by our fixed-order optimiser
};

// A comparison the paper states, beside what we measure.
struct PaperClaim {
  std::string instance;
  std::string paper_statement;  // in words
  std::string formula;          // which quotient, with its denominator
  std::string paper_value;      // "2.29%", "> 5%"
  std::optional<double> measured_percent;
  std::string verdict;          // "agrees", "does not hold", "not run", ...
};

struct ProfileCurve {
  std::string label;
  std::vector<double> ratios;  // finite ratios, sorted; failures are left out
  int instances = 0;           // denominator: every instance of the report
};

struct ReportData {
  std::vector<std::string> labels;          // every method label, sorted
  std::vector<InstanceReport> instances;    // sorted by name
  std::vector<MethodSummary> methods;       // one per label, same order
  MethodSummary virtual_best;               // label "virtual best"
  std::vector<PaperRow> paper;              // instances with reference orders
  std::vector<PaperClaim> claims;           // LIN-18B and LAT-12
  std::vector<ProfileCurve> energy_profile; // E / E_best
  std::vector<ProfileCurve> time_profile;   // t / t_min among the verified solutions
  int files = 0, results = 0;
  std::vector<std::string> skipped;         // "file: why"
  std::vector<std::string> notes;           // duplicates, missing methods, failures, ...
};

// Files and folders (every *.json directly inside, sorted by name) to a list of files.
// Throws InputError when there are no inputs or nothing to read in them; a path that
// does not exist is kept (it becomes a "skipped" note when read).
std::vector<std::string> expand_report_inputs(const std::vector<std::string>& inputs);

ReportData build_report_data(const std::vector<std::string>& files, const VerifyOptions& verify);

// results.csv: one row per (instance, label), missing methods included (status
// "missing"): instance,method,status,energy,gap_percent,wall_time_s,nlp_solves,nodes,
// verified,order,file, then (appended, so the columns before keep their positions)
// peak_torque,peak_speed [N m, rad/s; largest over joints and samples], torque_share,
// speed_share [peak / limit as a fraction, largest over the joints with that limit; empty
// without one], limits_violated (empty when no limit was checked, "none" when all hold,
// else the kinds verify found violated, "torque speed position").
std::string report_csv(const ReportData& data);

// rho(tau) of a profile curve: fraction of instances whose ratio is <= tau.
double profile_fraction(const ProfileCurve& curve, double tau);

}  // namespace multigoal
