#pragma once
// A smooth NLP in the form Ipopt solves,
//   min f(x)  s.t.  g_l <= g(x) <= g_u,  x_l <= x <= x_u,
// with exact sparse first and second derivatives. The transcription of the fixed-order
// problem and the MINLP relaxation implement it; nlp_solve.hpp is the only code that
// hands one to Ipopt.

#include <vector>

namespace multigoal {

struct SparsityPattern {
  std::vector<int> rows, cols;  // Hessian: lower triangle only (row >= col)
  int nonzeros() const { return static_cast<int>(rows.size()); }
};

class NlpProblem {
 public:
  virtual ~NlpProblem() = default;

  virtual int num_variables() const = 0;
  virtual int num_constraints() const = 0;
  virtual void bounds(std::vector<double>& x_lower, std::vector<double>& x_upper,
                      std::vector<double>& g_lower, std::vector<double>& g_upper) const = 0;
  virtual std::vector<double> initial_point() const = 0;

  virtual double objective(const double* x) const = 0;
  virtual void objective_gradient(const double* x, double* gradient) const = 0;
  virtual void constraints(const double* x, double* g) const = 0;
  virtual const SparsityPattern& jacobian_pattern() const = 0;
  virtual void jacobian_values(const double* x, double* values) const = 0;
  virtual const SparsityPattern& hessian_pattern() const = 0;
  // Lower triangle of objective_factor * Hess f + sum_i multipliers[i] * Hess g_i.
  virtual void hessian_values(const double* x, double objective_factor, const double* multipliers,
                              double* values) const = 0;
};

}  // namespace multigoal
