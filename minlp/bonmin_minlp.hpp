#pragma once
// Bonmin's view of the MINLP of docs/formulation.md, section 4: a Bonmin::TMINLP over an
// AssignmentRelaxation with no fixings, so that Bonmin solves exactly the problem the
// in-house branch-and-bound solves.
//
// Internal to the multigoal_bonmin library (it needs Bonmin's headers, which the library
// links privately); everything outside uses run_bonmin.hpp.
//
// What the adapter declares:
// - variable types: b_kj binary (bounds [0, 1]), every transcription variable continuous;
// - variable linearity: a variable is linear when no entry of the Hessian-of-the-
//   Lagrangian pattern involves it. That is read off the problem's own pattern, so it
//   is exact for b (which enters the waypoint and assignment rows linearly and the
//   objective not at all) and never claims a nonlinear variable to be linear;
// - constraint linearity: the 2N assignment rows (sum_j b_kj = 1, sum_k b_kj = 1) are
//   linear; every transcription row is declared nonlinear. That is exact for the
//   defects (products with the free phase durations) and the waypoint and goal rows
//   (forward kinematics); the one linear transcription row, sum of durations = t_final,
//   is declared nonlinear too, which is safe: outer approximation then linearises it,
//   exactly.
// - no SOS constraints and no branching priorities: plain binaries, as the MINLP is
//   stated.

#include <functional>
#include <vector>

#include <BonTMINLP.hpp>

#include "minlp/assignment_relaxation.hpp"

namespace multigoal {

class BonminMinlp : public Bonmin::TMINLP {
 public:
  // `problem` must outlive this object. `start` is the primal starting point (size
  // problem.num_variables()). `stop_requested`, if set, is asked at every evaluation;
  // once it says true, every evaluation fails, so that whatever NLP Bonmin is solving
  // ends at once. That is how the run stops Bonmin at a wall-clock deadline: Bonmin's
  // own time limit and abort flag are not checked inside its root heuristics (the
  // feasibility pump solves up to 200 NLPs without looking at either).
  BonminMinlp(const AssignmentRelaxation& problem, std::vector<double> start,
              std::function<bool()> stop_requested = {});

  // What Bonmin handed to finalize_solution.
  struct Final {
    bool called = false;
    SolverReturn status = MINLP_ERROR;
    std::vector<double> x;  // empty when Bonmin had no solution
    double objective = 0.0;
  };
  const Final& final_solution() const { return final_; }

  // --- Bonmin::TMINLP
  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    Ipopt::TNLP::IndexStyleEnum& index_style) override;
  bool get_variables_types(Ipopt::Index n, VariableType* var_types) override;
  bool get_variables_linearity(Ipopt::Index n, Ipopt::TNLP::LinearityType* var_types) override;
  bool get_constraints_linearity(Ipopt::Index m, Ipopt::TNLP::LinearityType* const_types) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                          Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Index nele_jac,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor, Ipopt::Index m,
              const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override;
  // One constraint and its gradient (the ECP and feasibility-pump parts of Bonmin ask
  // for rows one at a time; the default implementations throw).
  bool eval_gi(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index i, Ipopt::Number& gi) override;
  bool eval_grad_gi(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index i, Ipopt::Index& nele_grad_gi,
                    Ipopt::Index* jCol, Ipopt::Number* values) override;
  void finalize_solution(SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, Ipopt::Number obj_value) override;
  const BranchingInfo* branchingInfo() const override { return nullptr; }
  const SosInfo* sosConstraints() const override { return nullptr; }

 private:
  const AssignmentRelaxation& problem_;
  std::vector<double> start_;
  std::function<bool()> stop_requested_;
  bool stopped() { return stop_requested_ && stop_requested_(); }
  int n_ = 0, m_ = 0;
  // Per constraint row, its distinct Jacobian columns and, per column, the pattern
  // entries that add up to it (the pattern may repeat a (row, column) pair).
  struct RowEntries {
    std::vector<int> cols;
    std::vector<std::vector<int>> entries;
  };
  std::vector<RowEntries> rows_;
  Final final_;
};

}  // namespace multigoal
