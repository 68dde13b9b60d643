#include "nlp/nlp_solve.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "base/input_error.hpp"
#include "base/number_format.hpp"

namespace multigoal {

const OptionTable<NlpOptions>& nlp_option_table() {
  using namespace option_range;
  static const OptionTable<NlpOptions> table = OptionTable<NlpOptions>()
      .number("tolerance", "--nlp-tol", &NlpOptions::tolerance, above(0), "Ipopt's convergence tolerance (tol)")
      .number("acceptable_tolerance", "--nlp-acceptable-tol", &NlpOptions::acceptable_tolerance, above(0),
              "Ipopt's acceptable tolerance (acceptable_tol), >= --nlp-tol")
      .number("max_iterations", "--nlp-max-iter", &NlpOptions::max_iterations, closed(0, 1e8),
              "Ipopt iterations per solve")
      .number("time_limit_s", "--time-limit", &NlpOptions::time_limit_s, at_least(0), "Wall-clock limit [s]", "none")
      .flag("exact_hessian", "--exact-hessian,!--quasi-newton", &NlpOptions::exact_hessian,
            "Exact Hessian (default), or Ipopt's limited-memory quasi-Newton approximation")
      .number("print_level", "--ipopt-print-level", &NlpOptions::print_level, closed(0, 12),
              "Ipopt's own output on stdout (print_level)");
  return table;
}

void NlpOptions::validate() const {
  nlp_option_table().validate(*this);
  if (!(acceptable_tolerance >= tolerance))
    throw InputError("acceptable_tolerance (--nlp-acceptable-tol) must be >= tolerance, got " +
                     format_number(acceptable_tolerance));
}

nlohmann::json NlpOptions::to_json() const { return nlp_option_table().to_json(*this); }

namespace {

using Clock = std::chrono::steady_clock;
using Ipopt::Index;
using Ipopt::Number;

// Adapts an NlpProblem to Ipopt's TNLP and keeps the last iterate.
class IpoptAdapter : public Ipopt::TNLP {
 public:
  IpoptAdapter(const NlpProblem& problem, const NlpOptions& options, const NlpPoint* start, const StopToken& stop)
      : problem_(problem), options_(options), start_(start), stop_(stop), began_(Clock::now()) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_hess, IndexStyleEnum& style) override {
    n = problem_.num_variables();
    m = problem_.num_constraints();
    nnz_jac = problem_.jacobian_pattern().nonzeros();
    nnz_hess = problem_.hessian_pattern().nonzeros();
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    std::vector<double> xl, xu, gl, gu;
    problem_.bounds(xl, xu, gl, gu);
    std::copy(xl.begin(), xl.end(), x_l);
    std::copy(xu.begin(), xu.end(), x_u);
    std::copy(gl.begin(), gl.end(), g_l);
    std::copy(gu.begin(), gu.end(), g_u);
    return static_cast<Index>(xl.size()) == n && static_cast<Index>(gl.size()) == m;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override {
    if (init_x) {
      const std::vector<double> x0 = start_ ? start_->x : problem_.initial_point();
      if (static_cast<Index>(x0.size()) != n) return false;
      std::copy(x0.begin(), x0.end(), x);
    }
    if (init_z) {
      if (!start_ || static_cast<Index>(start_->z_lower.size()) != n) return false;
      std::copy(start_->z_lower.begin(), start_->z_lower.end(), z_L);
      std::copy(start_->z_upper.begin(), start_->z_upper.end(), z_U);
    }
    if (init_lambda) {
      if (!start_ || static_cast<Index>(start_->multipliers.size()) != m) return false;
      std::copy(start_->multipliers.begin(), start_->multipliers.end(), lambda);
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = problem_.objective(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    problem_.objective_gradient(x, grad);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    problem_.constraints(x, g);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index nnz, Index* rows, Index* cols,
                  Number* values) override {
    if (values == nullptr) {
      const SparsityPattern& p = problem_.jacobian_pattern();
      std::copy(p.rows.begin(), p.rows.begin() + nnz, rows);
      std::copy(p.cols.begin(), p.cols.begin() + nnz, cols);
    } else {
      problem_.jacobian_values(x, values);
    }
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool, Index nnz,
              Index* rows, Index* cols, Number* values) override {
    if (values == nullptr) {
      const SparsityPattern& p = problem_.hessian_pattern();
      std::copy(p.rows.begin(), p.rows.begin() + nnz, rows);
      std::copy(p.cols.begin(), p.cols.begin() + nnz, cols);
    } else {
      problem_.hessian_values(x, obj_factor, lambda, values);
    }
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iteration, Number, Number, Number, Number, Number,
                             Number regularization_size, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    if (iteration > 0 && regularization_size > 0.0) ++inertia_corrections_;
    if (stop_.stop_requested()) {
      stopped_by_ = Status::Interrupted;
      return false;
    }
    if (options_.time_limit_s > 0.0 &&
        std::chrono::duration<double>(Clock::now() - began_).count() > options_.time_limit_s) {
      stopped_by_ = Status::TimeLimit;
      return false;
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L, const Number* z_U,
                         Index m, const Number* g, const Number* lambda, Number obj_value,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    final_.x.assign(x, x + n);
    final_.z_lower.assign(z_L, z_L + n);
    final_.z_upper.assign(z_U, z_U + n);
    final_.multipliers.assign(lambda, lambda + m);
    objective_ = obj_value;
    std::vector<double> gl, gu, xl, xu;
    problem_.bounds(xl, xu, gl, gu);
    violation_ = 0.0;
    for (Index i = 0; i < m; ++i)
      violation_ = std::max({violation_, gl[i] - g[i], g[i] - gu[i]});
    have_final_ = true;
  }

  Status stopped_by() const { return stopped_by_; }
  bool have_final() const { return have_final_; }
  const NlpPoint& final_point() const { return final_; }
  double objective() const { return objective_; }
  double violation() const { return violation_; }
  int inertia_corrections() const { return inertia_corrections_; }

 private:
  const NlpProblem& problem_;
  const NlpOptions& options_;
  const NlpPoint* start_;
  StopToken stop_;
  Clock::time_point began_;
  Status stopped_by_ = Status::NotRun;
  bool have_final_ = false;
  NlpPoint final_;
  double objective_ = 0.0, violation_ = 0.0;
  int inertia_corrections_ = 0;
};

struct StatusName {
  Ipopt::ApplicationReturnStatus ipopt;
  const char* name;
  Status status;
};
const StatusName kStatusNames[] = {
    {Ipopt::Solve_Succeeded, "Solve_Succeeded", Status::Optimal},
    {Ipopt::Solved_To_Acceptable_Level, "Solved_To_Acceptable_Level", Status::Acceptable},
    {Ipopt::Infeasible_Problem_Detected, "Infeasible_Problem_Detected", Status::Infeasible},
    {Ipopt::Search_Direction_Becomes_Too_Small, "Search_Direction_Becomes_Too_Small", Status::NumericalFailure},
    {Ipopt::Diverging_Iterates, "Diverging_Iterates", Status::NumericalFailure},
    {Ipopt::User_Requested_Stop, "User_Requested_Stop", Status::Interrupted},
    {Ipopt::Feasible_Point_Found, "Feasible_Point_Found", Status::NumericalFailure},
    {Ipopt::Maximum_Iterations_Exceeded, "Maximum_Iterations_Exceeded", Status::IterationLimit},
    {Ipopt::Restoration_Failed, "Restoration_Failed", Status::NumericalFailure},
    {Ipopt::Error_In_Step_Computation, "Error_In_Step_Computation", Status::NumericalFailure},
    {Ipopt::Maximum_CpuTime_Exceeded, "Maximum_CpuTime_Exceeded", Status::TimeLimit},
    {Ipopt::Not_Enough_Degrees_Of_Freedom, "Not_Enough_Degrees_Of_Freedom", Status::NumericalFailure},
    {Ipopt::Invalid_Problem_Definition, "Invalid_Problem_Definition", Status::NumericalFailure},
    {Ipopt::Invalid_Option, "Invalid_Option", Status::NumericalFailure},
    {Ipopt::Invalid_Number_Detected, "Invalid_Number_Detected", Status::NumericalFailure},
    {Ipopt::Unrecoverable_Exception, "Unrecoverable_Exception", Status::NumericalFailure},
    {Ipopt::NonIpopt_Exception_Thrown, "NonIpopt_Exception_Thrown", Status::NumericalFailure},
    {Ipopt::Insufficient_Memory, "Insufficient_Memory", Status::NumericalFailure},
    {Ipopt::Internal_Error, "Internal_Error", Status::NumericalFailure},
};

}  // namespace

std::vector<IpoptOption> ipopt_options(const NlpOptions& options) {
  std::vector<IpoptOption> list = {
      {"print_level", options.print_level},
      {"sb", std::string("yes")},
      {"linear_solver", std::string("mumps")},
      {"tol", options.tolerance},
      {"acceptable_tol", options.acceptable_tolerance},
      {"max_iter", options.max_iterations},
      {"hessian_approximation", std::string(options.exact_hessian ? "exact" : "limited-memory")},
      // Monotone barrier from a small mu: the initial guesses here are nearly feasible and
      // smooth; on the paper instances and random orders this took ~15% fewer iterations
      // than the adaptive strategy (docs/numerics.md, Solver settings). A start near a
      // solution begins smaller still: from the surrogate's guess and on refined meshes,
      // 21% fewer iterations than 1e-3, the same energies; from the spline guess, 4% more.
      {"mu_strategy", std::string("monotone")},
      {"mu_init", options.warm_start || options.close_start ? 1e-6 : 1e-3},
      // MUMPS's own row/column scaling cost 13% of the instructions of a LAT-18 solve and
      // changed no iteration count on the paper instances and random orders.
      {"mumps_scaling", 0},
      // Nor its maximum-transversal permutation, which with no scaling to feed was 7% of
      // the CPU of a heuristic run and changed no iteration count and no energy beyond 4e-15.
      {"mumps_permuting_scaling", 0},
      // The approximate minimum fill ordering at every size. MUMPS's automatic choice is
      // this one up to 100 waypoints but SCOTCH at 200, whose analysis of these banded
      // matrices took 27% of the CPU of a 200-waypoint heuristic run, for no less fill: a
      // 200-waypoint solve 0.16 -> 0.12 s, a 500-waypoint one 0.46 -> 0.29 s, the same
      // energies to 1e-15 (docs/numerics.md, Solver settings).
      {"mumps_pivot_order", 2},
      // No second-order corrections and no minimum of iterative-refinement steps: over 22
      // orders of the paper's and a 40-waypoint instance, 23% fewer instructions and 12%
      // fewer iterations, the same energies to 3e-15 (docs/numerics.md, Solver settings).
      {"max_soc", 0},
      {"min_refinement_steps", 0},
  };
  if (options.warm_start) {
    list.push_back({"warm_start_init_point", std::string("yes")});
    for (const char* name : {"warm_start_bound_push", "warm_start_bound_frac", "warm_start_slack_bound_push",
                             "warm_start_slack_bound_frac", "warm_start_mult_bound_push"})
      list.push_back({name, 1e-9});
  }
  return list;
}

NlpSummary solve_nlp(const NlpProblem& problem, const NlpOptions& options, const NlpPoint* start,
                     const StopToken& stop) {
  options.validate();
  const auto began = Clock::now();
  NlpSummary summary;

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  NlpOptions asked = options;
  asked.warm_start = options.warm_start && start != nullptr;
  auto& o = *app->Options();
  for (const IpoptOption& option : ipopt_options(asked)) {
    if (const auto* text = std::get_if<std::string>(&option.value)) o.SetStringValue(option.name, *text);
    else if (const auto* number = std::get_if<double>(&option.value)) o.SetNumericValue(option.name, *number);
    else o.SetIntegerValue(option.name, std::get<int>(option.value));
  }

  // An ipopt.opt file in the working directory would silently change results.
  if (app->Initialize("") != Ipopt::Solve_Succeeded) {
    summary.status = Status::NumericalFailure;
    summary.ipopt_status = "Initialize_Failed";
    return summary;
  }
  Ipopt::SmartPtr<IpoptAdapter> adapter = new IpoptAdapter(problem, options, start, stop);
  Ipopt::ApplicationReturnStatus ret;
  try {
    ret = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(adapter)));
  } catch (...) {
    ret = Ipopt::NonIpopt_Exception_Thrown;
  }

  summary.status = Status::NumericalFailure;
  summary.ipopt_status = "Unknown_Return_Status_" + std::to_string(static_cast<int>(ret));
  for (const auto& s : kStatusNames) {
    if (s.ipopt == ret) {
      summary.status = s.status;
      summary.ipopt_status = s.name;
    }
  }
  if (ret == Ipopt::User_Requested_Stop && adapter->stopped_by() != Status::NotRun)
    summary.status = adapter->stopped_by();
  if (Ipopt::IsValid(app->Statistics())) summary.iterations = app->Statistics()->IterationCount();
  summary.inertia_corrections = adapter->inertia_corrections();
  if (adapter->have_final()) {
    summary.solution = adapter->final_point();
    summary.objective = adapter->objective();
    summary.constraint_violation = adapter->violation();
  }
  summary.wall_time_s = std::chrono::duration<double>(Clock::now() - began).count();
  return summary;
}

}  // namespace multigoal
