#pragma once
// A second derivation of a branch-and-bound proof from its certificate
// (tree_certificate.hpp; docs/certificates.md). Nothing of the tree search is used: the
// leaves' prefixes are checked to partition the orders, every bound is checked to be the
// least of a whole enumeration, and every energy a bound or the incumbent rests on is
// solved again, on a finer mesh and from another initial guess, before the closed leaves
// are held against the incumbent.
// A certificate that nests a restricted tree's (the restriction bound) is checked with
// it: the nested tree's leaves must cover its instance's orders too, and a leaf resting
// on them gets its bound re-derived from their orders solved again.

#include <functional>
#include <string>

#include "base/option_table.hpp"
#include "minlp/tree_certificate.hpp"

namespace multigoal {

struct CertificateCheckOptions {
  int segments = 5;             // collocation segments per phase of the re-solves' first pass
  double mesh_tolerance = 1e-6; // their mesh refinement tolerance
  int jobs = 0;                 // worker processes; 0 = cores
  double time_limit_s = 0;      // 0 = none; a check cut short does not hold
  // Re-solve and hold against the incumbent only the leaves i with i % parts == part (the
  // coverage, the evidence and the incumbent are checked whole by every part): a large
  // certificate checked as a job array, each part holding = the whole check holding.
  int part = 0;
  int parts = 1;

  void validate() const;  // throws InputError naming the option
};
const OptionTable<CertificateCheckOptions>& certificate_check_option_table();

struct CertificateCheck {
  bool holds = false;
  std::string failure;     // why not, naming the first node (or part) that fails
  int failing_node = -1;   // its index in the certificate's nodes, or -1
  // What was checked.
  int waypoints = 0;
  int nodes = 0, closed_nodes = 0, open_nodes = 0;
  long double completions = 0;  // orders the leaves stand for: the sum of (n - |prefix|)!
  long double orders = 0;       // n!
  int enumerations_used = 0;
  // The restricted tree the certificate nests (0: none), and the leaves resting on it.
  int restriction_waypoints = 0, restriction_nodes = 0;
  int restricted_nodes = 0;
  int orders_resolved = 0;      // distinct orders solved again (the incumbent's among them)
  int infeasible_orders = 0;    // of them, found infeasible again
  double largest_energy_difference = 0;  // relative, a stated energy against its re-solve
  double incumbent_energy = 0;  // re-solved
  // The least re-solved bound of the open leaves and the incumbent: what the certificate
  // proves no order is below. Complete: no open leaf, optimal within the tolerance.
  double lower_bound = 0;
  bool complete = false;         // no open leaf (of the whole certificate)
  int part = 0, parts = 1;       // which leaves were re-solved (options.part, options.parts)
  double tolerance = 0;         // relative: prune tolerance + energy tolerance
  double wall_time_s = 0;
};

// `log` gets a line now and then while orders are re-solved.
CertificateCheck check_certificate(const TreeCertificate& certificate, const CertificateCheckOptions& options,
                                   const std::function<void(const std::string&)>& log = {});

}  // namespace multigoal
