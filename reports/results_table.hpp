#pragma once
// The results table of a set of result files, shared by `multigoal summary` and the report
// so that both give every result the same gap: each file read and replayed (verify), the
// best known energy of each instance, and each result's gap to it, by one rule (kGapRule).
// The summary prints the table as it is (Markdown for people, CSV for programs); the report
// groups its rows per (instance, method label) (report_data.cpp).

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "solve/result.hpp"
#include "solve/verify.hpp"

namespace multigoal {

// The one rule, in words, for the tables that show it.
inline constexpr const char* kGapRule =
    "The best known energy E_best of an instance is the lowest energy among its accurate results "
    "(status optimal or acceptable) that pass verify; gap = (E - E_best) / E_best, for every result that "
    "passes verify (an inaccurate one too). A failed or unverified result has no gap.";

// One file that is a result.
struct ResultRow {
  std::string file;
  Result result;
  bool solved = false;      // status carries a solution (has_solution) and the energy is a number
  bool verified = false;    // solved and the replay passed
  std::string verify_note;  // why it is not verified; empty when verified
  std::optional<double> gap_percent;  // (E - E_best) / E_best * 100 by kGapRule; verified rows only

  // Solved rows with samples only (none otherwise): the largest |tau_j| [N m] and |qd_j|
  // [rad/s] over both joints and every sample of the trajectory.
  std::optional<double> peak_torque, peak_speed;
  // The peak as a share of its limit, the largest over the joints that have one
  // (max_j peak_j / limit_j, over the samples; above 1 when exceeded); none when the
  // instance has no limit of that kind or the row has no peaks.
  std::optional<double> torque_share, speed_share;
  // The instance has limits and verify checked them (it ran on a solved result).
  bool limits_checked = false;
  // The kinds of limit verify found violated ("torque", "speed", "position"), in that
  // order; empty when every checked limit holds or none was checked.
  std::vector<std::string> limits_violated;
};

// A row's limits as the tables show them: "" when the instance has none or they were not
// checked, "within" when every limit holds, else "VIOLATED: torque, speed".
std::string limits_text(const ResultRow& row);
// The same for the CSV column limits_violated: "" when none was checked, "none" when every
// limit holds, else the kinds violated separated by spaces ("torque speed").
std::string limits_violated_csv(const ResultRow& row);
// The largest |value| over the samples of both joints, and that over the joints as a
// share of the limit (max_j peak_j / limit_j over the joints with a finite limit; none
// when no joint has one). Shared by the tables and their tests.
double peak_of(const std::vector<double>& joint1, const std::vector<double>& joint2);
std::optional<double> share_of_limit(const std::vector<double>& joint1, const std::vector<double>& joint2,
                                     const Vec2& limit);

struct ResultsTable {
  std::vector<ResultRow> rows;                // the files that are results, in input order
  std::vector<std::string> skipped;           // "file: why", one per file that is not a result
  std::map<std::string, double> best_energy;  // instance name -> E_best, for the instances that have one
  // Said once per name that several different instances share (docs/formats.md, Result:
  // instance_fingerprint); their rows are named NAME@FINGERPRINT and compared apart.
  std::vector<std::string> notes;
};

// Reads and verifies each file. A file that cannot be read is skipped with its reason, so
// that one bad file does not hide the others. Results whose instances share a name but not
// a fingerprint are renamed NAME@<first 8 hex digits> and noted, so that no gap is ever
// taken between two different problems.
ResultsTable load_results_table(const std::vector<std::string>& files, const VerifyOptions& verify);

// One line per result (the skipped files and kGapRule below the table).
std::string results_markdown(const ResultsTable& table);
// instance,method,status,energy,gap_percent,wall_time_s,nlp_solves,verified,order,file,
// then (appended, so the columns before keep their positions) peak_torque,peak_speed,
// torque_share,speed_share,limits_violated: shares as fractions (0.987), empty without
// that limit; limits_violated empty when no limit was checked, "none" when all hold, else
// the kinds violated separated by spaces ("torque speed").
std::string results_csv(const ResultsTable& table);

}  // namespace multigoal
