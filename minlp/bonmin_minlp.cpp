#include "minlp/bonmin_minlp.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace multigoal {

using Ipopt::Index;
using Ipopt::Number;

BonminMinlp::BonminMinlp(const AssignmentRelaxation& problem, std::vector<double> start,
                         std::function<bool()> stop_requested)
    : problem_(problem),
      start_(std::move(start)),
      stop_requested_(std::move(stop_requested)),
      n_(problem.num_variables()),
      m_(problem.num_constraints()) {
  const SparsityPattern& J = problem_.jacobian_pattern();
  std::vector<std::map<int, std::vector<int>>> by_row(m_);
  for (int e = 0; e < J.nonzeros(); ++e) by_row[J.rows[e]][J.cols[e]].push_back(e);
  rows_.resize(m_);
  for (int i = 0; i < m_; ++i)
    for (auto& [col, entries] : by_row[i]) {
      rows_[i].cols.push_back(col);
      rows_[i].entries.push_back(std::move(entries));
    }
}

bool BonminMinlp::get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                               Ipopt::TNLP::IndexStyleEnum& index_style) {
  n = n_;
  m = m_;
  nnz_jac_g = problem_.jacobian_pattern().nonzeros();
  nnz_h_lag = problem_.hessian_pattern().nonzeros();
  index_style = Ipopt::TNLP::C_STYLE;  // triplets 0-based, as SparsityPattern stores them
  return true;
}

bool BonminMinlp::get_variables_types(Index n, VariableType* var_types) {
  if (n != n_) return false;
  std::fill(var_types, var_types + n, CONTINUOUS);
  std::fill(var_types + problem_.assignment_begin(), var_types + n, BINARY);
  return true;
}

bool BonminMinlp::get_variables_linearity(Index n, Ipopt::TNLP::LinearityType* var_types) {
  if (n != n_) return false;
  std::fill(var_types, var_types + n, Ipopt::TNLP::LINEAR);
  const SparsityPattern& H = problem_.hessian_pattern();
  for (int e = 0; e < H.nonzeros(); ++e) {
    var_types[H.rows[e]] = Ipopt::TNLP::NON_LINEAR;
    var_types[H.cols[e]] = Ipopt::TNLP::NON_LINEAR;
  }
  return true;
}

bool BonminMinlp::get_constraints_linearity(Index m, Ipopt::TNLP::LinearityType* const_types) {
  if (m != m_) return false;
  // Layout of AssignmentRelaxation: the transcription's rows, then the 2N assignment rows.
  const int assignment_rows_begin = problem_.visit_row(0);
  std::fill(const_types, const_types + assignment_rows_begin, Ipopt::TNLP::NON_LINEAR);
  std::fill(const_types + assignment_rows_begin, const_types + m, Ipopt::TNLP::LINEAR);
  return true;
}

bool BonminMinlp::get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) {
  std::vector<double> xl, xu, gl, gu;
  problem_.bounds(xl, xu, gl, gu);
  if (static_cast<Index>(xl.size()) != n || static_cast<Index>(gl.size()) != m) return false;
  std::copy(xl.begin(), xl.end(), x_l);
  std::copy(xu.begin(), xu.end(), x_u);
  std::copy(gl.begin(), gl.end(), g_l);
  std::copy(gu.begin(), gu.end(), g_u);
  return true;
}

bool BonminMinlp::get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                                     bool init_lambda, Number*) {
  // Only a primal point is known; asked for duals, say so (Bonmin then uses its own).
  if (init_z || init_lambda) return false;
  if (init_x) {
    if (static_cast<Index>(start_.size()) != n) return false;
    std::copy(start_.begin(), start_.end(), x);
  }
  return true;
}

bool BonminMinlp::eval_f(Index, const Number* x, bool, Number& obj_value) {
  if (stopped()) return false;
  obj_value = problem_.objective(x);
  return std::isfinite(obj_value);
}

bool BonminMinlp::eval_grad_f(Index, const Number* x, bool, Number* grad_f) {
  if (stopped()) return false;
  problem_.objective_gradient(x, grad_f);
  return true;
}

bool BonminMinlp::eval_g(Index, const Number* x, bool, Index, Number* g) {
  if (stopped()) return false;
  problem_.constraints(x, g);
  return true;
}

bool BonminMinlp::eval_jac_g(Index, const Number* x, bool, Index, Index nele_jac, Index* iRow, Index* jCol,
                             Number* values) {
  const SparsityPattern& J = problem_.jacobian_pattern();
  if (nele_jac != J.nonzeros()) return false;
  if (values == nullptr) {
    std::copy(J.rows.begin(), J.rows.end(), iRow);
    std::copy(J.cols.begin(), J.cols.end(), jCol);
  } else {
    if (stopped()) return false;
    problem_.jacobian_values(x, values);
  }
  return true;
}

bool BonminMinlp::eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
                         Index nele_hess, Index* iRow, Index* jCol, Number* values) {
  const SparsityPattern& H = problem_.hessian_pattern();
  if (nele_hess != H.nonzeros()) return false;
  if (values == nullptr) {
    std::copy(H.rows.begin(), H.rows.end(), iRow);
    std::copy(H.cols.begin(), H.cols.end(), jCol);
  } else {
    if (stopped()) return false;
    problem_.hessian_values(x, obj_factor, lambda, values);
  }
  return true;
}

bool BonminMinlp::eval_gi(Index n, const Number* x, bool, Index i, Number& gi) {
  if (n != n_ || i < 0 || i >= m_ || stopped()) return false;
  std::vector<double> g(m_);
  problem_.constraints(x, g.data());
  gi = g[i];
  return true;
}

bool BonminMinlp::eval_grad_gi(Index n, const Number* x, bool, Index i, Index& nele_grad_gi, Index* jCol,
                               Number* values) {
  if (n != n_ || i < 0 || i >= m_) return false;
  const RowEntries& row = rows_[i];
  nele_grad_gi = static_cast<Index>(row.cols.size());
  if (jCol != nullptr) std::copy(row.cols.begin(), row.cols.end(), jCol);
  if (values != nullptr) {
    if (stopped()) return false;
    std::vector<double> all(problem_.jacobian_pattern().nonzeros());
    problem_.jacobian_values(x, all.data());
    for (std::size_t c = 0; c < row.cols.size(); ++c) {
      double v = 0.0;
      for (int e : row.entries[c]) v += all[e];
      values[c] = v;
    }
  }
  return true;
}

void BonminMinlp::finalize_solution(SolverReturn status, Index n, const Number* x, Number obj_value) {
  final_.called = true;
  final_.status = status;
  final_.objective = obj_value;
  if (x != nullptr && n == n_) final_.x.assign(x, x + n);
  else final_.x.clear();
}

}  // namespace multigoal
