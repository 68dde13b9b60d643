// The history dashboard (report --db: flags of every run, trend plots, the folded table)
// and bench compare (any two runs, or runs of two histories), reports/history_*.hpp.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include <gtest/gtest.h>

#include "reports/bench/bench_history.hpp"
#include "reports/history_figures.hpp"
#include "reports/history_report.hpp"
#include "test_support.hpp"

namespace {

using namespace multigoal;
using test_support::quote;
using test_support::read_text;

class Dashboard : public test_support::ScratchFixture<Dashboard> {
 public:
  static constexpr const char* kScratchName = "dashboard-test";
};

struct KnownTask {
  std::string instance;
  std::optional<double> energy;
  double time_s;
};

// A run of suite "s" on day `day` of December 2026, commit "c0mmit" + its number, with these tasks (method "m").
std::int64_t add_run(BenchHistory& db, int day, const std::vector<KnownTask>& tasks, const std::string& suite = "s") {
  static int runs = 0;
  RunRecord r;
  r.suite = suite;
  r.suite_hash = "h";
  r.commit = "c0mmit" + std::to_string(++runs);
  char date[32];
  std::snprintf(date, sizeof date, "2026-12-%02dT03:00:00Z", day);
  r.started_at = date;
  r.state = "complete";
  const std::int64_t id = db.begin_run(r);
  for (const auto& k : tasks) {
    TaskRecord t;
    t.run_id = id;
    t.instance = k.instance;
    t.method = "m";
    t.key = k.instance + "|m";
    t.status = k.energy ? "optimal" : "failed";
    t.energy = k.energy;
    t.wall_time_s = k.time_s;
    t.node = "n1";
    db.record_task(t);
  }
  return id;
}

// Fourteen runs, one a day: a steady task, one that gets slower at run 6 and stays, one
// whose energy worsens at run 9 and recovers, one that fails at run 12, and one whose
// time wobbles by +-10% (never a flag).
void fill_fortnight(const std::string& file) {
  BenchHistory db(file, true);
  for (int k = 1; k <= 14; ++k) {
    const double wobble = 1.0 + 0.1 * std::sin(1.7 * k);
    add_run(db, k,
            {{"steady", 5.0, 1.0},
             {"slower", 5.0, k >= 6 ? 2.0 : 1.0},
             {"worse", k == 9 ? 5.5 : 5.0, 1.0},
             {"breaks", k == 12 ? std::nullopt : std::optional<double>(5.0), 1.0},
             {"wobbly", 5.0, 2.0 * wobble}});
  }
}

std::vector<std::string> texts(const std::vector<Regression>& flags) {
  std::vector<std::string> out;
  for (const auto& f : flags) out.push_back(f.text);
  return out;
}

const HistoryRow& row_of(const HistoryData& d, const std::string& instance) {
  for (const auto& r : d.rows)
    if (r.instance == instance) return r;
  throw std::runtime_error("no row " + instance);
}

// The dashboard flags each run against the one before it; bench compare of that pair,
// made from the two runs alone by another path, gives the same flags, run by run.
TEST_F(Dashboard, EveryRunsFlagsAreThoseOfBenchCompareOfItsPair) {
  const std::string file = path("fortnight.db");
  fill_fortnight(file);
  const BenchHistory db(file, false);
  const HistoryData d = build_history(db, "s");
  ASSERT_EQ(d.runs.size(), 14u);
  std::map<std::string, std::set<std::int64_t>> flagged;  // instance -> runs with a flag
  int compared_flags = 0;
  for (std::size_t k = 1; k < d.runs.size(); ++k) {
    const HistoryData c = compare_runs(db, d.runs[k - 1], db, d.runs[k]);
    EXPECT_EQ(c.regressions, d.run_flags[k]) << "run " << d.runs[k].id;
    for (const auto& row : d.rows) {
      EXPECT_EQ(texts(row.cells[k].flags), texts(row_of(c, row.instance).regressions))
          << row.instance << " run " << d.runs[k].id;
      if (!row.cells[k].flags.empty()) flagged[row.instance].insert(d.runs[k].id);
    }
    compared_flags += c.regressions;
  }
  const std::map<std::string, std::set<std::int64_t>> expected{
      {"slower", {d.runs[5].id}}, {"worse", {d.runs[8].id}}, {"breaks", {d.runs[11].id}}};
  EXPECT_EQ(flagged, expected);
  EXPECT_EQ(compared_flags, 3);
  // The latest pair is the report's: the same lines on the command line.
  const auto report = run("report --db " + quote(file) + " --out " + quote(path("rep")) + " --no-plots");
  const auto compare = run("bench compare --db " + quote(file) + " previous latest");
  ASSERT_EQ(report.code, 0) << report.err;
  ASSERT_EQ(compare.code, 0) << compare.err;
  auto regression_lines = [](const std::string& out) {
    std::vector<std::string> lines;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);)
      if (line.find("REGRESSION") != std::string::npos || line.find("regression(s)") != std::string::npos)
        lines.push_back(line.substr(line.find(':') + 1));
    return lines;
  };
  EXPECT_EQ(regression_lines(report.out), regression_lines(compare.out)) << report.out << compare.out;
  // A pair further apart: run 2 against run 9 sees the worse energy. (Not the slowdown:
  // the runs between, in the window, show the task at both speeds, and that spread is its noise.)
  const auto apart = run("bench compare --db " + quote(file) + " 2 9 --fail-on-regression");
  EXPECT_EQ(apart.code, 3) << apart.err;
  EXPECT_NE(apart.out.find("REGRESSION worse m: energy +10.00%"), std::string::npos) << apart.out;
  EXPECT_NE(apart.out.find("run 9 against run 2: 1 regression(s)"), std::string::npos) << apart.out;
}

TEST_F(Dashboard, RunsAreNamedByIdDateOrCommit) {
  const std::string file = path("names.db");
  fill_fortnight(file);
  const BenchHistory db(file, false);
  const std::vector<RunRecord> runs = db.runs("s");
  EXPECT_EQ(select_run(db, "latest", "s", "RUN").id, runs.back().id);
  EXPECT_EQ(select_run(db, "previous", "s", "RUN").id, runs[runs.size() - 2].id);
  EXPECT_EQ(select_run(db, std::to_string(runs[3].id), "s", "RUN").id, runs[3].id);
  EXPECT_EQ(select_run(db, "2026-12-07", "s", "RUN").id, runs[6].id);
  EXPECT_EQ(select_run(db, runs[2].commit, "s", "RUN").id, runs[2].id);
  EXPECT_EQ(select_run(db, "commit:" + runs[2].commit, "", "RUN").id, runs[2].id);
  EXPECT_THROW(select_run(db, "2025-01-01", "s", "RUN"), InputError);
  EXPECT_THROW(select_run(db, "999", "s", "RUN"), InputError);
  EXPECT_THROW(select_run(db, "c0", "s", "RUN"), InputError);  // too short to be a commit
  EXPECT_THROW(select_run(db, "latest", "nope", "RUN"), InputError);
  const auto same = run("bench compare --db " + quote(file) + " latest latest");
  EXPECT_EQ(same.code, 2);
  EXPECT_NE(same.err.find("both run"), std::string::npos) << same.err;
}

// Two histories of one suite (a merged Slurm sweep and a local run): compared across.
TEST_F(Dashboard, RunsOfTwoHistoriesOfOneSuiteCompare) {
  const std::string local = path("local.db"), sweep = path("sweep.db"), other = path("other.db");
  {
    BenchHistory a(local, true), b(sweep, true), c(other, true);
    add_run(a, 1, {{"x", 5.0, 1.0}, {"y", 5.0, 1.0}});
    add_run(b, 2, {{"x", 5.0, 1.0}, {"y", 6.0, 1.0}});
    add_run(c, 2, {{"x", 5.0, 1.0}}, "t");
  }
  const auto r = run("bench compare --db " + quote(sweep) + " --base-db " + quote(local) +
                     " latest latest --fail-on-regression --out " + quote(path("cmp")));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.out.find("REGRESSION y m: energy +20.00%"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("REGRESSION x"), std::string::npos) << r.out;
  EXPECT_NE(read_text(path("cmp") + "/index.html").find("energy +20.00%"), std::string::npos);
  const auto mixed = run("bench compare --db " + quote(other) + " --base-db " + quote(local) + " latest latest");
  EXPECT_EQ(mixed.code, 2);
  EXPECT_NE(mixed.err.find("suite"), std::string::npos) << mixed.err;
}

// Closed numbers: per run, the shifted geometric mean exp(mean log(t + 1)) - 1 of the
// method's times, and its tasks at the best energy any run found for their instance.
TEST_F(Dashboard, MethodTrendsAreShiftedMeansAndCountsAtTheBest) {
  const std::string file = path("trend.db");
  {
    BenchHistory db(file, true);
    add_run(db, 1, {{"a", 5.0, 1.0}, {"b", 7.0, 3.0}});
    add_run(db, 2, {{"a", 4.0, 0.0}, {"b", 7.0, 8.0}});
    add_run(db, 3, {{"a", std::nullopt, 1.0}});
  }
  const HistoryData d = build_history(BenchHistory(file, false), "s");
  const std::vector<MethodTrend> t = method_trends(d);
  ASSERT_EQ(t.size(), 1u);
  ASSERT_EQ(t[0].sgm_time_s.size(), 3u);
  EXPECT_NEAR(*t[0].sgm_time_s[0], std::sqrt(2.0 * 4.0) - 1.0, 1e-12);
  EXPECT_NEAR(*t[0].sgm_time_s[1], std::sqrt(1.0 * 9.0) - 1.0, 1e-12);
  EXPECT_NEAR(*t[0].sgm_time_s[2], 1.0, 1e-12);
  EXPECT_EQ(t[0].at_best, (std::vector<int>{1, 2, 0}));  // a: best 4.0 from run 2; b: 7.0 in both
  EXPECT_EQ(t[0].tasks, (std::vector<int>{2, 2, 1}));
}

// --last folds the wide table to the last K runs; --plot-runs bounds what is drawn, and a
// run drawn first is still compared with the run before it (loaded, not drawn).
TEST_F(Dashboard, LastFoldsTheTableAndPlotRunsBoundsThePlots) {
  const std::string file = path("fold.db");
  fill_fortnight(file);
  const BenchHistory db(file, false);
  const HistoryData all = build_history(db, "s");
  HistoryView view;
  view.last = 3;
  view.plot_runs = 9;  // from run 6 on: its slowdown is drawn as a flag
  const HistoryData d = build_history(db, "s", {}, view);
  ASSERT_EQ(d.runs.size(), 9u);
  EXPECT_EQ(d.runs.front().id, all.runs[5].id);
  EXPECT_EQ(d.run_flags.front(), 1);
  EXPECT_EQ(texts(row_of(d, "slower").cells.front().flags), texts(row_of(all, "slower").cells[5].flags));
  const std::string html = history_section(d).html;
  int headings = 0;
  for (std::size_t p = html.find("<th class=\"num\">run "); p != std::string::npos;
       p = html.find("<th class=\"num\">run ", p + 1))
    ++headings;
  EXPECT_EQ(headings, 3);
  EXPECT_NE(html.find("The last 3 runs"), std::string::npos);
}

// Real runs: ten of a small suite, then one with a deliberate change under the same task
// names (an order found by one random draw instead of nearest neighbour). The dashboard
// flags the changed tasks on their plots in the last run only.
TEST_F(Dashboard, TenRunsAndADeliberateChangeShowFlaggedOnItsPlot) {
  const std::string instance = std::string(MULTIGOAL_INSTANCES_DIR) + "/LIN-12A.json";
  auto suite = [&](const std::string& name, const std::string& nearest) {
    return write(name, R"({"name": "tiny", "time_limit_s": 30, "instances": [{"file": ")" + instance +
                           R"("}], "methods": [
      {"name": "paper-order", "command": ["solve", "--order", "reference:paper-multistart"]},
      {"name": "nearest", "command": ["baseline", "--method", )" + nearest + R"(]}]})");
  };
  const std::string normal = suite("tiny.json", R"("nearest")");
  const std::string changed = suite("tiny-changed.json", R"("random", "--count", "1")");
  const std::string db = path("real.db");
  for (int k = 0; k < 10; ++k) {
    const auto r = run("bench --suite " + quote(normal) + " --db " + quote(db) + " --time-repeats 1");
    ASSERT_EQ(r.code, 0) << r.err;
  }
  ASSERT_EQ(run("bench --suite " + quote(changed) + " --db " + quote(db) + " --time-repeats 1").code, 0);
  const std::string out = path("dash");
  const auto rep = run("report --db " + quote(db) + " --out " + quote(out));
  ASSERT_EQ(rep.code, 0) << rep.err;
  EXPECT_NE(rep.out.find("REGRESSION LIN-12A nearest: energy"), std::string::npos) << rep.out;

  // The changed task's plot: one flagged point, at the last run (x = 10); none elsewhere.
  auto flagged_points = [&](const std::string& stem) {
    const std::string gp = read_text(out + "/figures/" + stem + ".gp");
    const std::size_t b = gp.find("$ef << EOD\n"), e = gp.find("EOD\n", b + 11);
    EXPECT_NE(b, std::string::npos) << gp;
    return gp.substr(b + 11, e - b - 11);
  };
  const std::string changed_points = flagged_points("history-LIN-12A-nearest");
  EXPECT_EQ(changed_points.rfind("10 ", 0), 0u) << changed_points;
  EXPECT_EQ(std::count(changed_points.begin(), changed_points.end(), '\n'), 1) << changed_points;
  EXPECT_EQ(flagged_points("history-LIN-12A-paper-order"), "");
  const std::string methods = read_text(out + "/figures/history-methods.gp");
  EXPECT_NE(methods.find("set arrow from 10, graph 0"), std::string::npos);
  EXPECT_EQ(methods.find("set arrow from 9, graph 0"), std::string::npos);

  // The page: the flags first, then the plots (inline SVG), then the tables.
  const std::string html = read_text(out + "/index.html");
  const std::size_t flags = html.find("energy +"), trends = html.find("id=\"history-trends\""),
                    tables = html.find("id=\"history-runs\"");
  ASSERT_NE(flags, std::string::npos);
  EXPECT_LT(flags, trends);
  EXPECT_LT(trends, tables);
  EXPECT_NE(html.find("<svg", trends), std::string::npos);
  EXPECT_NE(html.find("LIN-12A / nearest (flagged in 1 run)"), std::string::npos);
}

}  // namespace
