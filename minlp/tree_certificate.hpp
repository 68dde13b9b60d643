#pragma once
// What a branch-and-bound proof rests on, written so that another program can re-derive
// it (docs/certificates.md): the tree's final leaves, each with the prefix it stands for
// and the fixed-order energies its bound is the least of, and the incumbent.
//
// The leaves' prefixes partition the orders (no prefix extends another, and below every
// inner prefix each waypoint not in it continues the tree). A leaf is closed when its
// bound reaches the incumbent's pruning level, otherwise open; the search proved that no
// order is below the least of the open bounds and the incumbent.
//
// A bound is the least energy of the orders of an enumeration: every order of `subset`
// after `prefix`, each solved as the fixed-order problem of the instance restricted to
// prefix + subset (minlp/subset_bound.hpp: any completion of a node extending that
// prefix passes through the subset in one of those orders). With `first`, only the
// orders visiting that waypoint first: a bound of the nodes whose next visit it is.
//
// Or a bound rests on a restricted tree (minlp/restriction_bound.hpp), whose own
// certificate the certificate nests: a tree on the instance restricted to some of its
// waypoints. Every completion of a node restricts to an order of those waypoints that
// begins with the node's prefix restricted to them, so the least bound of the restricted
// leaves compatible with that (the leaf it extends, or the leaves extending it) bounds
// the node.

#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/instance.hpp"

namespace multigoal {

struct CertificateEnumeration {
  std::vector<int> prefix;  // waypoint ids
  std::vector<int> subset;  // waypoint ids
  // Each order of the subset and the energy of prefix + it; +inf: no motion within the
  // joint limits.
  std::vector<std::pair<std::vector<int>, double>> orders;
};

struct CertificateNode {
  std::vector<int> prefix;  // waypoint ids
  bool closed = false;
  double bound = -std::numeric_limits<double>::infinity();  // -inf: none (an open node)
  int enumeration = -1;     // index into TreeCertificate::enumerations; -1 with no bound
  int first = -1;           // a waypoint id: only the enumeration's orders beginning with it
  // The bound rests on the restricted tree's leaves compatible with the prefix, not on
  // an enumeration (enumeration -1).
  bool restricted = false;
};

struct TreeCertificate {
  Instance instance;
  // How every energy was computed (the checker re-solves on a finer mesh).
  int segments = 0;
  double min_phase_duration = 0.0;
  double mesh_tolerance = 0.0;
  // A leaf is closed when bound >= incumbent * (1 - prune_tolerance).
  double prune_tolerance = 0.0;
  // The relative error the energies are claimed to within: a check allows this much
  // between a stated energy and its re-solve.
  double energy_tolerance = 0.0;
  // The parts of the tree searched (prefixes); empty: the whole tree. A certificate of
  // parts is merged with the others (tree_merge.hpp) before it can prove anything.
  std::vector<std::vector<int>> subtrees;
  std::vector<int> incumbent_order;                                 // empty: none
  double incumbent_energy = std::numeric_limits<double>::infinity();
  double lower_bound = -std::numeric_limits<double>::infinity();  // as the search stated it
  std::vector<CertificateEnumeration> enumerations;
  std::vector<CertificateNode> nodes;
  // The certificate of the restricted tree the restricted nodes rest on (its instance
  // this one restricted to some waypoints, the ids kept), or none.
  std::shared_ptr<const TreeCertificate> restriction;
};

nlohmann::json certificate_to_json(const TreeCertificate& certificate);
// Throws InputError naming the field on a malformed file (not on a wrong proof: that is
// check_certificate's job).
TreeCertificate certificate_from_json(const nlohmann::json& j);
TreeCertificate load_certificate(const std::string& path);

}  // namespace multigoal
