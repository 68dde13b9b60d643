// `multigoal surrogate`: the cheap energy estimate of one order, or a study of how well
// its ranking of orders agrees with the fixed-order NLP's energies.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <set>
#include <thread>

#include "candidate_orders.hpp"
#include "commands.hpp"
#include "energy_surrogate.hpp"
#include "fixed_order_solver.hpp"
#include "nlp_solve.hpp"
#include "result.hpp"
#include "worker_pool.hpp"

namespace multigoal::cli {

namespace {

struct SurrogateArgs {
  std::string instance_path, order, out;
  int study = 0;
  std::uint64_t seed = 20261214;
  int jobs = 0;
  SurrogateOptions options;
  FixedOrderOptions nlp;
  bool quiet = false;
};

// Time a worker may overrun its NLP time limit before it is killed.
constexpr double kGrace_s = 2.0;

nlohmann::json estimate_to_json(const SurrogateEstimate& e) {
  return {{"status", to_string(e.status)},
          {"energy", std::isfinite(e.energy) ? nlohmann::json(e.energy) : nlohmann::json(nullptr)},
          {"passage_times", e.passage_times},
          {"durations", e.durations},
          {"uniform_energy", std::isfinite(e.uniform_energy) ? nlohmann::json(e.uniform_energy) : nlohmann::json(nullptr)},
          {"evaluations", e.evaluations},
          {"wall_time_s", e.wall_time_s},
          {"nlopt_result", e.nlopt_result}};
}

int run_one(const SurrogateArgs& args, const Instance& instance) {
  const std::vector<int> order = parse_order(instance, args.order);
  const SurrogateEstimate e = estimate_energy(instance, order, args.options);
  if (!args.out.empty()) {
    nlohmann::json j = estimate_to_json(e);
    j["instance"] = instance.name;
    j["method"] = "surrogate";
    j["order"] = order;
    j["options"] = args.options.to_json();
    write_json_file(args.out, j);
  }
  if (!args.quiet) {
    std::printf("instance:      %s (%zu waypoints, t_final %.3g s)\n", instance.name.c_str(),
                instance.waypoints.size(), instance.t_final);
    std::printf("order:         %s\n", format_order(order).c_str());
    std::printf("status:        %s (nlopt: %s)\n", to_string(e.status), e.nlopt_result.c_str());
    std::printf("energy:        %.6f N^2 m^2 s (uniform durations: %.6f)\n", e.energy, e.uniform_energy);
    std::printf("passage times:");
    for (double t : e.passage_times) std::printf(" %.4f", t);
    std::printf("\nevaluations:   %d\n", e.evaluations);
    std::printf("wall time:     %.6f s\n", e.wall_time_s);
  }
  if (!has_solution(e.status)) std::cerr << "multigoal surrogate: " << to_string(e.status) << '\n';
  return exit_code(e.status);
}

// A uniform random permutation (Fisher-Yates) of the instance's ids.
std::vector<int> random_order(const Instance& instance, SplitMix64& rng) {
  std::vector<int> order;
  for (const Waypoint& w : instance.waypoints) order.push_back(w.id);
  for (std::size_t i = order.size(); i-- > 1;) {
    const std::size_t j = std::min(static_cast<std::size_t>(rng.uniform() * (i + 1)), i);
    std::swap(order[i], order[j]);
  }
  return order;
}

struct StudyOrder {
  std::vector<int> order;
  std::string source;  // "candidate" (with its rank by turning angle) or "random"
  int rank = 0;
};

// Half of the orders are the multi-start's best candidates by turning angle (the ones
// it would solve), the rest distinct uniform permutations.
std::vector<StudyOrder> draw_study_orders(const Instance& instance, int count, std::uint64_t seed) {
  double permutations = 1.0;
  for (std::size_t k = 2; k <= instance.waypoints.size(); ++k) permutations *= static_cast<double>(k);
  if (count > permutations)
    throw InputError("--study: " + std::to_string(count) + " orders asked, but the instance has only " +
                     std::to_string(static_cast<long long>(permutations)) + " orders");
  CandidateOptions candidate_options;
  candidate_options.seed = seed;
  const std::vector<CandidateOrder> candidates = generate_candidate_orders(instance, candidate_options);
  std::vector<StudyOrder> orders;
  std::set<std::vector<int>> seen;
  const int from_candidates = std::min<int>((count + 1) / 2, static_cast<int>(candidates.size()));
  for (int i = 0; i < from_candidates; ++i) {
    orders.push_back({candidates[i].order, "candidate", i + 1});
    seen.insert(candidates[i].order);
  }
  SplitMix64 rng(seed ^ 0x5eed0f5a77a11ULL);
  while (static_cast<int>(orders.size()) < count) {
    std::vector<int> order = random_order(instance, rng);
    if (seen.insert(order).second) orders.push_back({std::move(order), "random", 0});
  }
  return orders;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

nlohmann::json agreement_to_json(const RankAgreement& a) {
  nlohmann::json top = nlohmann::json::object();
  for (std::size_t i = 0; i < a.top_k_sizes.size(); ++i)
    top[std::to_string(a.top_k_sizes[i])] = static_cast<bool>(a.best_in_top_k[i]);
  return {{"items", a.items},
          {"spearman", a.spearman},
          {"kendall_tau", a.kendall_tau},
          {"pairs_ordered_correctly", a.pairs_ordered_correctly},
          {"nlp_best_in_surrogate_top_k", top}};
}

void print_agreement(const char* label, const RankAgreement& a) {
  std::printf("%-11s %3d orders: Spearman %6.3f, Kendall tau %6.3f, pairs ordered correctly %5.1f%%, NLP-best in surrogate top",
              label, a.items, a.spearman, a.kendall_tau, 100.0 * a.pairs_ordered_correctly);
  for (std::size_t i = 0; i < a.top_k_sizes.size(); ++i)
    std::printf("%s%d %s", i ? ", " : " ", a.top_k_sizes[i], a.best_in_top_k[i] ? "yes" : "no");
  std::printf("\n");
}

int run_study(const SurrogateArgs& args, const Instance& instance) {
  const std::vector<StudyOrder> orders = draw_study_orders(instance, args.study, args.seed);
  const int n = static_cast<int>(orders.size());
  auto say = [&](const std::string& line) {
    if (!args.quiet) std::cerr << "[surrogate] " << line << std::endl;
  };

  // The pool is forked before any solver runs in this process.
  FixedOrderOptions nlp_options = args.nlp;
  nlp_options.samples = 2;  // only the energy travels back
  auto handler = [&instance, nlp_options](const nlohmann::json& task) -> nlohmann::json {
    const Result r = solve_fixed_order(instance, task.at("order").get<std::vector<int>>(), nlp_options);
    return {{"status", to_string(r.status)},
            {"energy", has_solution(r.status) ? nlohmann::json(r.energy) : nlohmann::json(nullptr)},
            {"iterations", r.solver.value("iterations", 0)},
            {"wall_time_s", r.wall_time_s}};
  };
  const int jobs = args.jobs > 0 ? args.jobs : std::max(1u, std::thread::hardware_concurrency());
  const double budget = args.nlp.nlp.time_limit_s > 0 ? args.nlp.nlp.time_limit_s + kGrace_s : 0.0;
  WorkerPool pool(std::min(jobs, n), handler);
  std::vector<int> tickets;
  for (const StudyOrder& o : orders) tickets.push_back(pool.submit({{"order", o.order}}, budget));

  // The surrogate runs here while the workers solve.
  std::vector<SurrogateEstimate> estimates;
  for (const StudyOrder& o : orders) estimates.push_back(estimate_energy(instance, o.order, args.options));
  say("surrogate done for " + std::to_string(n) + " orders");

  std::vector<nlohmann::json> nlp(n);
  int done = 0;
  while (done < n) {
    if (interrupt_requested().load()) pool.cancel_queued();
    std::optional<WorkerPool::Outcome> o = pool.wait_any(0.5);
    if (!o) {
      if (pool.running() == 0 && pool.queued() == 0) break;
      continue;
    }
    const int index = static_cast<int>(std::find(tickets.begin(), tickets.end(), o->ticket) - tickets.begin());
    ++done;
    nlp[index] = o->ok ? o->reply
                       : nlohmann::json{{"status", to_string(Status::NumericalFailure)}, {"energy", nullptr},
                                        {"failure", o->failure}};
    char line[160];
    std::snprintf(line, sizeof line, "NLP %d/%d done (%.2f s)", done, n, o->wall_time_s);
    say(line);
  }

  // Pairs with both energies, overall and per source.
  nlohmann::json pairs = nlohmann::json::array();
  std::vector<double> surrogate_all, nlp_all, surrogate_candidate, nlp_candidate, surrogate_random, nlp_random;
  std::vector<double> surrogate_times, nlp_times, ratios;
  int nlp_failures = 0, surrogate_failures = 0, below_nlp = 0;
  for (int i = 0; i < n; ++i) {
    const SurrogateEstimate& e = estimates[i];
    surrogate_times.push_back(e.wall_time_s);
    if (nlp[i].is_null()) nlp[i] = {{"status", to_string(interrupt_requested().load() ? Status::Interrupted : Status::NotRun)},
                                    {"energy", nullptr}};
    if (nlp[i].contains("wall_time_s")) nlp_times.push_back(nlp[i]["wall_time_s"].get<double>());
    pairs.push_back({{"order", orders[i].order},
                     {"source", orders[i].source},
                     {"candidate_rank", orders[i].rank},
                     {"surrogate", estimate_to_json(e)},
                     {"nlp", nlp[i]}});
    const bool nlp_ok = nlp[i]["energy"].is_number(), surrogate_ok = has_solution(e.status) && std::isfinite(e.energy);
    nlp_failures += !nlp_ok;
    surrogate_failures += !surrogate_ok;
    if (!nlp_ok || !surrogate_ok) continue;
    const double actual = nlp[i]["energy"].get<double>();
    surrogate_all.push_back(e.energy);
    nlp_all.push_back(actual);
    ratios.push_back(e.energy / actual);
    below_nlp += e.energy < actual;
    auto& s = orders[i].source == "candidate" ? surrogate_candidate : surrogate_random;
    auto& a = orders[i].source == "candidate" ? nlp_candidate : nlp_random;
    s.push_back(e.energy);
    a.push_back(actual);
  }

  nlohmann::json agreement = nlohmann::json::object();
  const bool enough = surrogate_all.size() >= 2;
  if (enough) agreement["all"] = agreement_to_json(rank_agreement(surrogate_all, nlp_all));
  if (surrogate_candidate.size() >= 3) agreement["candidates"] = agreement_to_json(rank_agreement(surrogate_candidate, nlp_candidate));
  if (surrogate_random.size() >= 3) agreement["random"] = agreement_to_json(rank_agreement(surrogate_random, nlp_random));

  if (!args.out.empty()) {
    write_json_file(args.out, {{"instance", instance.name},
                               {"method", "surrogate-study"},
                               {"seed", args.seed},
                               {"surrogate_options", args.options.to_json()},
                               {"nlp_options", nlp_options.to_json()},
                               {"agreement", agreement},
                               {"surrogate_below_nlp", below_nlp},
                               {"median_surrogate_over_nlp", enough ? nlohmann::json(median(ratios)) : nlohmann::json(nullptr)},
                               {"median_surrogate_time_s", median(surrogate_times)},
                               {"median_nlp_time_s", nlp_times.empty() ? nlohmann::json(nullptr) : nlohmann::json(median(nlp_times))},
                               {"pairs", pairs}});
  }
  if (!args.quiet) {
    const int candidates = static_cast<int>(std::count_if(orders.begin(), orders.end(), [](const StudyOrder& o) { return o.source == "candidate"; }));
    std::printf("instance:    %s (%zu waypoints), %d orders (%d multi-start candidates, %d random), seed %llu\n",
                instance.name.c_str(), instance.waypoints.size(), n, candidates, n - candidates,
                static_cast<unsigned long long>(args.seed));
    std::printf("pairs:       %zu with both energies (NLP failures %d, surrogate failures %d)\n", surrogate_all.size(),
                nlp_failures, surrogate_failures);
    if (enough) {
      print_agreement("all", rank_agreement(surrogate_all, nlp_all));
      if (surrogate_candidate.size() >= 3) print_agreement("candidates", rank_agreement(surrogate_candidate, nlp_candidate));
      if (surrogate_random.size() >= 3) print_agreement("random", rank_agreement(surrogate_random, nlp_random));
      std::printf("surrogate / NLP energy: median %.3f; surrogate below NLP in %d of %zu\n", median(ratios), below_nlp,
                  ratios.size());
    }
    std::printf("time:        surrogate median %.3f ms per order, NLP median %.3f s\n", 1e3 * median(surrogate_times),
                median(nlp_times));
  }
  if (!enough) std::cerr << "multigoal surrogate: fewer than two orders have both energies\n";
  return enough ? kExitSolved : kExitNoSolution;
}

}  // namespace

Action register_surrogate(CLI::App& root) {
  auto args = std::make_shared<SurrogateArgs>();
  auto& o = args->options;
  CLI::App* cmd = root.add_subcommand(
      "surrogate", "Cheap energy estimate of a visit order (spline through the IK points, durations by NLopt), "
                   "or a study of its ranking against the NLP");
  cmd->add_option("instance", args->instance_path, "Instance JSON file")->required();
  CLI::Option* order = cmd->add_option("--order", args->order, "Visit order: waypoint ids (12,11,10,...) or reference:NAME");
  CLI::Option* study = cmd->add_option("--study", args->study,
                                       "Rank study: N orders (half the multi-start's best candidates, half random), "
                                       "each by the surrogate and by the NLP");
  order->excludes(study);
  cmd->add_option("--seed", args->seed, "Seed of the study's orders")->capture_default_str();
  cmd->add_option("--jobs", args->jobs, "Worker processes for the study's NLPs (0: number of cores)")->capture_default_str();
  cmd->add_option("--min-phase", o.min_phase_duration, "Shortest time between two visits [s] (surrogate and NLP)")
      ->capture_default_str();
  cmd->add_option("--quadrature-points", o.quadrature_points, "Gauss-Legendre points per phase")->capture_default_str();
  cmd->add_option("--max-evaluations", o.max_evaluations, "Energy evaluations NLopt may spend per order")
      ->capture_default_str();
  cmd->add_option("--segments", args->nlp.segments, "Collocation segments per phase of the study's NLPs")
      ->capture_default_str();
  cmd->add_option("--time-limit", args->nlp.nlp.time_limit_s, "Wall-clock limit per study NLP [s] (0: none)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Write the estimate, or the study's pairs, as JSON here");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr and no summary on stdout");

  return [args]() {
    const Instance instance = load_instance(args->instance_path);
    if (args->order.empty() == (args->study == 0)) throw InputError("surrogate: give exactly one of --order and --study N");
    if (args->study != 0 && (args->study < 2 || args->study > 100000))
      throw InputError("--study must be in [2, 100000], got " + std::to_string(args->study));
    if (args->jobs < 0 || args->jobs > 256) throw InputError("--jobs must be in [0, 256] (0 = cores), got " + std::to_string(args->jobs));
    args->options.validate(instance);
    args->nlp.min_phase_duration = args->options.min_phase_duration;
    args->nlp.validate(instance);
    if (!args->out.empty()) check_writable(args->out);
    return args->study ? run_study(*args, instance) : run_one(*args, instance);
  };
}

}  // namespace multigoal::cli
