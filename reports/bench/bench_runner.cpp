#include "reports/bench/bench_runner.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "base/build_info.hpp"
#include "base/file_write.hpp"
#include "base/median.hpp"
#include "nlp/nlp_solve.hpp"
#include "reports/bench/child_process.hpp"
#include "reports/bench/machine_info.hpp"
#include "solve/result.hpp"

namespace multigoal {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

double seconds_since(const std::chrono::steady_clock::time_point& t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

std::string file_stem_for(const std::string& text) {
  std::string s;
  for (char c : text) s += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' ? c : '_';
  return s;
}

struct RunningTask {
  const BenchTask* task = nullptr;
  pid_t pid = -1;
  std::chrono::steady_clock::time_point began;
  std::string started_at;
  std::vector<std::string> argv;
  std::string result_path, stderr_path;
  double budget_s = 0.0;      // time limit + grace: then SIGTERM
  bool term_sent = false, kill_sent = false;
  double term_sent_at = 0.0;  // seconds since began
  // Repeats of a short task: the first run's row, waiting for the time samples.
  std::optional<TaskRecord> first;
  std::vector<double> cpu_samples;
  int repeats_left = 0;
};

// The row for a task whose child has ended with `exit_code`.
TaskRecord task_record(const BenchSuite& suite, const RunningTask& r, std::int64_t run_id, int exit_code) {
  const BenchTask& task = *r.task;
  TaskRecord t;
  t.run_id = run_id;
  t.key = task.key;
  t.instance = suite.instances[task.instance].name;
  t.method = suite.methods[task.method].name;
  t.seed = task.seed;
  t.command = json(std::vector<std::string>(r.argv.begin() + 1, r.argv.end())).dump();
  t.process_time_s = seconds_since(r.began);
  t.exit_code = exit_code;
  t.started_at = r.started_at;
  t.ended_at = utc_now();
  t.node = host_name();
  if (r.kill_sent) t.error = "still running after its time limit and SIGTERM: killed (SIGKILL)";
  else if (r.term_sent) t.error = "still running " + std::to_string(static_cast<int>(r.budget_s)) +
                                  " s after it began (time limit + grace): stopped with SIGTERM";

  std::error_code ec;
  if (!fs::exists(r.result_path, ec)) {
    t.status = "failed";
    const std::string tail = stderr_tail(r.stderr_path);
    t.error += (t.error.empty() ? "" : "; ") + ("no result file (" + exit_text(exit_code) + ")") +
               (tail.empty() ? "" : ": " + tail);
    return t;
  }
  try {
    std::ifstream in(r.result_path);
    json j = json::parse(in);
    const Result result = result_from_json(j);
    t.status = status_label(result);  // a search cut short says so: "time_limit (order optimal)"
    if (has_solution(result.status)) t.energy = result.energy;
    t.order = result.order;
    t.wall_time_s = result.wall_time_s;
    t.nlp_solves = result.nlp_solves;
    j.erase("trajectory");  // 4001 samples x 7 series: re-solve the order to get them back
    t.result_json = j.dump();
    if (exit_code != 0 && exit_code != 3) t.error += (t.error.empty() ? "" : "; ") + exit_text(exit_code);
  } catch (const std::exception& e) {
    t.status = "failed";
    t.error += (t.error.empty() ? "" : "; ") + std::string("unreadable result file: ") + e.what();
  }
  return t;
}

std::string duration_text(double s) {
  char buf[32];
  if (s < 10) std::snprintf(buf, sizeof buf, "%.1f s", s);
  else if (s < 90) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 5400) std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

// The run to add rows to: with resume, the latest unfinished run of the suite (refused
// when the suite changed since); otherwise, or without one, a new run.
RunRecord find_or_begin_run(BenchHistory& history, const BenchSuite& suite, const BenchOptions& options,
                            const std::function<void(const std::string&)>& say) {
  const ShardSpec& shard = options.shard;
  const std::string commit = describe_commit();
  const std::string which = "suite '" + suite.name + "'" + (shard.whole() ? "" : " shard " + shard.text()) +
                            (options.batch.empty() ? "" : " batch '" + options.batch + "'");
  if (options.resume) {
    const std::optional<RunRecord> run =
        options.batch.empty() ? history.last_unfinished_run(suite.name, shard.index, shard.count)
                              : history.latest_batch_run(suite.name, shard.index, shard.count, options.batch);
    if (run) {
      if (run->suite_hash != suite.hash)
        throw InputError("--resume: " + which + " changed since run " + std::to_string(run->id) + " began (hash " +
                         run->suite_hash + ", now " + suite.hash + "): run without --resume to start a new run");
      // One run measures one build: results of two commits in it would compare nothing.
      if (run->commit != commit)
        throw InputError("--resume: run " + std::to_string(run->id) + " of " + which + " measured commit " +
                         run->commit + ", this is " + commit + ": run without --resume to start a new run");
      if (run->state == "complete") return *run;  // a batch run that had finished: nothing to do
      history.set_run_state(run->id, "running", "");
      return *run;
    }
    say("no unfinished run of " + which + " in " + options.db_path + ": starting a new one");
  }
  RunRecord r;
  r.suite = suite.name;
  r.suite_file = suite.file;
  r.suite_hash = suite.hash;
  r.commit = commit;
  r.binary = options.binary;
  r.machine = host_name();
  r.cpu = cpu_model();
  r.cores = static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN));
  r.jobs = options.jobs;
  r.started_at = utc_now();
  r.state = "running";
  r.tasks_total = static_cast<int>(shard_tasks(suite, shard).size());
  r.shard_index = shard.index;
  r.shard_count = shard.count;
  r.batch = options.batch;
  r.id = history.begin_run(r);
  return r;
}

// The instance file of each suite instance: its own file, or the generated one written
// into `work`.
std::vector<std::string> instance_files(const BenchSuite& suite, const std::string& work) {
  std::vector<std::string> files(suite.instances.size());
  for (std::size_t i = 0; i < suite.instances.size(); ++i) {
    const SuiteInstance& s = suite.instances[i];
    if (!s.generator) {
      files[i] = s.file;
      continue;
    }
    files[i] = (fs::path(work) / (file_stem_for(s.name) + ".instance.json")).string();
    write_json_file(files[i], generated_instance_json(s.instance, *s.generator));
  }
  return files;
}

RunningTask start_task(const BenchSuite& suite, const BenchTask& task, const BenchOptions& options,
                       const std::string& instance_file, const std::string& result_dir, const std::string& work) {
  const SuiteMethod& m = suite.methods[task.method];
  RunningTask r;
  r.task = &task;
  const std::string stem = file_stem_for(suite.instances[task.instance].name + "--" + m.name +
                                         (task.seed ? "--seed" + std::to_string(*task.seed) : ""));
  r.result_path = (fs::path(result_dir) / (stem + ".json")).string();
  r.stderr_path = (fs::path(work) / (stem + ".stderr")).string();
  std::error_code ec;
  fs::remove(r.result_path, ec);  // a stale file must not pass for this task's result
  char limit[32];
  std::snprintf(limit, sizeof limit, "%g", m.time_limit_s);
  r.argv.push_back(options.binary);
  r.argv.insert(r.argv.end(), m.command.begin(), m.command.end());
  r.argv.insert(r.argv.end(), {instance_file, "--time-limit", limit});
  if (task.seed) r.argv.insert(r.argv.end(), {"--seed", std::to_string(*task.seed)});
  r.argv.insert(r.argv.end(), {"--out", r.result_path});
  r.budget_s = m.time_limit_s + options.kill_grace_s;
  r.started_at = utc_now();
  r.began = std::chrono::steady_clock::now();
  r.pid = spawn_child(r.argv, r.stderr_path);
  return r;
}

// SIGTERM once the budget is spent, SIGKILL `grace_s` after that.
void enforce_budget(RunningTask& r, double grace_s) {
  const double age = seconds_since(r.began);
  if (!r.term_sent && age > r.budget_s) {
    ::kill(r.pid, SIGTERM);
    r.term_sent = true;
    r.term_sent_at = age;
  } else if (r.term_sent && !r.kill_sent && age > r.term_sent_at + grace_s) {
    ::kill(r.pid, SIGKILL);
    r.kill_sent = true;
  }
}

// The time a repeat is judged by: the method's own, else the child's.
double method_time(const TaskRecord& t) { return t.wall_time_s ? *t.wall_time_s : t.process_time_s; }

// `t` is the row of the run of `r` that just ended. true: run the task again (the row is
// kept in `r` until the last repeat); false: `t` is the row to record, with the samples.
bool repeat_or_finish(RunningTask& r, TaskRecord& t, const BenchOptions& options) {
  if (!r.first) {
    if (t.status == "failed" || options.time_repeats < 2 || !(method_time(t) < options.short_task_s)) return false;
    t.time_samples = {method_time(t)};
    r.cpu_samples = {t.cpu_time_s.value_or(0.0)};
    r.first = t;
    r.repeats_left = options.time_repeats - 1;
    return true;
  }
  TaskRecord first = *r.first;
  if (t.status == "failed") {
    first.error += (first.error.empty() ? "" : "; ") + ("repeat " + std::to_string(first.time_samples.size() + 1) +
                                                        " for timing failed: " + t.error.substr(0, 300));
  } else {
    first.time_samples.push_back(method_time(t));
    r.cpu_samples.push_back(t.cpu_time_s.value_or(0.0));
    const bool same = t.status == first.status && t.order == first.order &&
                      t.energy.has_value() == first.energy.has_value() &&
                      (!t.energy || std::abs(*t.energy - *first.energy) <= 1e-9 * std::max(1.0, std::abs(*first.energy)));
    if (!same)
      first.error += (first.error.empty() ? "" : "; ") + ("repeat " + std::to_string(first.time_samples.size()) +
                                                          " for timing gave another result: " + t.status +
                                                          (t.energy ? " " + std::to_string(*t.energy) : ""));
    if (--r.repeats_left > 0 && t.status == first.status) {
      r.first = first;
      return true;
    }
  }
  const double m = median(first.time_samples);
  if (first.wall_time_s) first.wall_time_s = m;
  else first.process_time_s = m;
  if (first.cpu_time_s) first.cpu_time_s = median(r.cpu_samples);
  if (t.max_rss_mb && (!first.max_rss_mb || *t.max_rss_mb > *first.max_rss_mb)) first.max_rss_mb = t.max_rss_mb;
  t = first;
  return false;
}

// The same child command again, for a repeat.
RunningTask restart_task(RunningTask r) {
  std::error_code ec;
  fs::remove(r.result_path, ec);
  r.term_sent = r.kill_sent = false;
  r.term_sent_at = 0.0;
  r.began = std::chrono::steady_clock::now();
  r.pid = spawn_child(r.argv, r.stderr_path);
  return r;
}

std::string done_line(const TaskRecord& t, int recorded, int total, double elapsed_s, double left_s) {
  char energy[32] = "";
  if (t.energy) std::snprintf(energy, sizeof energy, " %.6f", *t.energy);
  return std::to_string(recorded) + "/" + std::to_string(total) + " " + t.instance + " " + t.method +
         (t.seed ? " seed=" + std::to_string(*t.seed) : "") + ": " + t.status + energy + " in " +
         duration_text(t.process_time_s) +
         (t.time_samples.size() > 1 ? " (method time: median of " + std::to_string(t.time_samples.size()) + ")" : "") +
         " | elapsed " + duration_text(elapsed_s) +
         (recorded < total ? ", about " + duration_text(left_s) + " left" : "") +
         (t.status == "failed" ? " | " + t.error.substr(0, 200) : "");
}


}  // namespace

const OptionTable<BenchOptions>& bench_option_table() {
  using namespace option_range;
  using O = BenchOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .number("jobs", "--jobs", &O::jobs, closed(1, 256), "Tasks run at once")
          .flag("resume", "--resume", &O::resume,
                "Continue the latest unfinished run of the suite (and shard): only its missing tasks")
          .custom(
              "shard", "--shard", [](const O& o) { return o.shard.text(); },
              [](O& o, const std::string& text) { o.shard = parse_shard(text); },
              "Run only shard I of N (I/N, 0 <= I < N): a fixed part of the tasks; 0/1: the whole suite")
          .text("batch", "--batch", &O::batch,
                "Name of the sweep the shards belong to (bench slurm sets it); with --resume, a finished shard "
                "of the batch runs nothing")
          .number("kill_grace_s", "--kill-grace", &O::kill_grace_s, above(0),
                  "Seconds past a task's time limit before SIGTERM, and again before SIGKILL")
          .number("time_repeats", "--time-repeats", &O::time_repeats, closed(1, 20),
                  "Runs in all of a task whose first run took less than --short-task; its time is their median")
          .number("short_task_s", "--short-task", &O::short_task_s, at_least(0),
                  "Seconds below which a task counts as short (see --time-repeats)");
  return table;
}

void BenchOptions::validate() const {
  if (db_path.empty()) throw InputError("--db: no database file given");
  bench_option_table().validate(*this);
  if (binary.empty() || ::access(binary.c_str(), X_OK) != 0)
    throw InputError("bench: cannot execute the multigoal binary '" + binary + "'");
  if (batch.size() > 100 || batch.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") !=
                                std::string::npos)
    throw InputError("batch (--batch): '" + batch + "' is not a name of at most 100 letters, digits, '.', '_' or '-'");
}

std::string describe_commit() { return build_commit(); }

int task_cores(const SuiteMethod& method, int cores) {
  int want = 1;
  for (std::size_t k = 0; k + 1 < method.command.size(); ++k)
    if (method.command[k] == "--jobs") want = std::atoi(method.command[k + 1].c_str());
  if (want <= 0) want = cores;  // --jobs 0: every core
  return std::clamp(want, 1, std::max(1, cores));
}

int next_task_to_start(const std::vector<int>& waiting, int free, int running) {
  for (std::size_t k = 0; k < waiting.size(); ++k)
    if (waiting[k] > 0 && (waiting[k] <= free || running == 0)) return static_cast<int>(k);
  return -1;
}


BenchOutcome run_bench(const BenchSuite& suite, const BenchOptions& options, const BenchProgress& progress) {
  options.validate();
  auto say = [&progress](const std::string& line) {
    if (progress) progress(line);
  };
  BenchHistory history(options.db_path, true);  // refuses an unwritable --db now
  if (!options.results_dir.empty()) {
    std::error_code ec;
    fs::create_directories(options.results_dir, ec);
    if (ec) throw InputError("--results-dir: cannot create '" + options.results_dir + "': " + ec.message());
    check_output_file((fs::path(options.results_dir) / "probe.json").string());
  }
  const RunRecord run = find_or_begin_run(history, suite, options, say);

  BenchOutcome outcome;
  outcome.run_id = run.id;
  const std::vector<int> mine = shard_tasks(suite, options.shard);
  outcome.total = static_cast<int>(mine.size());
  const std::set<std::string> done = history.task_keys(run.id);
  std::vector<const BenchTask*> pending;
  for (int t : mine)
    if (!done.count(suite.tasks[t].key)) pending.push_back(&suite.tasks[t]);
  outcome.recorded_before = outcome.total - static_cast<int>(pending.size());
  if (run.state == "complete") {
    say("run " + std::to_string(run.id) + " (" + options.batch + ", shard " + options.shard.text() +
        ") is complete already: nothing to run");
    return outcome;
  }

  // Work folder: generated instances, stderr of the children, results unless kept.
  std::string work = (fs::temp_directory_path() / "multigoal-bench-XXXXXX").string();
  if (!::mkdtemp(work.data()))
    throw InputError("bench: cannot create a work folder in " + fs::temp_directory_path().string());
  struct RemoveOnExit {
    std::string dir;
    ~RemoveOnExit() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{work};
  std::string result_dir = work;
  if (!options.results_dir.empty()) {
    result_dir = options.results_per_run
                     ? (fs::path(options.results_dir) / ("run-" + std::to_string(run.id))).string()
                     : options.results_dir;
    fs::create_directories(result_dir);
  }
  const std::vector<std::string> files = instance_files(suite, work);

  const auto began = std::chrono::steady_clock::now();
  say("run " + std::to_string(run.id) + " of suite '" + suite.name + "' (hash " + suite.hash + ")" +
      (options.shard.whole() ? "" : ", shard " + options.shard.text()) + ": " +
      std::to_string(outcome.total) + " tasks, " + std::to_string(outcome.recorded_before) + " recorded before, " +
      std::to_string(pending.size()) + " to run, " +
      (options.jobs_are_cores ? "on " + std::to_string(options.jobs) + " cores (a task takes its --jobs)"
                              : std::to_string(options.jobs) + " at a time"));

  std::vector<RunningTask> running;
  // The cores each waiting task takes (0 once started); with jobs counting tasks, one each.
  std::vector<int> waiting(pending.size(), 1);
  if (options.jobs_are_cores)
    for (std::size_t k = 0; k < pending.size(); ++k) waiting[k] = task_cores(suite.methods[pending[k]->method], options.jobs);
  std::vector<int> cores_of_running;  // parallel to running
  // Process time per method over the tasks recorded in this call, for the estimate of
  // what is left: methods differ by orders of magnitude (a solve, a 60 s bnb).
  std::vector<double> method_seconds(suite.methods.size(), 0.0);
  std::vector<int> method_tasks(suite.methods.size(), 0);
  double busy_s = 0.0;
  auto seconds_left = [&]() {
    const double overall = busy_s / std::max(1, outcome.recorded);
    auto mean = [&](int m) { return method_tasks[m] ? method_seconds[m] / method_tasks[m] : overall; };
    double left = 0.0;
    for (std::size_t k = 0; k < pending.size(); ++k)
      if (waiting[k] > 0) left += mean(pending[k]->method) * (options.jobs_are_cores ? waiting[k] : 1);
    for (std::size_t i = 0; i < running.size(); ++i)
      left += std::max(0.0, mean(running[i].task->method) - seconds_since(running[i].began)) *
              (options.jobs_are_cores ? cores_of_running[i] : 1);
    return left / options.jobs;
  };
  bool forwarded = false;
  while (true) {
    while (!StopToken::signals().stop_requested()) {
      int used = 0;
      for (int c : cores_of_running) used += c;
      const int k = next_task_to_start(waiting, options.jobs - used, static_cast<int>(running.size()));
      if (k < 0) break;
      const BenchTask& task = *pending[k];
      running.push_back(start_task(suite, task, options, files[task.instance], result_dir, work));
      cores_of_running.push_back(waiting[k]);
      waiting[k] = 0;
    }
    if (running.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));

    if (StopToken::signals().stop_requested() && !forwarded) {
      for (auto& r : running) {
        ::kill(r.pid, SIGTERM);
        r.term_sent = true;
        r.term_sent_at = seconds_since(r.began);
      }
      forwarded = true;
      say("interrupted: stopping " + std::to_string(running.size()) +
          " running task(s); they are not recorded (--resume runs them again)");
    }
    for (auto it = running.begin(); it != running.end();) {
      RunningTask& r = *it;
      int status = 0;
      struct rusage usage {};
      const pid_t got = ::wait4(r.pid, &status, WNOHANG, &usage);
      if (got == 0) {
        enforce_budget(r, options.kill_grace_s);
        ++it;
        continue;
      }
      const int exit_code = got < 0 ? 127 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      // After an interrupt every result is cut short: record none of them.
      if (!forwarded && !StopToken::signals().stop_requested()) {
        TaskRecord t = task_record(suite, r, run.id, exit_code);
        t.cpu_time_s = cpu_seconds(usage);
        t.max_rss_mb = usage.ru_maxrss / 1024.0;  // Linux reports KiB
        if (repeat_or_finish(r, t, options)) {
          r = restart_task(std::move(r));
          ++it;
          continue;
        }
        history.record_task(t);
        ++outcome.recorded;
        if (t.status == "failed") ++outcome.failed;
        busy_s += t.process_time_s;
        method_seconds[r.task->method] += t.process_time_s;
        ++method_tasks[r.task->method];
        say(done_line(t, outcome.recorded_before + outcome.recorded, outcome.total, seconds_since(began),
                      seconds_left()));
      }
      if (options.results_dir.empty()) {
        std::error_code ec;
        fs::remove(r.result_path, ec);
      }
      cores_of_running.erase(cores_of_running.begin() + (it - running.begin()));
      it = running.erase(it);
    }
  }

  outcome.elapsed_s = seconds_since(began);
  outcome.interrupted = outcome.recorded_before + outcome.recorded < outcome.total;
  history.set_run_state(run.id, outcome.interrupted ? "interrupted" : "complete", outcome.interrupted ? "" : utc_now());
  return outcome;
}

}  // namespace multigoal
