// The report generator on result files made here by solving two tiny instances
// (tests/fixtures/report/tiny-*.json, 2 and 3 waypoints, a fraction of a second each),
// plus committed fixtures: a failed result (status iteration_limit, energy null), a file
// that is not a result and a truncated one.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "base/number_format.hpp"
#include "reports/bench/bench_suite.hpp"
#include "reports/report.hpp"
#include "reports/report_common.hpp"
#include "reports/report_figures.hpp"
#include "reports/results_table.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/result.hpp"
#include "solve/tree_search_report.hpp"

namespace multigoal {
namespace {

namespace fs = std::filesystem;

// An energy lowered by this factor stays within verify's automatic tolerance.
constexpr double kWithinVerify = 1.0 - 3e-6;

const fs::path kFixtures = fs::path(MULTIGOAL_INSTANCES_DIR).parent_path() / "tests" / "fixtures" / "report";

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + what.size())) ++n;
  return n;
}

bool gnuplot_available() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

// A CSV line split on commas, with "quoted, fields" as the writer makes them.
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') out.back() += '"', ++i;
      else if (c == '"') quoted = false;
      else out.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

struct Solved {
  std::string file;
  double energy;
};

// results.csv's columns before peaks and limits were added (their positions must stay), and
// the columns appended after them; the summary's CSV the same without "nodes".
constexpr const char* kReportCsvOldHeader =
    "instance,method,status,energy,gap_percent,wall_time_s,nlp_solves,nodes,verified,order,file";
constexpr const char* kSummaryCsvOldHeader =
    "instance,method,status,energy,gap_percent,wall_time_s,nlp_solves,verified,order,file";
constexpr const char* kCsvNewColumns = "peak_torque,peak_speed,torque_share,speed_share,limits_violated";

double peak_abs(const std::vector<double>& v) {
  double p = 0.0;
  for (double x : v) p = std::max(p, std::fabs(x));
  return p;
}

class Report : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string pattern = (fs::temp_directory_path() / "multigoal-report-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    fs::create_directories(dir_ / "results");
    const Instance lin = load_instance((kFixtures / "tiny-lin18b.json").string());
    const Instance tiny = load_instance((kFixtures / "tiny-2.json").string());
    // LIN-18B (tiny): the paper's two orders by reference, and a "multistart" result
    lin_ms_ = solve(lin, {3, 1, 2}, "fixed-order", "reference:paper-multistart", "lin-ms.json");
    lin_bon_ = solve(lin, {1, 3, 2}, "fixed-order", "reference:paper-bonmin", "lin-bon.json");
    lin_heur_ = solve(lin, {2, 1, 3}, "multistart", "", "lin-heur.json");
    // TINY-2: a fixed order, and two files for the multistart label (the better is kept)
    tiny_fixed_ = solve(tiny, {1, 2}, "fixed-order", "", "tiny-fixed.json");
    tiny_heur_a_ = solve(tiny, {1, 2}, "multistart", "", "tiny-heur-a.json");
    tiny_heur_b_ = solve(tiny, {2, 1}, "multistart", "", "tiny-heur-b.json");
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  static Solved solve(const Instance& inst, const std::vector<int>& order, const std::string& method,
                      const std::string& source, const std::string& name) {
    Result r = solve_fixed_order(inst, order, FixedOrderOptions{});
    EXPECT_TRUE(has_solution(r.status)) << name;
    r.method = method;
    r.order_source = source;
    const std::string file = (dir_ / "results" / name).string();
    write_json_file(file, result_to_json(r));
    return {file, r.energy};
  }

  // Every solved file, the failed one, and the two bad files.
  static std::vector<std::string> all_inputs() {
    return {lin_ms_.file,      lin_bon_.file,       lin_heur_.file,
            tiny_fixed_.file,  tiny_heur_a_.file,   tiny_heur_b_.file,
            (kFixtures / "failed-bnb.json").string(), (kFixtures / "not-a-result.json").string(),
            (kFixtures / "broken.json").string()};
  }

  // A copy of a solved file with another status, method and energy (energy * factor): a
  // factor within verify's energy tolerance (a few 1e-5 here, from the mesh and the
  // samples) still passes verify; 0.999 (an edit of 0.1%) and 0.5 do not.
  static Solved variant(const Solved& from, Status status, double factor, const std::string& method,
                        const std::string& name) {
    Result r = load_result(from.file);
    r.status = status;
    r.method = method;
    r.energy *= factor;
    const std::string file = (dir_ / "variants" / name).string();
    fs::create_directories(dir_ / "variants");
    write_json_file(file, result_to_json(r));
    return {file, r.energy};
  }

  static const ReportEntry& entry(const ReportData& d, const std::string& instance, const std::string& label) {
    for (const auto& inst : d.instances)
      for (const auto& e : inst.entries)
        if (inst.name == instance && e.label == label) return e;
    throw std::runtime_error("no entry " + instance + " / " + label);
  }

  static inline fs::path dir_;
  static inline Solved lin_ms_, lin_bon_, lin_heur_, tiny_fixed_, tiny_heur_a_, tiny_heur_b_;
};

TEST_F(Report, GapsAgainstTheBestVerifiedEnergy) {
  const ReportData d = build_report_data(all_inputs(), VerifyOptions{});
  EXPECT_EQ(d.files, 9);
  EXPECT_EQ(d.results, 7);
  ASSERT_EQ(d.skipped.size(), 2u);
  ASSERT_EQ(d.instances.size(), 2u);
  EXPECT_EQ(d.labels, (std::vector<std::string>{"bnb", "fixed-order", "fixed-order reference:paper-bonmin",
                                                "fixed-order reference:paper-multistart", "multistart"}));

  // LIN-18B: best of the three solved results, by hand
  const double best_lin = std::min({lin_ms_.energy, lin_bon_.energy, lin_heur_.energy});
  ASSERT_TRUE(d.instances[0].best_energy.has_value());
  EXPECT_EQ(d.instances[0].name, "LIN-18B");
  EXPECT_DOUBLE_EQ(*d.instances[0].best_energy, best_lin);
  const std::pair<std::string, double> lin[] = {{"fixed-order reference:paper-multistart", lin_ms_.energy},
                                                {"fixed-order reference:paper-bonmin", lin_bon_.energy},
                                                {"multistart", lin_heur_.energy}};
  for (const auto& [label, energy] : lin) {
    const ReportEntry& e = entry(d, "LIN-18B", label);
    EXPECT_TRUE(e.verified) << label << ": " << e.verify_note;
    ASSERT_TRUE(e.gap_percent.has_value()) << label;
    EXPECT_NEAR(*e.gap_percent, 100.0 * (energy - best_lin) / best_lin, 1e-9) << label;
  }
  // the failed result: shown, no gap, not verified, its nodes read
  const ReportEntry& bnb = entry(d, "LIN-18B", "bnb");
  EXPECT_TRUE(bnb.present);
  EXPECT_EQ(bnb.result.status, Status::IterationLimit);
  EXPECT_FALSE(bnb.solved);
  EXPECT_FALSE(bnb.verified);
  EXPECT_FALSE(bnb.gap_percent.has_value());
  ASSERT_TRUE(bnb.nodes.has_value());
  EXPECT_EQ(*bnb.nodes, 40.0);

  // TINY-2: two multistart files, the lower energy kept; a fixed order; bnb missing
  const double tiny_heur = std::min(tiny_heur_a_.energy, tiny_heur_b_.energy);
  const double best_tiny = std::min(tiny_heur, tiny_fixed_.energy);
  const ReportEntry& ms = entry(d, "TINY-2", "multistart");
  EXPECT_EQ(ms.files, 2);
  EXPECT_DOUBLE_EQ(ms.result.energy, tiny_heur);
  EXPECT_NEAR(*entry(d, "TINY-2", "fixed-order").gap_percent, 100.0 * (tiny_fixed_.energy - best_tiny) / best_tiny,
              1e-9);
  EXPECT_NEAR(*ms.gap_percent, 100.0 * (tiny_heur - best_tiny) / best_tiny, 1e-9);
  EXPECT_FALSE(entry(d, "TINY-2", "bnb").present);

  // wins and the virtual best
  for (const auto& m : d.methods)
    if (m.label == "multistart") {
      EXPECT_EQ(m.results, 2);
      EXPECT_EQ(m.wins, (tiny_heur <= best_tiny * (1 + 1e-6) ? 1 : 0) + (lin_heur_.energy <= best_lin ? 1 : 0));
    } else if (m.label == "bnb") {
      EXPECT_EQ(m.results, 1);
      EXPECT_EQ(m.solved, 0);
      EXPECT_EQ(m.wins, 0);
    }
  EXPECT_EQ(d.virtual_best.wins, 2);
  ASSERT_TRUE(d.virtual_best.sgm_time_s.has_value());

  // notes: the duplicate, the missing methods, the failure and the skipped files
  std::string notes;
  for (const auto& n : d.notes) notes += n + "\n";
  EXPECT_NE(notes.find("TINY-2 / multistart: 2 result files"), std::string::npos) << notes;
  EXPECT_NE(notes.find("TINY-2: no result for method 'bnb' (missing)"), std::string::npos) << notes;
  EXPECT_NE(notes.find("LIN-18B / bnb: no solution (status iteration_limit)"), std::string::npos) << notes;
  EXPECT_EQ(count_of(notes, "skipped: "), 2) << notes;

  // the energy profile: ratio E / E_best per verified result, failures never reach
  const auto& prof = d.energy_profile[4];  // multistart
  ASSERT_EQ(prof.label, "multistart");
  ASSERT_EQ(prof.ratios.size(), 2u);
  EXPECT_EQ(prof.instances, 2);
  EXPECT_DOUBLE_EQ(profile_fraction(d.energy_profile[0], INFINITY), 0.0);  // bnb never solves
  EXPECT_DOUBLE_EQ(profile_fraction(prof, 1e9), 1.0);
}

TEST_F(Report, PaperTableAndStatedComparisons) {
  const ReportData d = build_report_data(all_inputs(), VerifyOptions{});
  ASSERT_EQ(d.paper.size(), 1u);  // only LIN-18B carries reference orders
  const PaperRow& row = d.paper[0];
  EXPECT_EQ(row.paper_multistart, (std::vector<int>{3, 1, 2}));
  EXPECT_EQ(row.paper_bonmin, (std::vector<int>{1, 3, 2}));
  EXPECT_DOUBLE_EQ(row.multistart.energy, lin_ms_.energy);
  EXPECT_DOUBLE_EQ(row.bonmin.energy, lin_bon_.energy);
  // the best order is the virtual best's
  const double best = std::min({lin_ms_.energy, lin_bon_.energy, lin_heur_.energy});
  ASSERT_TRUE(row.best_energy.has_value());
  EXPECT_DOUBLE_EQ(*row.best_energy, best);
  EXPECT_EQ(row.matches_multistart, best == lin_ms_.energy);
  EXPECT_EQ(row.matches_bonmin, best == lin_bon_.energy);

  ASSERT_EQ(d.claims.size(), 2u);
  EXPECT_EQ(d.claims[0].instance, "LIN-18B");
  ASSERT_TRUE(d.claims[0].measured_percent.has_value());
  EXPECT_NEAR(*d.claims[0].measured_percent, 100.0 * (lin_ms_.energy - lin_bon_.energy) / lin_ms_.energy, 1e-9);
  EXPECT_EQ(d.claims[0].formula, "(E_multistart - E_bonmin) / E_multistart");
  EXPECT_EQ(d.claims[1].instance, "LAT-12");
  EXPECT_FALSE(d.claims[1].measured_percent.has_value());
  EXPECT_EQ(d.claims[1].verdict, "instance not in these results");
}

TEST_F(Report, CsvHasOneRowPerInstanceAndMethod) {
  ReportOptions options;
  options.gnuplot.clear();
  const fs::path out = dir_ / "csv";
  const ReportSummary s = write_report(all_inputs(), out.string(), options);
  EXPECT_EQ(s.results, 7);
  EXPECT_EQ(s.skipped.size(), 2u);

  std::ifstream in(out / "results.csv");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, std::string(kReportCsvOldHeader) + "," + kCsvNewColumns);
  std::set<std::pair<std::string, std::string>> pairs;
  std::map<std::pair<std::string, std::string>, std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    const auto f = split_csv(line);
    ASSERT_EQ(f.size(), 16u) << line;
    EXPECT_TRUE(pairs.insert({f[0], f[1]}).second) << "duplicate row: " << line;
    rows[{f[0], f[1]}] = f;
  }
  EXPECT_EQ(pairs.size(), 2u * 5u);  // 2 instances x 5 method labels, missing ones included
  const auto& ms = rows[{"LIN-18B", "fixed-order reference:paper-multistart"}];
  const auto& bon = rows[{"LIN-18B", "fixed-order reference:paper-bonmin"}];
  const double best = std::min({lin_ms_.energy, lin_bon_.energy, lin_heur_.energy});
  EXPECT_NEAR(std::stod(bon[4]), 100.0 * (lin_bon_.energy - best) / best, 1e-5);
  EXPECT_NEAR(std::stod(ms[3]), lin_ms_.energy, 1e-6 * lin_ms_.energy);
  EXPECT_EQ(ms[8], "true");
  EXPECT_EQ(ms[9], "3 1 2");
  const auto& bnb = rows[{"LIN-18B", "bnb"}];
  EXPECT_EQ(bnb[2], "iteration_limit");
  EXPECT_EQ(bnb[3], "");
  EXPECT_EQ(bnb[4], "");
  EXPECT_EQ(bnb[7], "40");
  EXPECT_EQ(bnb[8], "false");
  EXPECT_EQ((rows[{"TINY-2", "bnb"}][2]), "missing");
}

// The gap column of a CSV with a header line, keyed by the "file" column: empty when the
// row has no gap.
std::map<std::string, std::string> gaps_by_file(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  const auto head = split_csv(line);
  const auto column = [&head](const std::string& name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  const std::size_t gap = column("gap_percent"), file = column("file");
  std::map<std::string, std::string> out;
  while (std::getline(in, line)) {
    const auto f = split_csv(line);
    if (file < f.size() && !f[file].empty()) out[f[file]] = f.at(gap);
  }
  return out;
}

TEST_F(Report, SummaryAndReportGiveTheSameGaps) {
  // TINY-2: two accurate verified results, and below both an inaccurate one that passes
  // verify and an optimal one that does not (its energy halved): neither may be the best
  // known. LIN-18B: a failed result only, so no best known and no gaps.
  const Solved& lower = tiny_heur_a_.energy <= tiny_heur_b_.energy ? tiny_heur_a_ : tiny_heur_b_;
  const Solved& higher = &lower == &tiny_heur_a_ ? tiny_heur_b_ : tiny_heur_a_;
  const Solved capped = variant(lower, Status::Inaccurate, kWithinVerify, "capped", "capped.json");
  const Solved tampered = variant(lower, Status::Optimal, 0.5, "tampered", "tampered.json");
  const std::string failed = (kFixtures / "failed-bnb.json").string();
  const std::vector<std::string> files = {tiny_fixed_.file, higher.file, capped.file, tampered.file, failed,
                                          (kFixtures / "broken.json").string()};
  const double best = std::min(tiny_fixed_.energy, higher.energy);
  ASSERT_LT(capped.energy, best);
  ASSERT_LT(tampered.energy, capped.energy);
  auto gap = [best](double e) { return 100.0 * (e - best) / best; };
  const std::map<std::string, std::optional<double>> expected = {{tiny_fixed_.file, gap(tiny_fixed_.energy)},
                                                                 {higher.file, gap(higher.energy)},
                                                                 {capped.file, gap(capped.energy)},
                                                                 {tampered.file, std::nullopt},
                                                                 {failed, std::nullopt}};

  // the table the summary prints
  const ResultsTable table = load_results_table(files, VerifyOptions{});
  ASSERT_EQ(table.rows.size(), 5u);
  EXPECT_EQ(table.skipped.size(), 1u);
  ASSERT_EQ(table.best_energy.count("TINY-2"), 1u);
  EXPECT_DOUBLE_EQ(table.best_energy.at("TINY-2"), best);
  EXPECT_EQ(table.best_energy.count("LIN-18B"), 0u);
  for (const auto& row : table.rows) {
    const auto& want = expected.at(row.file);
    ASSERT_EQ(row.gap_percent.has_value(), want.has_value()) << row.file;
    if (want) {
      EXPECT_NEAR(*row.gap_percent, *want, 1e-9) << row.file;
    }
  }
  EXPECT_NE(results_markdown(table).find("gap to best verified accurate"), std::string::npos);

  // the report: same best known, same gap per file, the inaccurate result neither wins nor
  // stands as the virtual best
  const ReportData d = build_report_data(files, VerifyOptions{});
  const InstanceReport& tiny = d.instances.at(1);
  ASSERT_EQ(tiny.name, "TINY-2");
  ASSERT_TRUE(tiny.best_energy.has_value());
  EXPECT_DOUBLE_EQ(*tiny.best_energy, best);
  ASSERT_GE(tiny.best_entry, 0);
  EXPECT_DOUBLE_EQ(tiny.entries[tiny.best_entry].result.energy, best);
  EXPECT_EQ(std::count(tiny.winners.begin(), tiny.winners.end(), "capped"), 0);
  EXPECT_FALSE(d.instances.at(0).best_energy.has_value());
  for (const auto& inst : d.instances)
    for (const auto& e : inst.entries) {
      if (!e.present) continue;
      const auto& want = expected.at(e.file);
      ASSERT_EQ(e.gap_percent.has_value(), want.has_value()) << e.file;
      if (want) {
        EXPECT_NEAR(*e.gap_percent, *want, 1e-9) << e.file;
      }
    }

  // the files written: `multigoal summary --csv` and the report's results.csv
  ReportOptions options;
  options.gnuplot.clear();
  write_report(files, (dir_ / "same-gaps").string(), options);
  const fs::path summary_csv = dir_ / "same-gaps" / "summary.csv";
  std::string args;
  for (const auto& f : files) args += " " + f;
  const std::string bin = MULTIGOAL_BINARY;
  ASSERT_EQ(std::system((bin + " summary" + args + " --csv " + summary_csv.string() + " > /dev/null 2>&1").c_str()), 0);
  const auto from_summary = gaps_by_file(read_text(summary_csv));
  const auto from_report = gaps_by_file(read_text(dir_ / "same-gaps" / "results.csv"));
  for (const auto& [file, want] : expected) {
    ASSERT_EQ(from_summary.count(file), 1u) << file;
    ASSERT_EQ(from_report.count(file), 1u) << file;
    EXPECT_EQ(from_summary.at(file), from_report.at(file)) << file;
    if (want)
      EXPECT_NEAR(std::stod(from_summary.at(file)), *want, 1e-5) << file;
    else
      EXPECT_EQ(from_summary.at(file), "") << file;
  }
}

TEST_F(Report, KeptFileOfAMethodHoldsTheBestKnownEnergy) {
  // Three multistart files of TINY-2: the two accurate ones, and an inaccurate one that
  // passes verify with an energy below both. The report keeps the accurate lower one, so
  // that its best known energy is the summary's (the lower accurate energy).
  const Solved& lower = tiny_heur_a_.energy <= tiny_heur_b_.energy ? tiny_heur_a_ : tiny_heur_b_;
  const Solved inaccurate = variant(lower, Status::Inaccurate, kWithinVerify, "multistart", "multistart-inaccurate.json");
  const std::vector<std::string> files = {tiny_fixed_.file, tiny_heur_a_.file, tiny_heur_b_.file, inaccurate.file};
  const double best = std::min({tiny_fixed_.energy, tiny_heur_a_.energy, tiny_heur_b_.energy});

  const ResultsTable table = load_results_table(files, VerifyOptions{});
  EXPECT_DOUBLE_EQ(table.best_energy.at("TINY-2"), best);
  ASSERT_EQ(table.rows.at(3).file, inaccurate.file);
  ASSERT_TRUE(table.rows[3].gap_percent.has_value());
  EXPECT_NEAR(*table.rows[3].gap_percent, 100.0 * (inaccurate.energy - best) / best, 1e-9);

  const ReportData d = build_report_data(files, VerifyOptions{});
  ASSERT_TRUE(d.instances.at(0).best_energy.has_value());
  EXPECT_DOUBLE_EQ(*d.instances[0].best_energy, best);
  const ReportEntry& ms = entry(d, "TINY-2", "multistart");
  EXPECT_EQ(ms.files, 3);
  EXPECT_EQ(ms.file, lower.file);
  ASSERT_TRUE(ms.gap_percent.has_value());
  EXPECT_NEAR(*ms.gap_percent, 100.0 * (lower.energy - best) / best, 1e-9);
  EXPECT_NEAR(*entry(d, "TINY-2", "fixed-order").gap_percent, 100.0 * (tiny_fixed_.energy - best) / best, 1e-9);
}

TEST_F(Report, ASearchStoppedByALimitIsNeverLabelledOptimal) {
  // The same solved order as a bnb stopped by its time limit and as a bnb whose tree was
  // exhausted: the NLP status is optimal in both, the label says how each search ended.
  Result cut = load_result(tiny_heur_a_.file);
  cut.method = "bnb";
  cut.search = SearchOutcome::TimeLimit;
  auto tree = std::make_shared<TreeSearchReport>();
  tree->subset_bound = true;
  tree->gap = 0.25;
  tree->best_bound = 0.75 * cut.energy;
  BnbTreeRecord& bnb = tree->bnb.emplace();
  bnb.options = {{"bound", "subset"}};
  bnb.tree_nodes = 1200;
  bnb.estimate = {3.4e9, 600, 1e-6, 4e8};
  cut.report = std::move(tree);
  Result done = cut;
  done.method = "bnb-exhausted";
  done.search = SearchOutcome::Complete;
  ASSERT_EQ(cut.status, Status::Optimal);
  fs::create_directories(dir_ / "searches");
  const std::string cut_file = (dir_ / "searches" / "cut.json").string(), done_file = (dir_ / "searches" / "done.json").string();
  write_json_file(cut_file, result_to_json(cut));
  write_json_file(done_file, result_to_json(done));
  EXPECT_EQ(load_result(cut_file).search, SearchOutcome::TimeLimit) << "search_outcome survives the file";

  EXPECT_EQ(status_label(cut), "time_limit (order optimal)");
  EXPECT_EQ(status_label(done), "optimal");
  EXPECT_EQ(status_label(load_result(tiny_fixed_.file)), "optimal") << "a single solve has no search outcome";

  ReportOptions options;
  options.gnuplot.clear();
  write_report({cut_file, done_file}, (dir_ / "searches-report").string(), options);
  const std::string csv = read_text(dir_ / "searches-report" / "results.csv");
  const std::string md = read_text(dir_ / "searches-report" / "index.md");
  EXPECT_NE(csv.find("TINY-2,bnb,time_limit (order optimal),"), std::string::npos) << csv;
  EXPECT_NE(csv.find("TINY-2,bnb-exhausted,optimal,"), std::string::npos) << csv;
  EXPECT_NE(md.find("time_limit (order optimal)"), std::string::npos);
  // The cut tree's gap, with its bound and how large the whole tree is estimated to be;
  // the exhausted one has no projection.
  EXPECT_NE(md.find("25.00% against " + format_number(0.75 * cut.energy, 6) +
                    " (subset bound); tree of about 3.4e+09 nodes (1200 so far), about 12.7 years at this rate"),
            std::string::npos) << md;
  EXPECT_EQ(md.find("tree of about", md.find("tree of about") + 1), std::string::npos) << md;
  const std::string summary = results_markdown(load_results_table({cut_file}, VerifyOptions{}));
  EXPECT_NE(summary.find("| time_limit (order optimal) |"), std::string::npos) << summary;
}

// A result of TINY-2 as the result of an instance with torque limits: the same motion,
// its instance renamed and given limits (verify judges the embedded robot), its energy
// scaled by `factor` (within verify's energy tolerance).
Solved with_torque_limits(const std::string& from, const std::string& name, const Vec2& torque, double factor,
                          const std::string& file) {
  Result r = load_result(from);
  r.instance.name = name;
  r.instance.robot.limits.torque = torque;
  r.energy *= factor;
  write_json_file(file, result_to_json(r));
  return {file, r.energy};
}

TEST_F(Report, PeaksAndLimitSharesComeFromTheSamples) {
  const Result plain = load_result(tiny_fixed_.file);
  const SampledTrajectory& tr = plain.trajectory;
  ASSERT_GT(tr.size(), 2u);
  const double tau1 = peak_abs(tr.tau1), tau2 = peak_abs(tr.tau2), qd1 = peak_abs(tr.dq1), qd2 = peak_abs(tr.dq2);
  ASSERT_GT(tau1, 0.0);
  ASSERT_GT(tau2, 0.0);
  // within: joint 1 at 80% of its limit, joint 2 at 50%; violated: joint 1 at 200%
  fs::create_directories(dir_ / "limits");
  const Vec2 within{tau1 / 0.8, tau2 / 0.5}, tight{tau1 / 2.0, tau2 * 4.0};
  const Solved limited =
      with_torque_limits(tiny_fixed_.file, "TINY-2-T", within, kWithinVerify, (dir_ / "limits" / "t80.json").string());
  const Solved violated =
      with_torque_limits(tiny_fixed_.file, "TINY-2-T50", tight, 1.0, (dir_ / "limits" / "t50.json").string());
  // the expected shares, by hand from the samples: the larger over the joints
  const double share_within = std::max(tau1 / within[0], tau2 / within[1]);
  const double share_violated = std::max(tau1 / tight[0], tau2 / tight[1]);
  ASSERT_NEAR(share_within, 0.8, 1e-12);
  ASSERT_NEAR(share_violated, 2.0, 1e-12);
  const std::vector<std::string> files = {tiny_fixed_.file, limited.file, violated.file};

  const ReportData d = build_report_data(files, VerifyOptions{});
  ASSERT_EQ(d.instances.size(), 3u);
  const ReportEntry& none = entry(d, "TINY-2", "fixed-order");
  const ReportEntry& ok = entry(d, "TINY-2-T", "fixed-order");
  const ReportEntry& bad = entry(d, "TINY-2-T50", "fixed-order");
  for (const ReportEntry* e : {&none, &ok, &bad}) {
    ASSERT_TRUE(e->peak_torque.has_value()) << e->instance;
    ASSERT_TRUE(e->peak_speed.has_value()) << e->instance;
    EXPECT_DOUBLE_EQ(*e->peak_torque, std::max(tau1, tau2)) << e->instance;
    EXPECT_DOUBLE_EQ(*e->peak_speed, std::max(qd1, qd2)) << e->instance;
    EXPECT_FALSE(e->speed_share.has_value()) << e->instance << ": no speed limit";
  }
  EXPECT_FALSE(none.torque_share.has_value());
  EXPECT_FALSE(none.limits_checked);
  ASSERT_TRUE(ok.torque_share.has_value());
  EXPECT_NEAR(*ok.torque_share, share_within, 1e-12);
  EXPECT_TRUE(ok.verified) << ok.verify_note;
  EXPECT_TRUE(ok.limits_checked);
  EXPECT_TRUE(ok.limits_violated.empty());
  ASSERT_TRUE(bad.torque_share.has_value());
  EXPECT_NEAR(*bad.torque_share, share_violated, 1e-12);
  EXPECT_FALSE(bad.verified);
  EXPECT_TRUE(bad.limits_checked);
  EXPECT_EQ(bad.limits_violated, std::vector<std::string>{"torque"});

  // the best known is per instance name: TINY-2-T's lower energy (same motion, other
  // limits) is not TINY-2's best; TINY-2-T50 has no verified result, so no best
  std::map<std::string, const InstanceReport*> by_name;
  for (const auto& inst : d.instances) by_name[inst.name] = &inst;
  ASSERT_TRUE(by_name.at("TINY-2")->best_energy.has_value());
  ASSERT_TRUE(by_name.at("TINY-2-T")->best_energy.has_value());
  EXPECT_DOUBLE_EQ(*by_name.at("TINY-2")->best_energy, tiny_fixed_.energy);
  EXPECT_DOUBLE_EQ(*by_name.at("TINY-2-T")->best_energy, limited.energy);
  EXPECT_FALSE(by_name.at("TINY-2-T50")->best_energy.has_value());
  ASSERT_TRUE(none.gap_percent.has_value());
  EXPECT_NEAR(*none.gap_percent, 0.0, 1e-12);

  // results.csv: the old columns where they were, the new ones after them
  ReportOptions options;
  options.gnuplot.clear();
  const fs::path out = dir_ / "limits-report";
  write_report(files, out.string(), options);
  std::istringstream csv(read_text(out / "results.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  const auto head = split_csv(line);
  const auto old_head = split_csv(kReportCsvOldHeader);
  ASSERT_EQ(head.size(), old_head.size() + 5);
  EXPECT_TRUE(std::equal(old_head.begin(), old_head.end(), head.begin())) << line;
  EXPECT_EQ(line.substr(std::string(kReportCsvOldHeader).size()), "," + std::string(kCsvNewColumns));
  std::map<std::string, std::vector<std::string>> rows;
  while (std::getline(csv, line)) {
    const auto f = split_csv(line);
    ASSERT_EQ(f.size(), head.size()) << line;
    rows[f[0]] = f;
  }
  ASSERT_EQ(rows.size(), 3u);
  const auto& f_none = rows.at("TINY-2");
  const auto& f_ok = rows.at("TINY-2-T");
  const auto& f_bad = rows.at("TINY-2-T50");
  // old columns: energy 3, gap 4, verified 8, order 9, file 10
  EXPECT_NEAR(std::stod(f_none[3]), tiny_fixed_.energy, 1e-8 * tiny_fixed_.energy);
  EXPECT_NEAR(std::stod(f_none[4]), 0.0, 1e-9);
  EXPECT_EQ(f_none[8], "true");
  EXPECT_EQ(f_none[9], "1 2");
  EXPECT_EQ(f_none[10], tiny_fixed_.file);
  EXPECT_EQ(f_ok[8], "true");
  EXPECT_EQ(f_bad[8], "false");
  EXPECT_EQ(f_bad[10], violated.file);
  // new columns: peak_torque 11, peak_speed 12, torque_share 13, speed_share 14, limits_violated 15
  for (const auto* f : {&f_none, &f_ok, &f_bad}) {
    EXPECT_NEAR(std::stod((*f)[11]), std::max(tau1, tau2), 1e-8 * std::max(tau1, tau2));
    EXPECT_NEAR(std::stod((*f)[12]), std::max(qd1, qd2), 1e-8 * std::max(qd1, qd2));
    EXPECT_EQ((*f)[14], "") << "no speed limit: empty speed share";
  }
  EXPECT_EQ(f_none[13], "") << "no torque limit: empty torque share";
  EXPECT_EQ(f_none[15], "");
  EXPECT_NEAR(std::stod(f_ok[13]), share_within, 1e-5);
  EXPECT_EQ(f_ok[15], "none");
  EXPECT_NEAR(std::stod(f_bad[13]), share_violated, 1e-5);
  EXPECT_EQ(f_bad[15], "torque");

  // the tables: the share as a percentage, the violation said, the instance's limits shown
  const std::string share_text = format_number("%.1f%%", 100.0 * share_within);
  const std::string limits_line =
      "limits: torque " + format_number("%g", within[0]) + "/" + format_number("%g", within[1]) + " N m";
  for (const char* name : {"index.html", "index.md"}) {
    const std::string text = read_text(out / name);
    EXPECT_NE(text.find(share_text), std::string::npos) << name;
    EXPECT_NE(text.find("200.0%"), std::string::npos) << name;
    EXPECT_NE(text.find("VIOLATED: torque"), std::string::npos) << name;
    EXPECT_NE(text.find(limits_line), std::string::npos) << name;
    EXPECT_NE(text.find("torque share"), std::string::npos) << name;
  }
  // the Markdown row of TINY-2: peak cells filled, share cells empty
  const std::string md = read_text(out / "index.md");
  const auto row_at = md.find("| TINY-2 | fixed-order |");
  ASSERT_NE(row_at, std::string::npos) << md;
  std::vector<std::string> cells;
  {
    const std::string row = md.substr(row_at, md.find('\n', row_at) - row_at);
    std::string cell;
    for (std::size_t i = 1; i < row.size(); ++i) {
      if (row[i] == '|') {
        cells.push_back(cell.size() >= 2 ? cell.substr(1, cell.size() - 2) : "");
        cell.clear();
      } else {
        cell += row[i];
      }
    }
  }
  const auto md_head_at = md.find("| instance | method | status | energy | gap to best verified accurate | own bound");
  ASSERT_NE(md_head_at, std::string::npos);
  std::vector<std::string> md_head;
  {
    const std::string row = md.substr(md_head_at, md.find('\n', md_head_at) - md_head_at);
    std::string cell;
    for (std::size_t i = 1; i < row.size(); ++i) {
      if (row[i] == '|') {
        md_head.push_back(cell.substr(1, cell.size() - 2));
        cell.clear();
      } else {
        cell += row[i];
      }
    }
  }
  ASSERT_EQ(cells.size(), md_head.size());
  auto cell_of = [&](const std::string& column) {
    const auto it = std::find(md_head.begin(), md_head.end(), column);
    EXPECT_NE(it, md_head.end()) << column;
    return it == md_head.end() ? std::string("?") : cells[it - md_head.begin()];
  };
  EXPECT_EQ(cell_of("torque share"), "");
  EXPECT_EQ(cell_of("speed share"), "");
  EXPECT_EQ(cell_of("limits"), "");
  EXPECT_EQ(cell_of("peak torque [N m]"), format_number("%.3f", std::max(tau1, tau2)));
  EXPECT_EQ(cell_of("peak speed [rad/s]"), format_number("%.3f", std::max(qd1, qd2)));

  // the summary's table: the same shares, its old CSV columns in place
  const ResultsTable table = load_results_table(files, VerifyOptions{});
  ASSERT_EQ(table.rows.size(), 3u);
  EXPECT_FALSE(table.rows[0].torque_share.has_value());
  ASSERT_TRUE(table.rows[1].torque_share.has_value());
  EXPECT_NEAR(*table.rows[1].torque_share, share_within, 1e-12);
  EXPECT_DOUBLE_EQ(table.best_energy.at("TINY-2"), tiny_fixed_.energy);
  EXPECT_DOUBLE_EQ(table.best_energy.at("TINY-2-T"), limited.energy);
  std::istringstream summary(results_csv(table));
  ASSERT_TRUE(std::getline(summary, line));
  EXPECT_EQ(line, std::string(kSummaryCsvOldHeader) + "," + kCsvNewColumns);
  std::vector<std::vector<std::string>> srows;
  while (std::getline(summary, line)) srows.push_back(split_csv(line));
  ASSERT_EQ(srows.size(), 3u);
  EXPECT_EQ(srows[0][0], "TINY-2");
  EXPECT_EQ(srows[0][7], "true");
  EXPECT_EQ(srows[0][8], "1 2");
  EXPECT_EQ(srows[0][9], tiny_fixed_.file);
  EXPECT_EQ(srows[0][12], "");
  EXPECT_NEAR(std::stod(srows[1][12]), share_within, 1e-5);
  EXPECT_EQ(srows[1][14], "none");
  EXPECT_EQ(srows[2][14], "torque");
  EXPECT_NE(results_markdown(table).find("VIOLATED: torque"), std::string::npos);
}

TEST(ReportRobot, LimitsGravityAndFrictionInOneLine) {
  const std::string dir = MULTIGOAL_INSTANCES_DIR;
  EXPECT_EQ(robot_summary(load_instance(dir + "/LIN-12A.json")), "");
  EXPECT_EQ(robot_summary(load_instance(dir + "/LAT-18-T60.json")), "limits: torque 1.2325/1.5569 N m");
  EXPECT_EQ(robot_summary(load_instance(dir + "/LIN-12A-VF.json")),
            "limits: torque 40/20 N m, speed 3/3 rad/s; gravity 9.81 m/s^2; friction viscous 0.1/0.1 N m s/rad, "
            "Coulomb 0.05/0.05 N m");
  Instance in = load_instance(dir + "/LIN-12A.json");
  in.robot.limits.position_lower = {-1.5, -kNoLimit};
  in.robot.limits.position_upper = {1.5, kNoLimit};
  EXPECT_EQ(robot_summary(in), "limits: position q1 [-1.5, 1.5] rad");
}

// The suites of the limit instances load and expand as intended (bench_suite's reader).
TEST(ReportSuites, LimitsSuiteAndNightlyLimitsGroup) {
  const std::string dir = MULTIGOAL_INSTANCES_DIR;
  const BenchSuite limits = load_suite(dir + "/suites/limits.json");
  EXPECT_EQ(limits.name, "limits");
  std::set<std::string> names;
  for (const auto& i : limits.instances) names.insert(i.name);
  EXPECT_EQ(names, (std::set<std::string>{"LAT-12-T60", "LAT-18-T60", "LIN-18B-T60", "LIN-12A-VF"}));
  std::map<std::string, std::set<std::string>> runs;  // method -> instances
  for (const auto& t : limits.tasks) runs[limits.methods[t.method].name].insert(limits.instances[t.instance].name);
  for (const char* m : {"heuristic-default", "heuristic", "nearest", "shortest-path"}) EXPECT_EQ(runs[m], names) << m;
  for (const char* m : {"bnb", "bonmin"})
    EXPECT_EQ(runs[m], (std::set<std::string>{"LAT-12-T60", "LIN-12A-VF"})) << m;
  for (const auto& m : limits.methods) {
    if (m.name == "bnb" || m.name == "bonmin") {
      EXPECT_EQ(m.time_limit_s, 20.0) << m.name;
    }
    if (m.name.rfind("heuristic", 0) == 0) {
      EXPECT_EQ(m.seeds, std::vector<std::uint64_t>{1}) << m.name;
    }
  }
  EXPECT_EQ(limits.tasks.size(), 4u * 4u + 2u * 2u);

  const BenchSuite nightly = load_suite(dir + "/suites/nightly.json");
  std::map<std::string, std::set<std::string>> nightly_runs;
  for (const auto& t : nightly.tasks)
    if (nightly.instances[t.instance].group == "limits")
      nightly_runs[nightly.methods[t.method].name].insert(nightly.instances[t.instance].name);
  for (const char* m : {"heuristic", "nearest", "shortest-path"}) EXPECT_EQ(nightly_runs[m], names) << m;
  for (const char* m : {"bnb", "bonmin", "min-turn", "paper-multistart-order"}) EXPECT_EQ(nightly_runs.count(m), 0u) << m;
}

TEST_F(Report, HtmlHasOneWorkspaceFigurePerInstance) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path out = dir_ / "figures";
  const ReportSummary s = write_report(all_inputs(), out.string(), ReportOptions{});
  EXPECT_TRUE(s.figures_drawn) << s.figures_note;
  EXPECT_TRUE(s.figures_note.empty()) << s.figures_note;
  const std::string html = read_text(out / "index.html");
  EXPECT_EQ(count_of(html, "<figure class=\"workspace\""), 2);
  EXPECT_EQ(count_of(html, "<figure class=\"motion\""), 2);
  EXPECT_EQ(count_of(html, "<figure class=\"profile\""), 2);
  EXPECT_EQ(count_of(html, "<svg"), 6);  // inline: self-contained
  EXPECT_EQ(html.find("<?xml"), std::string::npos);
  EXPECT_EQ(html.find("figures not drawn"), std::string::npos);
  for (const char* name : {"workspace-LIN-18B", "workspace-TINY-2", "motion-LIN-18B", "profile-energy", "profile-time"})
    EXPECT_TRUE(fs::is_regular_file(out / "figures" / (std::string(name) + ".svg"))) << name;
  const std::string md = read_text(out / "index.md");
  EXPECT_NE(md.find("](figures/workspace-LIN-18B.svg)"), std::string::npos);
  EXPECT_NE(md.find("](figures/workspace-TINY-2.svg)"), std::string::npos);
}

TEST_F(Report, WithoutGnuplotTheReportSaysWhereFiguresWouldBe) {
  ReportOptions options;
  options.gnuplot = (dir_ / "no-such-gnuplot").string();
  const fs::path out = dir_ / "nognuplot";
  const ReportSummary s = write_report(all_inputs(), out.string(), options);
  EXPECT_FALSE(s.figures_drawn);
  const std::string note = "figures not drawn: gnuplot not available (apt-get install gnuplot-nox)";
  EXPECT_EQ(s.figures_note, note);
  const std::string html = read_text(out / "index.html");
  const std::string md = read_text(out / "index.md");
  EXPECT_NE(html.find(note), std::string::npos);
  EXPECT_NE(md.find(note), std::string::npos);
  EXPECT_EQ(count_of(html, "<figure"), 0);
  EXPECT_EQ(md.find("](figures/"), std::string::npos);
  EXPECT_TRUE(fs::is_regular_file(out / "results.csv"));

  options.gnuplot = "false";  // runs, and fails: every figure says so, the report comes out
  const ReportSummary failing = write_report(all_inputs(), (dir_ / "gnuplot-fails").string(), options);
  EXPECT_FALSE(failing.figures_drawn);
  EXPECT_EQ(failing.figures_note.rfind("figure not drawn: gnuplot failed (exit 1)", 0), 0u) << failing.figures_note;
  EXPECT_NE(read_text(dir_ / "gnuplot-fails" / "index.html").find("gnuplot failed"), std::string::npos);

  options.gnuplot.clear();  // disabled
  const ReportSummary off = write_report(all_inputs(), (dir_ / "noplots").string(), options);
  EXPECT_EQ(off.figures_note, "figures not drawn: plotting disabled (--no-plots)");
  EXPECT_NE(read_text(dir_ / "noplots" / "index.html").find("figures not drawn"), std::string::npos);
}

TEST_F(Report, MissingMethodAndFailedResultAreShown) {
  ReportOptions options;
  options.gnuplot.clear();
  const fs::path out = dir_ / "missing";
  write_report(all_inputs(), out.string(), options);
  for (const char* file : {"index.html", "index.md"}) {
    const std::string text = read_text(out / file);
    EXPECT_NE(text.find("TINY-2: no result for method"), std::string::npos) << file;
    EXPECT_NE(text.find("missing"), std::string::npos) << file;
    EXPECT_NE(text.find("iteration_limit"), std::string::npos) << file;
    EXPECT_NE(text.find("skipped: "), std::string::npos) << file;
    EXPECT_NE(text.find("broken.json"), std::string::npos) << file;
  }
  // a report of the failed result alone still comes out
  const ReportSummary s = write_report({(kFixtures / "failed-bnb.json").string()}, (dir_ / "failed-only").string(),
                                       options);
  EXPECT_EQ(s.results, 1);
  const std::string html = read_text(dir_ / "failed-only" / "index.html");
  EXPECT_NE(html.find("no result with a verified solution"), std::string::npos);
  EXPECT_NE(html.find("no figure: no result with a solution"), std::string::npos);
}

TEST_F(Report, FoldersAreReadAndBadInputRefused) {
  // a folder: every *.json directly inside (the fixtures: one result, four others)
  ReportOptions options;
  options.gnuplot.clear();
  const ReportSummary s = write_report({kFixtures.string()}, (dir_ / "folder").string(), options);
  EXPECT_EQ(s.files, 5);
  EXPECT_EQ(s.results, 1);
  EXPECT_EQ(s.skipped.size(), 4u);
  EXPECT_EQ(expand_report_inputs({(dir_ / "results").string()}).size(), 6u);

  EXPECT_THROW(write_report({}, (dir_ / "none").string(), options), InputError);
  fs::create_directories(dir_ / "empty");
  EXPECT_THROW(write_report({(dir_ / "empty").string()}, (dir_ / "none").string(), options), InputError);
  // under a regular file: cannot be created
  EXPECT_THROW(write_report({lin_ms_.file}, lin_ms_.file + "/report", options), InputError);
}

TEST_F(Report, CommandLine) {
  const fs::path out = dir_ / "cli";
  const std::string bin = MULTIGOAL_BINARY;
  auto run = [&](const std::string& args) {
    const int status = std::system((bin + " report " + args + " > /dev/null 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_EQ(run((dir_ / "results").string() + " " + (kFixtures / "broken.json").string() + " --out " + out.string() +
                " --no-plots"),
            0);
  EXPECT_TRUE(fs::is_regular_file(out / "index.html"));
  EXPECT_TRUE(fs::is_regular_file(out / "index.md"));
  EXPECT_TRUE(fs::is_regular_file(out / "results.csv"));
  EXPECT_EQ(run((dir_ / "results").string() + " --out " + lin_ms_.file + "/x --no-plots"), 2);
  fs::create_directories(dir_ / "empty-cli");
  EXPECT_EQ(run((dir_ / "empty-cli").string() + " --out " + (dir_ / "cli2").string()), 2);
  // a path that is not there is an error (a typo must not pass as a run); a file that is
  // there but is not a result is skipped with a note (above, broken.json)
  EXPECT_EQ(run((dir_ / "no-such.json").string() + " --out " + (dir_ / "cli4").string() + " --no-plots"), 2);
  EXPECT_FALSE(fs::exists(dir_ / "cli4" / "index.html"));
  EXPECT_EQ(run("--out " + (dir_ / "cli3").string()), 2);
}

TEST(ReportFigures, JointAnglesInterpolateBetweenSamples) {
  // q = t^3 on samples t = 0, 1, 2 with exact velocities: cubic Hermite reproduces it
  SampledTrajectory tr;
  tr.t = {0.0, 1.0, 2.0};
  tr.q1 = {0.0, 1.0, 8.0};
  tr.dq1 = {0.0, 3.0, 12.0};
  tr.q2 = {1.0, 1.0, 1.0};
  tr.dq2 = {0.0, 0.0, 0.0};
  EXPECT_NEAR(joint_angles_at(tr, 1.5)[0], 3.375, 1e-12);
  EXPECT_NEAR(joint_angles_at(tr, 0.25)[0], 0.015625, 1e-12);
  EXPECT_NEAR(joint_angles_at(tr, 1.5)[1], 1.0, 1e-12);
  EXPECT_EQ(joint_angles_at(tr, 5.0)[0], 8.0);
  EXPECT_EQ(joint_angles_at(tr, -1.0)[0], 0.0);
}

TEST(ReportFigures, InlineSvgPrefixesIds) {
  const std::string svg =
      "<?xml version=\"1.0\"?>\n<svg width=\"1\"><title>Gnuplot</title><defs><path id='gpPt1'/></defs>"
      "<use xlink:href='#gpPt1'/><g clip-path=\"url(#c1)\"/></svg>";
  const std::string s = inline_svg(svg, "f1-", "a <b>");
  EXPECT_EQ(s.rfind("<svg", 0), 0u);
  EXPECT_NE(s.find("id='f1-gpPt1'"), std::string::npos);
  EXPECT_NE(s.find("href='#f1-gpPt1'"), std::string::npos);
  EXPECT_NE(s.find("url(#f1-c1)"), std::string::npos);
  EXPECT_NE(s.find("<title>a &lt;b&gt;</title>"), std::string::npos);
}

}  // namespace
}  // namespace multigoal
