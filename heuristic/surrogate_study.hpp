#pragma once
// How well the energy surrogate (energy_surrogate.hpp) ranks visit orders the way the
// fixed-order NLP does: a set of orders, half the multi-start's best candidates by
// turning angle (the ones it would solve) and half distinct uniform permutations, each
// estimated by the surrogate and solved by the NLP (in worker processes), then the
// rank agreement of the two energies over the orders where both have one.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/option_table.hpp"
#include "base/status.hpp"
#include "heuristic/multistart.hpp"  // ProgressSink
#include "model/instance.hpp"
#include "solve/energy_surrogate.hpp"
#include "solve/fixed_order_solver.hpp"

namespace multigoal {

struct SurrogateStudyOptions {
  int orders = 0;                  // how many (no default): in [2, 100000] and at most N!
  std::uint64_t seed = 20261214;   // the candidates' seed and, from it, the random orders'
  int jobs = 0;                    // worker processes for the NLPs; 0 = number of cores
  SurrogateOptions surrogate;
  // Per NLP. Its min_phase_duration is the caller's to match with the surrogate's; the
  // study solves with samples = 2, since only the energy is kept.
  FixedOrderOptions nlp;

  // Throws InputError naming the option by its flag (the order count against N! included).
  void validate(const Instance& instance) const;
};
// orders is 0 only where no study is run (`multigoal surrogate --order`); a study refuses
// it. The command line shows the surrogate's --min-phase, --quadrature-points and
// --max-evaluations and the NLPs' --segments and --time-limit.
const OptionTable<SurrogateStudyOptions>& surrogate_study_option_table();

// One order's NLP as the study saw it.
struct StudyNlp {
  // The solve's status; NumericalFailure when the worker died or overran (see failure);
  // NotRun or Interrupted when it never ran.
  Status status = Status::NotRun;
  double energy = 0.0;       // finite only when the solve has a solution
  bool replied = false;      // the worker answered: iterations and wall_time_s are its
  int iterations = 0;
  double wall_time_s = 0.0;
  std::string failure;       // why the worker gave no answer, when it died or overran

  bool has_energy() const;
};

struct StudyRow {
  std::vector<int> order;    // waypoint ids
  std::string source;        // "candidate" or "random"
  int candidate_rank = 0;    // rank by turning angle among the candidates; 0 for random
  SurrogateEstimate surrogate;
  StudyNlp nlp;

  bool surrogate_has_energy() const;  // a solution status and a finite energy
};

struct SurrogateStudyResult {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::string instance;              // its name
  SurrogateStudyOptions options;     // as run (nlp.samples = 2)
  std::vector<StudyRow> rows;        // in the order drawn: candidates first
  int pairs = 0;                     // rows where both have an energy
  int nlp_failures = 0, surrogate_failures = 0;
  // Over the pairs: all (when >= 2), and per source (when that source has >= 3).
  std::optional<RankAgreement> all, candidates, random;
  int surrogate_below_nlp = 0;       // pairs where the surrogate's energy is the lower
  double median_surrogate_over_nlp = kNaN;  // NaN when fewer than 2 pairs
  double median_surrogate_time_s = kNaN;
  double median_nlp_time_s = kNaN;         // over the NLPs that replied; NaN when none did

  int candidate_orders() const;      // rows with source "candidate"
};

// Throws InputError on bad options. The NLPs' worker pool is forked before any solver
// runs in this process; a stop requested on `stop` drops the NLPs not yet started,
// which are reported as Interrupted.
SurrogateStudyResult run_surrogate_study(const Instance& instance, const SurrogateStudyOptions& options,
                                         const ProgressSink& progress = {},
                                         const StopToken& stop = StopToken::signals());

// The study's JSON file (method "surrogate-study"): options, agreement, medians and
// every row with its surrogate estimate and NLP outcome.
nlohmann::json surrogate_study_to_json(const SurrogateStudyResult& result);

// Parts of that file; the single-order estimate (`multigoal surrogate --order`) writes
// the first too.
nlohmann::json surrogate_estimate_to_json(const SurrogateEstimate& estimate);
nlohmann::json rank_agreement_to_json(const RankAgreement& agreement);

}  // namespace multigoal
