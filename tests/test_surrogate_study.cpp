// The surrogate rank study (heuristic/surrogate_study.hpp). Independent references: each
// row's energies against estimate_energy and solve_fixed_order run here, in this
// process, on the row's order; the candidate rows against generate_candidate_orders;
// and the agreement statistics recomputed in this file from the rows, by the textbook
// definitions (Spearman as the Pearson correlation of average ranks, Kendall's tau-b
// from concordant and discordant pairs), not by rank_agreement.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "heuristic/candidate_orders.hpp"
#include "heuristic/surrogate_study.hpp"
#include "model/instance.hpp"
#include "nlp/nlp_solve.hpp"
#include "solve/energy_surrogate.hpp"
#include "solve/fixed_order_solver.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

using test_support::random_instance;

// Five waypoints (120 orders); each fixed-order NLP takes a few hundredths of a second.
Instance small_instance() { return random_instance(21, 5); }

SurrogateStudyOptions small_study(int orders) {
  SurrogateStudyOptions o;
  o.orders = orders;
  o.seed = 5;
  o.jobs = 1;
  return o;
}

// Ranks 1..n, tied values sharing the mean of their ranks.
std::vector<double> average_ranks(const std::vector<double>& v) {
  std::vector<double> ranks(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    double below = 0, equal = 0;
    for (double w : v) {
      below += w < v[i];
      equal += w == v[i];
    }
    ranks[i] = below + (equal + 1) / 2;
  }
  return ranks;
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i] / n, my += y[i] / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxy / std::sqrt(sxx * syy);
}

struct HandAgreement {
  double spearman, kendall_tau, pairs_ordered_correctly;
  bool best_in_top_1;
};

HandAgreement by_hand(const std::vector<double>& predicted, const std::vector<double>& actual) {
  const std::size_t n = predicted.size();
  double concordant = 0, discordant = 0, tied_predicted = 0, tied_actual = 0, pairs = 0, correct = 0, all = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double p = predicted[i] - predicted[j], a = actual[i] - actual[j];
      ++all;
      tied_predicted += p == 0;
      tied_actual += a == 0;
      concordant += p * a > 0;
      discordant += p * a < 0;
      if (a == 0) continue;
      ++pairs;
      correct += p == 0 ? 0.5 : p * a > 0 ? 1.0 : 0.0;
    }
  const std::size_t best = std::min_element(actual.begin(), actual.end()) - actual.begin();
  const bool lowest = std::none_of(predicted.begin(), predicted.end(), [&](double p) { return p < predicted[best]; });
  return {pearson(average_ranks(predicted), average_ranks(actual)),
          (concordant - discordant) / std::sqrt((all - tied_predicted) * (all - tied_actual)), correct / pairs, lowest};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

void expect_agreement(const RankAgreement& a, const std::vector<double>& predicted, const std::vector<double>& actual) {
  const HandAgreement h = by_hand(predicted, actual);
  EXPECT_EQ(a.items, static_cast<int>(predicted.size()));
  EXPECT_NEAR(a.spearman, h.spearman, 1e-12);
  EXPECT_NEAR(a.kendall_tau, h.kendall_tau, 1e-12);
  EXPECT_NEAR(a.pairs_ordered_correctly, h.pairs_ordered_correctly, 1e-12);
  ASSERT_FALSE(a.best_in_top_k.empty());
  EXPECT_EQ(a.top_k_sizes[0], 1);
  EXPECT_EQ(a.best_in_top_k[0], h.best_in_top_1);
}

TEST(SurrogateStudy, RowsAndAgreementMatchIndependentComputations) {
  const Instance in = small_instance();
  const SurrogateStudyOptions options = small_study(8);
  std::vector<std::string> progress;
  const SurrogateStudyResult r = run_surrogate_study(in, options, [&](const std::string& line) { progress.push_back(line); });
  ASSERT_EQ(r.rows.size(), 8u);
  EXPECT_EQ(progress.size(), 1u + 8u);  // the surrogate line, then one per NLP

  // Up to half the rows are the candidates, best turning angle first; the rest are
  // other orders; none twice.
  CandidateOptions candidate_options;
  candidate_options.seed = options.seed;
  const std::vector<CandidateOrder> candidates = generate_candidate_orders(in, candidate_options);
  const int from_candidates = std::min<int>(4, static_cast<int>(candidates.size()));
  EXPECT_EQ(r.candidate_orders(), from_candidates);
  std::set<std::vector<int>> seen;
  for (int i = 0; i < 8; ++i) {
    const StudyRow& row = r.rows[i];
    EXPECT_NO_THROW(check_visit_order(in, row.order));
    EXPECT_TRUE(seen.insert(row.order).second) << "order twice: " << format_order(row.order);
    if (i < from_candidates) {
      EXPECT_EQ(row.source, "candidate");
      EXPECT_EQ(row.candidate_rank, i + 1);
      EXPECT_EQ(row.order, candidates[i].order);
    } else {
      EXPECT_EQ(row.source, "random");
      EXPECT_EQ(row.candidate_rank, 0);
    }
  }

  // Each row's energies are those of the order estimated and solved on its own.
  FixedOrderOptions nlp = options.nlp;
  nlp.samples = 2;
  std::vector<double> predicted, actual, ratios;
  std::vector<double> candidate_predicted, candidate_actual, random_predicted, random_actual;
  int below = 0;
  for (const StudyRow& row : r.rows) {
    const SurrogateEstimate e = estimate_energy(in, row.order, options.surrogate);
    EXPECT_EQ(row.surrogate.status, e.status);
    EXPECT_DOUBLE_EQ(row.surrogate.energy, e.energy);
    const Result direct = solve_fixed_order(in, row.order, nlp);
    ASSERT_TRUE(has_solution(direct.status)) << format_order(row.order);
    EXPECT_EQ(row.nlp.status, direct.status);
    ASSERT_TRUE(row.nlp.has_energy());
    EXPECT_NEAR(row.nlp.energy, direct.energy, 1e-9 * direct.energy);
    EXPECT_TRUE(row.nlp.replied);
    EXPECT_GT(row.nlp.iterations, 0);
    predicted.push_back(row.surrogate.energy);
    actual.push_back(row.nlp.energy);
    (row.source == "candidate" ? candidate_predicted : random_predicted).push_back(row.surrogate.energy);
    (row.source == "candidate" ? candidate_actual : random_actual).push_back(row.nlp.energy);
    ratios.push_back(row.surrogate.energy / row.nlp.energy);
    below += row.surrogate.energy < row.nlp.energy;
  }

  EXPECT_EQ(r.pairs, 8);
  EXPECT_EQ(r.nlp_failures, 0);
  EXPECT_EQ(r.surrogate_failures, 0);
  EXPECT_EQ(r.surrogate_below_nlp, below);
  EXPECT_DOUBLE_EQ(r.median_surrogate_over_nlp, median(ratios));
  ASSERT_TRUE(r.all.has_value());
  expect_agreement(*r.all, predicted, actual);
  EXPECT_EQ(r.candidates.has_value(), from_candidates >= 3);
  if (r.candidates) expect_agreement(*r.candidates, candidate_predicted, candidate_actual);
  EXPECT_EQ(r.random.has_value(), 8 - from_candidates >= 3);
  if (r.random) expect_agreement(*r.random, random_predicted, random_actual);
  std::printf("[ measured ] %s, 8 orders (%d candidates): Spearman %.3f, Kendall tau %.3f, surrogate / NLP median %.3f\n",
              in.name.c_str(), from_candidates, r.all->spearman, r.all->kendall_tau, r.median_surrogate_over_nlp);

  // The file holds the same numbers.
  const nlohmann::json j = surrogate_study_to_json(r);
  EXPECT_EQ(j.at("method"), "surrogate-study");
  EXPECT_EQ(j.at("instance"), in.name);
  EXPECT_EQ(j.at("seed").get<std::uint64_t>(), options.seed);
  EXPECT_EQ(j.at("nlp_options").at("samples").get<int>(), 2);
  EXPECT_EQ(j.at("surrogate_below_nlp").get<int>(), below);
  EXPECT_DOUBLE_EQ(j.at("agreement").at("all").at("spearman").get<double>(), r.all->spearman);
  ASSERT_EQ(j.at("pairs").size(), 8u);
  for (int i = 0; i < 8; ++i) {
    const nlohmann::json& p = j["pairs"][i];
    EXPECT_EQ(p.at("order").get<std::vector<int>>(), r.rows[i].order);
    EXPECT_EQ(p.at("nlp").at("energy").get<double>(), r.rows[i].nlp.energy);
    EXPECT_EQ(p.at("surrogate").at("energy").get<double>(), r.rows[i].surrogate.energy);
  }
}

TEST(SurrogateStudy, SameSeedSameRowsForAnyNumberOfJobs) {
  const Instance in = small_instance();
  SurrogateStudyOptions options = small_study(6);
  const SurrogateStudyResult one = run_surrogate_study(in, options);
  options.jobs = 2;
  const SurrogateStudyResult two = run_surrogate_study(in, options);
  ASSERT_EQ(one.rows.size(), two.rows.size());
  for (std::size_t i = 0; i < one.rows.size(); ++i) {
    EXPECT_EQ(one.rows[i].order, two.rows[i].order);
    EXPECT_EQ(one.rows[i].nlp.energy, two.rows[i].nlp.energy);
  }
  ASSERT_TRUE(one.all && two.all);
  EXPECT_EQ(one.all->spearman, two.all->spearman);
}

TEST(SurrogateStudy, AnInterruptLeavesNoNlpEnergyAndNoAgreement) {
  const Instance in = small_instance();
  StopToken stop;
  stop.request_stop();
  const SurrogateStudyResult r = run_surrogate_study(in, small_study(4), {}, stop);
  ASSERT_EQ(r.rows.size(), 4u);
  for (const StudyRow& row : r.rows) {
    EXPECT_EQ(row.nlp.status, Status::Interrupted);
    EXPECT_FALSE(row.nlp.has_energy());
    EXPECT_TRUE(row.surrogate_has_energy());
  }
  EXPECT_EQ(r.pairs, 0);
  EXPECT_EQ(r.nlp_failures, 4);
  EXPECT_FALSE(r.all.has_value());
  const nlohmann::json j = surrogate_study_to_json(r);
  EXPECT_TRUE(j.at("median_surrogate_over_nlp").is_null());
  EXPECT_TRUE(j.at("agreement").empty());
}

TEST(SurrogateStudy, BadOptionsAreInputErrorsNamingTheOption) {
  const Instance in = random_instance(21, 4);  // 24 orders
  auto message = [&](const SurrogateStudyOptions& o) -> std::string {
    try {
      o.validate(in);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  SurrogateStudyOptions o = small_study(1);
  EXPECT_NE(message(o).find("--study"), std::string::npos);
  o.orders = 25;
  EXPECT_NE(message(o).find("only 24 orders"), std::string::npos);
  o.orders = 24;
  EXPECT_EQ(message(o), "");
  o.jobs = -1;
  EXPECT_NE(message(o).find("--jobs"), std::string::npos);
  o = small_study(4);
  o.surrogate.quadrature_points = 0;
  EXPECT_NE(message(o).find("quadrature"), std::string::npos);
  EXPECT_THROW(run_surrogate_study(in, o), InputError);
}

}  // namespace
}  // namespace multigoal
