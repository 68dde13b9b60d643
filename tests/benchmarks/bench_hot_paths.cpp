// Micro-benchmarks of the hot paths, on LAT-18 and its paper order (the timing case of
// docs/numerics.md, Speed): the robot's dynamics and the effort derivatives, the NLP's function, Jacobian
// and Hessian evaluations at the initial guess, building the NLP, one whole fixed-order solve, and the
// heuristic's candidate generation. Not part of the test suite:
//   build/tests/benchmarks/multigoal_benchmarks [--benchmark_filter=REGEX]

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "collocation/transcription.hpp"
#include "heuristic/candidate_orders.hpp"
#include "heuristic/neighbours_by_length.hpp"
#include "heuristic/order_moves.hpp"
#include "model/instance.hpp"
#include "model/instance_families.hpp"
#include "model/robot_model.hpp"
#include "model/torque_effort.hpp"
#include "solve/energy_surrogate.hpp"
#include "solve/fixed_order_solver.hpp"

namespace {

using namespace multigoal;

const Instance& lat18() {
  static const Instance instance = load_instance(MULTIGOAL_INSTANCES_DIR "/LAT-18.json");
  return instance;
}

const std::vector<int>& paper_order() { return lat18().reference_orders.at("paper-multistart"); }

const FixedOrderTranscription& lat18_nlp() {
  static const FixedOrderTranscription problem(fixed_order_setup(lat18(), paper_order(), FixedOrderOptions{}));
  return problem;
}

void BM_InverseDynamics(benchmark::State& state) {
  const RobotModel robot{RobotParams{}};
  Vec2 q{0.3, 1.1}, qd{0.5, -0.7}, qdd{1.2, 0.4};
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    benchmark::DoNotOptimize(robot.inverse_dynamics(q, qd, qdd));
  }
}
BENCHMARK(BM_InverseDynamics);

void BM_ForwardDynamics(benchmark::State& state) {
  const RobotModel robot{RobotParams{}};
  Vec2 q{0.3, 1.1}, qd{0.5, -0.7}, tau{1.2, 0.4};
  for (auto _ : state) {
    benchmark::DoNotOptimize(q);
    benchmark::DoNotOptimize(robot.forward_dynamics(q, qd, tau));
  }
}
BENCHMARK(BM_ForwardDynamics);

// tau1^2 + tau2^2 with its exact gradient and Hessian: the cost's inner loop.
void BM_TorqueEffortDerivatives(benchmark::State& state) {
  const RobotModel robot{RobotParams{}};
  JointPoint y;
  y << 0.3, 1.1, 0.5, -0.7, 1.2, 0.4;
  for (auto _ : state) {
    benchmark::DoNotOptimize(y);
    benchmark::DoNotOptimize(torque_effort(robot, y));
  }
}
BENCHMARK(BM_TorqueEffortDerivatives);

void BM_NlpObjective(benchmark::State& state) {
  const auto& nlp = lat18_nlp();
  const std::vector<double> x = nlp.initial_point();
  for (auto _ : state) benchmark::DoNotOptimize(nlp.objective(x.data()));
  state.counters["variables"] = nlp.num_variables();
}
BENCHMARK(BM_NlpObjective);

void BM_NlpGradient(benchmark::State& state) {
  const auto& nlp = lat18_nlp();
  const std::vector<double> x = nlp.initial_point();
  std::vector<double> g(nlp.num_variables());
  for (auto _ : state) {
    nlp.objective_gradient(x.data(), g.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_NlpGradient);

void BM_NlpConstraints(benchmark::State& state) {
  const auto& nlp = lat18_nlp();
  const std::vector<double> x = nlp.initial_point();
  std::vector<double> g(nlp.num_constraints());
  for (auto _ : state) {
    nlp.constraints(x.data(), g.data());
    benchmark::ClobberMemory();
  }
  state.counters["constraints"] = nlp.num_constraints();
}
BENCHMARK(BM_NlpConstraints);

void BM_NlpJacobian(benchmark::State& state) {
  const auto& nlp = lat18_nlp();
  const std::vector<double> x = nlp.initial_point();
  std::vector<double> values(nlp.jacobian_pattern().nonzeros());
  for (auto _ : state) {
    nlp.jacobian_values(x.data(), values.data());
    benchmark::ClobberMemory();
  }
  state.counters["nonzeros"] = nlp.jacobian_pattern().nonzeros();
}
BENCHMARK(BM_NlpJacobian);

void BM_NlpHessian(benchmark::State& state) {
  const auto& nlp = lat18_nlp();
  const std::vector<double> x = nlp.initial_point();
  const std::vector<double> multipliers(nlp.num_constraints(), 0.5);
  std::vector<double> values(nlp.hessian_pattern().nonzeros());
  for (auto _ : state) {
    nlp.hessian_values(x.data(), 1.0, multipliers.data(), values.data());
    benchmark::ClobberMemory();
  }
  state.counters["nonzeros"] = nlp.hessian_pattern().nonzeros();
}
BENCHMARK(BM_NlpHessian);

// Building the NLP of one fixed order: the defects, quadrature points, sparsity patterns
// and initial guess (once per mesh pass of every solve).
void BM_TranscriptionBuildLat18(benchmark::State& state) {
  const TranscriptionSetup setup = fixed_order_setup(lat18(), paper_order(), FixedOrderOptions{});
  int nonzeros = 0;
  for (auto _ : state) {
    const FixedOrderTranscription problem(setup);
    nonzeros = problem.hessian_pattern().nonzeros();
  }
  state.counters["hessian_nonzeros"] = nonzeros;
}
BENCHMARK(BM_TranscriptionBuildLat18)->Unit(benchmark::kMicrosecond);

// Transcription, spline guess, Ipopt (about 37 iterations) and sampling of the result.
void BM_FixedOrderSolveLat18(benchmark::State& state) {
  FixedOrderOptions options;
  int iterations = 0;
  for (auto _ : state) {
    const Result r = solve_fixed_order(lat18(), paper_order(), options);
    if (!has_solution(r.status)) state.SkipWithError("LAT-18 paper order did not solve");
    iterations = r.solver.iterations;
  }
  state.counters["ipopt_iterations"] = iterations;
}
BENCHMARK(BM_FixedOrderSolveLat18)->Unit(benchmark::kMillisecond)->Iterations(10);

// Steps 1-5 of the heuristic with the default 50 x 60 rounds.
void BM_CandidateGenerationLat18(benchmark::State& state) {
  const CandidateOptions options;
  std::size_t distinct = 0;
  for (auto _ : state) distinct = generate_candidate_orders(lat18(), options).size();
  state.counters["distinct_orders"] = static_cast<double>(distinct);
}
BENCHMARK(BM_CandidateGenerationLat18)->Unit(benchmark::kMillisecond);

Instance random_seed7(int points) {  // `generate random --points N --seed 7`
  FamilySpec spec;
  spec.points = points;
  spec.seed = 7;
  return generate_instance(spec);
}

std::vector<int> ascending_order(const Instance& instance) {
  std::vector<int> order;
  for (const Waypoint& w : instance.waypoints) order.push_back(w.id);
  return order;
}

// One surrogate estimate (the durations' optimisation) of the ascending order of
// `generate random --points N --seed 7`, the local search's inner cost.
void BM_SurrogateEstimateRandom(benchmark::State& state) {
  const Instance instance = random_seed7(static_cast<int>(state.range(0)));
  const std::vector<int> order = ascending_order(instance);
  const SurrogateOptions options;
  int evaluations = 0;
  for (auto _ : state) {
    const SurrogateEstimate e = estimate_energy(instance, order, options);
    if (!std::isfinite(e.energy)) state.SkipWithError("no estimate");
    evaluations = e.evaluations;
  }
  state.counters["evaluations"] = evaluations;
}
BENCHMARK(BM_SurrogateEstimateRandom)->Arg(18)->Arg(40)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);

// One step's ranking of the neighbours of the ascending order of `generate random
// --points N --seed 7` by path length, and the first 300 of them built, as a surrogate
// search's step asks for its prescreen: at 200 waypoints a step ranks about 237000 moves.
void BM_NeighboursByLengthRandom(benchmark::State& state) {
  const Instance instance = random_seed7(static_cast<int>(state.range(0)));
  const std::vector<int> order = ascending_order(instance);
  const PathLength path_length(instance);
  const std::vector<OrderMove> moves = enumerate_moves(static_cast<int>(order.size()), NeighbourhoodOptions{});
  double last = 0.0;
  for (auto _ : state) {
    NeighboursByLength ranked(order, moves, path_length);
    for (int k = 0; k < 300; ++k)
      if (auto next = ranked.next()) last = next->length;
    benchmark::DoNotOptimize(last);
  }
  state.counters["moves"] = static_cast<double>(moves.size());
}
BENCHMARK(BM_NeighboursByLengthRandom)->Arg(40)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
