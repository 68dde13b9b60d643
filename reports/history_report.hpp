#pragma once
// The bench history as a report (`multigoal report --db FILE`, the dashboard) and as a
// comparison of two chosen runs (`multigoal bench compare`): per instance, method and
// seed, energy and time across the stored runs of one suite, and regression flags of a
// run against the run before it (same suite):
//   - energy: both solved and E_latest > E_previous (1 + energy_relative)        (0.1%).
//             Not flagged, with a note: a search stopped at its time limit whose CPU
//             time fell by more than time_relative (it searched less, on a loaded machine).
//   - time:   both solved, on the same node, t_latest > t_previous (1 + r) with
//             r = max(time_relative (25%), spread_factor (3) x the task's noise),
//             and t_latest - t_previous > time_floor_s (timer noise on short tasks),
//             and, when both runs measured it, CPU time grew by as much: a task that
//             only waited longer for a loaded machine did not get slower itself.
//             The noise is the largest relative spread (max - min) / median the task
//             has shown: among the timing repeats of either run (bench --time-repeats),
//             and across the earlier runs of the comparison's window that ran it on the
//             same node (three or more); and r is at least exp(spread_factor x sigma) - 1,
//             sigma the run pair's own noise (HistoryData::run_sigma): on a machine where
//             identical tasks differ by 15% from run to run, a 30% change says nothing.
//   - run:    the median time ratio of the run pair (drift) above 1 + time_relative, and
//             the median CPU-time ratio too (when measured): the whole run got slower
//             (a slower machine, or a change slowing everything). A task whose node differs is not compared on time: another
//             machine is another clock.
//   - failed: solved in the previous run, recorded without a solution in the latest.
// A comparison's window is the run compared, the run it is compared against, and the
// runs before those, kHistoryWindow in all: the same pair always gets the same flags,
// whether the dashboard draws it or bench compare asks for it.
// Time is the method's own wall time (result file; the median of the repeats), else the
// child's process time. Tasks missing from either run are not compared (a run still
// going, a changed suite).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "base/option_table.hpp"
#include "reports/bench/bench_history.hpp"
#include "reports/report.hpp"
#include "reports/report_figures.hpp"

namespace multigoal {

// What counts as a regression of the latest run against the previous one (the
// defaults are the benchmark issue's; report --energy-threshold, --time-threshold,
// --time-floor).
struct HistoryThresholds {
  double energy_relative = 0.001;  // energy worse by more than this fraction
  double time_relative = 0.25;     // and time slower by more than this fraction
  double time_floor_s = 0.1;       // and by more than this many seconds
  double spread_factor = 3.0;      // or, when larger, this many times the task's noise
  void validate() const;           // throws InputError naming the option
};
const OptionTable<HistoryThresholds>& history_threshold_option_table();

struct Regression {
  std::string kind;         // "energy", "time", "failed"
  double previous = 0.0, latest = 0.0;  // energies or times (failed: the previous energy, 0)
  std::string text;         // e.g. "energy +0.52% (7.917035 -> 7.958210)"
};

struct HistoryCell {
  bool present = false;     // the run has a row for this task
  std::string status;
  std::optional<double> energy;
  std::optional<double> time_s;
  // The method's search ended at its time limit (bnb, bonmin: termination; heuristic:
  // the local search's stop reason): its energy depends on the machine's speed and load.
  bool time_limited = false;
  std::optional<double> cpu_s;       // user + system time of the task
  std::string node;                  // where it ran
  std::vector<double> time_samples;  // its timing repeats, if any
  // Of the instance the task solved (instance_fingerprint); empty when its result has
  // none to read. Two runs of one task on different instances are not compared.
  std::string fingerprint;
  // This run against the run before it in HistoryData::runs, by the rules above: what
  // was flagged, and the energy and the time above which it would have been (absent
  // where that was not compared). The latest run's are also HistoryRow::regressions.
  std::vector<Regression> flags;
  std::optional<double> energy_flag_above, time_flag_above_s;
};


struct HistoryRow {
  std::string instance, method;
  std::optional<std::uint64_t> seed;
  std::vector<HistoryCell> cells;        // one per HistoryData::runs
  std::vector<Regression> regressions;   // latest against previous
  std::optional<double> noise;           // relative time spread the task has shown, if measured
  std::string note;                      // why a comparison was not made (e.g. another node)
};

// Which runs a history report shows.
struct HistoryView {
  int last = 10;        // the wide table's runs (report --last); the older ones are in history.csv
  int plot_runs = 60;   // runs drawn in the trend plots (report --plot-runs); the window's older ones are read too
};

constexpr int kHistoryWindow = 10;  // runs a comparison reads a task's noise from

struct HistoryData {
  std::string suite;
  std::vector<std::string> suites;       // every suite in the history
  std::vector<RunRecord> runs;           // of the suite, oldest first (bench compare: its window)
  std::vector<int> run_flags;            // per run: its flags against the run before it (0 for the first)
  std::vector<HistoryRow> rows;          // sorted by instance, method, seed
  std::int64_t latest = 0, previous = 0; // run ids compared (0: none): the last two of runs
  int regressions = 0;
  int table_runs = 10;                   // the wide table shows the last this many runs
  HistoryThresholds thresholds;
  // The run pair's own time noise: over the tasks both runs solved on one node, not at a
  // time limit, and above the time floor (kRunNoiseTasks or more, else none): the median
  // of t_latest / t_previous (a machine, or a build, faster or slower as a whole) and the
  // robust standard deviation of its logarithm (1.4826 x the median absolute deviation).
  int run_noise_tasks = 0;
  std::optional<double> run_drift, run_sigma;
  std::optional<double> run_cpu_drift;       // the same median of CPU times, when most tasks have them
  std::optional<Regression> run_regression;  // the whole run slower: drift over time_relative
};

constexpr int kRunNoiseTasks = 10;

// How many runs of `row` have flags against the run before them.
int flagged_runs(const HistoryRow& row);

// Whether a stored result (TaskRecord::result_json) says its search stopped at the time
// limit rather than by its own rule; an unreadable result says nothing (false).
bool stopped_by_time_limit(const std::string& result_json);

// `suite` empty: the suite of the latest run. Throws InputError when the history has no
// runs or no run of `suite` (the message lists the suites it has).
HistoryData build_history(const BenchHistory& history, const std::string& suite, const HistoryThresholds& thresholds = {},
                          const HistoryView& view = {});

// A run named on the command line, among the runs of `suite` (empty: any suite):
// "latest", "previous", a run id, a date YYYY-MM-DD (the latest run started that day),
// or a commit prefix of 4 or more characters (the latest run of that commit; "commit:"
// in front for a prefix of digits only). Throws InputError naming `what` and what the
// history has.
RunRecord select_run(const BenchHistory& history, const std::string& selector, const std::string& suite,
                     const std::string& what);

// bench compare: run `latest` of `history` against run `base` of `base_history` (the same
// history, or another of the same suite: a merged Slurm sweep against a local run), by
// the rules above, over a window of the base, the latest, and the runs of `history` before
// the latest. Throws InputError when the two runs are of different suites.
HistoryData compare_runs(const BenchHistory& base_history, const RunRecord& base, const BenchHistory& history,
                         const RunRecord& latest, const HistoryThresholds& thresholds = {});

// Per method and run, for the trend plots: the shifted geometric mean of the tasks'
// times (shift 1 s, over the tasks of the method the run has) and how many of its tasks
// reached the best energy any run of the history found for their instance (within 1e-6
// relative; instances told apart by fingerprint; inaccurate energies do not set it).
struct MethodTrend {
  std::string method;
  std::vector<std::optional<double>> sgm_time_s;  // per run of HistoryData::runs; none: no task
  std::vector<int> at_best, tasks;                // per run
};
std::vector<MethodTrend> method_trends(const HistoryData& data);


// The section for the report (HTML and Markdown), id "history": the latest run's flags
// first, then the trend plots (`method_figure`, `task_figures` parallel to data.rows;
// either may be left empty: no plots), then the runs and the wide table of the last
// data.table_runs runs.
ReportSection history_section(const HistoryData& data, const Figure* method_figure = nullptr,
                              const std::vector<Figure>& task_figures = {});
// What the comparison found, for a terminal: the pair and its count, the run-to-run
// noise, and one "  REGRESSION instance method: text" line per flag; each line but the
// flags starts with `prefix`.
std::string comparison_summary(const HistoryData& data, const std::string& prefix);

// history.csv: instance,method,seed,run_id,started_at,commit,status,energy,time_s,flags
std::string history_csv(const HistoryData& data);

}  // namespace multigoal
