// A branch-and-bound certificate (minlp/tree_certificate) and its second derivation
// (minlp/certificate_check): the certificate of an exhausted tree holds; one edited by
// hand (a node removed, a bound lowered, an energy changed, a closure faked, the
// incumbent's energy changed) does not, and the check names what fails. The tree-size
// estimate of an exhausted tree is its node count.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "certificate_support.hpp"
#include "minlp/branch_and_bound.hpp"
#include "minlp/certificate_check.hpp"
#include "minlp/tree_certificate.hpp"
#include "minlp/tree_size_estimate.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

using test_support::check;

BranchAndBoundOptions small_tree() {
  BranchAndBoundOptions options;
  options.subset_size = 2;  // small enumerations: many nodes of every kind
  options.jobs = 2;
  return options;
}

struct Proof {
  Result result;
  TreeCertificate certificate;
};

const Proof& exhausted() {
  static const Proof proof = [] {
    Proof p;
    p.result = run_branch_and_bound(test_support::random_instance(5, 6, 2.0), small_tree(), {},
                                    StopToken::signals(), &p.certificate);
    return p;
  }();
  return proof;
}

// A closed node whose bound rests on an enumeration (all are, in an exhausted tree).
int closed_node(const TreeCertificate& c) {
  for (std::size_t i = 0; i < c.nodes.size(); ++i)
    if (c.nodes[i].closed && c.nodes[i].enumeration >= 0 && std::isfinite(c.nodes[i].bound)) return static_cast<int>(i);
  return -1;
}

TEST(Certificate, ExhaustedTreeHoldsAndCoversEveryOrder) {
  const Proof& p = exhausted();
  ASSERT_EQ(p.result.search, SearchOutcome::Complete);
  const TreeCertificate& c = p.certificate;
  EXPECT_EQ(c.incumbent_order, p.result.order);
  EXPECT_DOUBLE_EQ(c.incumbent_energy, p.result.energy);
  const CertificateCheck k = check(c);
  ASSERT_TRUE(k.holds) << k.failure;
  EXPECT_TRUE(k.complete);
  EXPECT_EQ(k.open_nodes, 0);
  EXPECT_EQ(k.completions, 720.0L);  // 6!
  EXPECT_EQ(k.orders, 720.0L);
  EXPECT_GT(k.orders_resolved, 1);
  EXPECT_NEAR(k.incumbent_energy, p.result.energy, 1e-4 * p.result.energy);
  EXPECT_LT(k.largest_energy_difference, c.energy_tolerance);
}

TEST(Certificate, SurvivesItsFile) {
  const TreeCertificate& c = exhausted().certificate;
  const TreeCertificate back = certificate_from_json(certificate_to_json(c));
  EXPECT_EQ(certificate_to_json(back), certificate_to_json(c));
  nlohmann::json typo = certificate_to_json(c);
  typo["nodes"][0]["bonud"] = 1.0;
  EXPECT_THROW(certificate_from_json(typo), InputError);
  nlohmann::json edited = certificate_to_json(c);
  edited["instance"]["t_final"] = 3.0;  // the fingerprint no longer matches
  EXPECT_THROW(certificate_from_json(edited), InputError);
}

TEST(Certificate, NodeRemovedFails) {
  TreeCertificate c = exhausted().certificate;
  ASSERT_GT(c.nodes.size(), 2u);
  c.nodes.erase(c.nodes.begin() + 1);
  const CertificateCheck k = check(c);
  EXPECT_FALSE(k.holds);
  EXPECT_NE(k.failure.find("covered by no node"), std::string::npos) << k.failure;
  EXPECT_EQ(k.orders_resolved, 0);  // found before any solve
}

TEST(Certificate, NestedNodeFails) {
  TreeCertificate c = exhausted().certificate;
  const int i = closed_node(c);
  ASSERT_GE(i, 0);
  CertificateNode extra = c.nodes[i];
  for (const Waypoint& w : c.instance.waypoints)
    if (std::find(extra.prefix.begin(), extra.prefix.end(), w.id) == extra.prefix.end()) {
      extra.prefix.push_back(w.id);
      break;
    }
  c.nodes.push_back(extra);
  const CertificateCheck k = check(c);
  EXPECT_FALSE(k.holds);
  EXPECT_NE(k.failure.find("cover the same orders"), std::string::npos) << k.failure;
}

TEST(Certificate, BoundLoweredBelowTheIncumbentFails) {
  TreeCertificate c = exhausted().certificate;
  const int i = closed_node(c);
  ASSERT_GE(i, 0);
  c.nodes[i].bound = 0.5 * c.incumbent_energy;
  const CertificateCheck k = check(c);
  EXPECT_FALSE(k.holds);
  EXPECT_EQ(k.failing_node, i);
  EXPECT_NE(k.failure.find("below the incumbent's pruning level"), std::string::npos) << k.failure;
}

TEST(Certificate, EnergyLoweredUnderABoundFails) {
  TreeCertificate c = exhausted().certificate;
  const int i = closed_node(c);
  ASSERT_GE(i, 0);
  CertificateNode& node = c.nodes[i];
  for (auto& [perm, energy] : c.enumerations[node.enumeration].orders)
    if (node.first < 0 || perm.front() == node.first) energy = 0.5 * node.bound;
  const CertificateCheck k = check(c);
  EXPECT_FALSE(k.holds);
  EXPECT_NE(k.failure.find("above the least energy of its orders"), std::string::npos) << k.failure;
}

TEST(Certificate, IncumbentEnergyEditedFails) {
  TreeCertificate c = exhausted().certificate;
  c.incumbent_energy *= 0.99;  // claims a better incumbent than its order has
  c.lower_bound = c.incumbent_energy;
  const CertificateCheck k = check(c);
  EXPECT_FALSE(k.holds);
  EXPECT_NE(k.failure.find("from its re-solve"), std::string::npos) << k.failure;
}

// A search stopped early: its certificate proves its lower bound, not optimality. An open
// node closed by hand, with the energies of its bound raised over the incumbent, passes
// every check that reads only the file, and fails when its orders are solved again.
TEST(Certificate, StoppedSearchHoldsItsBoundAndAFakedClosureFails) {
  BranchAndBoundOptions options = small_tree();
  options.node_limit = 3;
  TreeCertificate c;
  const Result r = run_branch_and_bound(test_support::random_instance(5, 6, 2.0), options, {}, StopToken::signals(), &c);
  ASSERT_EQ(r.search, SearchOutcome::NodeLimit);
  const CertificateCheck partial = check(c);
  ASSERT_TRUE(partial.holds) << partial.failure;
  EXPECT_FALSE(partial.complete);
  EXPECT_GT(partial.open_nodes, 0);
  EXPECT_EQ(partial.completions, 720.0L);
  EXPECT_NEAR(partial.lower_bound, file_fields(r)["best_bound"].get<double>(), 1e-4 * r.energy);
  EXPECT_LE(partial.lower_bound, partial.incumbent_energy);

  int open = -1;
  for (std::size_t i = 0; i < c.nodes.size(); ++i)
    if (!c.nodes[i].closed && c.nodes[i].enumeration >= 0 && c.nodes[i].bound < 0.99 * c.incumbent_energy)
      open = static_cast<int>(i);
  ASSERT_GE(open, 0) << "no open node with a bound below the incumbent";
  CertificateNode& node = c.nodes[open];
  node.closed = true;
  node.bound = 1.5 * c.incumbent_energy;
  for (auto& [perm, energy] : c.enumerations[node.enumeration].orders)
    if (node.first < 0 || perm.front() == node.first) energy = node.bound;
  const CertificateCheck k = check(c);
  EXPECT_FALSE(k.holds);
  EXPECT_EQ(k.failing_node, open) << k.failure;
  EXPECT_NE(k.failure.find("re-solved, its bound"), std::string::npos) << k.failure;
  EXPECT_GT(k.orders_resolved, 0);

  // Checked in three parts: the part holding the faked leaf fails on it, the others hold.
  for (int part = 0; part < 3; ++part) {
    CertificateCheckOptions o;
    o.jobs = 2;
    o.part = part;
    o.parts = 3;
    const CertificateCheck p = check_certificate(c, o);
    EXPECT_EQ(p.parts, 3);
    if (part == open % 3) {
      EXPECT_FALSE(p.holds);
      EXPECT_EQ(p.failing_node, open) << p.failure;
    } else {
      EXPECT_TRUE(p.holds) << "part " << part << ": " << p.failure;
    }
    EXPECT_LT(p.orders_resolved, k.orders_resolved + 1);
  }
  CertificateCheckOptions bad;
  bad.part = 3;
  bad.parts = 3;
  EXPECT_THROW(bad.validate(), InputError);
}

// A tree floored by a restricted tree (4 of the 6 waypoints): its certificate nests the
// restricted tree's, and the leaves the floor closed rest on that one's leaves.
const Proof& restricted() {
  static const Proof proof = [] {
    Proof p;
    BranchAndBoundOptions options = small_tree();
    options.restriction_size = 4;
    p.result = run_branch_and_bound(test_support::random_instance(5, 6, 2.0), options, {}, StopToken::signals(),
                                    &p.certificate);
    return p;
  }();
  return proof;
}

int restricted_node(const TreeCertificate& c, bool closed) {
  for (std::size_t i = 0; i < c.nodes.size(); ++i)
    if (c.nodes[i].restricted && c.nodes[i].closed == closed && std::isfinite(c.nodes[i].bound))
      return static_cast<int>(i);
  return -1;
}

// The restricted tree's leaves whose prefix is compatible with that of `node` restricted
// to its waypoints (written here apart from the checker's own).
std::vector<int> nested_leaves_under(const TreeCertificate& c, const CertificateNode& node) {
  std::vector<int> q;
  for (int id : node.prefix)
    if (c.restriction->instance.index_of(id) >= 0) q.push_back(id);
  std::vector<int> leaves;
  for (std::size_t i = 0; i < c.restriction->nodes.size(); ++i) {
    const std::vector<int>& p = c.restriction->nodes[i].prefix;
    const std::size_t k = std::min(p.size(), q.size());
    if (std::equal(p.begin(), p.begin() + k, q.begin())) leaves.push_back(static_cast<int>(i));
  }
  return leaves;
}

TEST(Certificate, RestrictionFlooredTreeHoldsWithTheRestrictedTreeNested) {
  const Proof& p = restricted();
  ASSERT_EQ(p.result.search, SearchOutcome::Complete);
  const TreeCertificate& c = p.certificate;
  ASSERT_TRUE(c.restriction);
  EXPECT_EQ(c.restriction->instance.waypoints.size(), 4u);
  const int closed = restricted_node(c, true);
  ASSERT_GE(closed, 0) << "no leaf the restricted tree closed";
  const CertificateCheck k = check(c);
  ASSERT_TRUE(k.holds) << k.failure;
  EXPECT_TRUE(k.complete);
  EXPECT_EQ(k.completions, 720.0L);
  EXPECT_EQ(k.restriction_waypoints, 4);
  EXPECT_EQ(k.restriction_nodes, static_cast<int>(c.restriction->nodes.size()));
  EXPECT_GT(k.restricted_nodes, 0);
  EXPECT_NEAR(k.incumbent_energy, p.result.energy, 1e-4 * p.result.energy);
  // The same optimum as the tree without the restriction.
  EXPECT_NEAR(p.result.energy, exhausted().result.energy, 1e-6 * p.result.energy);

  const TreeCertificate back = certificate_from_json(certificate_to_json(c));
  EXPECT_EQ(certificate_to_json(back), certificate_to_json(c));
  nlohmann::json typo = certificate_to_json(c);
  typo["restriction"]["nodes"][0]["bonud"] = 1.0;
  EXPECT_THROW(certificate_from_json(typo), InputError);
}

TEST(Certificate, RestrictedLeafRemovedFails) {
  TreeCertificate c = restricted().certificate;
  ASSERT_TRUE(c.restriction);
  TreeCertificate nested = *c.restriction;
  ASSERT_GT(nested.nodes.size(), 2u);
  nested.nodes.erase(nested.nodes.begin() + 1);
  c.restriction = std::make_shared<const TreeCertificate>(nested);
  const CertificateCheck k = check(c);
  EXPECT_FALSE(k.holds);
  EXPECT_EQ(k.failure.rfind("restriction: ", 0), 0u) << k.failure;
  EXPECT_NE(k.failure.find("covered by no node"), std::string::npos) << k.failure;
  EXPECT_EQ(k.orders_resolved, 0);
}

// The restricted leaves under a closed leaf given lower bounds (and opened, so that the
// restricted tree's own checks pass): the closed leaf's stated bound is then above what
// it rests on.
TEST(Certificate, RestrictedBoundLoweredFails) {
  TreeCertificate c = restricted().certificate;
  const int i = restricted_node(c, true);
  ASSERT_GE(i, 0);
  TreeCertificate nested = *c.restriction;
  const std::vector<int> under = nested_leaves_under(c, c.nodes[i]);
  ASSERT_FALSE(under.empty());
  const double lowered = 0.5 * c.nodes[i].bound;
  for (int j : under) {
    CertificateNode& leaf = nested.nodes[j];
    ASSERT_GE(leaf.enumeration, 0);
    leaf.closed = false;
    leaf.bound = lowered;  // still at most the least energy of its orders
  }
  nested.lower_bound = std::min(nested.lower_bound, lowered);
  c.restriction = std::make_shared<const TreeCertificate>(nested);
  const CertificateCheck k = check(c);
  EXPECT_FALSE(k.holds);
  EXPECT_EQ(k.failing_node, i) << k.failure;
  EXPECT_NE(k.failure.find("restricted tree's leaves compatible with it"), std::string::npos) << k.failure;
}

// A leaf closed by its own enumeration, whose restricted leaves bound it below the
// incumbent, made to rest on them instead, with their bounds and energies raised over the
// incumbent: every check of the file passes, the re-solve of those orders fails it.
TEST(Certificate, RestrictedClosureFakedFailsWhenSolvedAgain) {
  TreeCertificate c = restricted().certificate;
  TreeCertificate nested = *c.restriction;
  int faked = -1;
  for (std::size_t i = 0; i < c.nodes.size() && faked < 0; ++i) {
    if (c.nodes[i].restricted || !c.nodes[i].closed) continue;
    for (int j : nested_leaves_under(c, c.nodes[i]))
      if (nested.nodes[j].bound < 0.9 * c.incumbent_energy && nested.nodes[j].enumeration >= 0) faked = static_cast<int>(i);
  }
  ASSERT_GE(faked, 0) << "no leaf with a restricted floor below the incumbent";
  const double raised = 1.5 * c.incumbent_energy;
  for (int j : nested_leaves_under(c, c.nodes[faked])) {
    CertificateNode& leaf = nested.nodes[j];
    ASSERT_GE(leaf.enumeration, 0);
    leaf.bound = std::max(leaf.bound, raised);
    for (auto& [perm, energy] : nested.enumerations[leaf.enumeration].orders)
      if (leaf.first < 0 || perm.front() == leaf.first) energy = std::max(energy, raised);
  }
  c.restriction = std::make_shared<const TreeCertificate>(nested);
  CertificateNode& node = c.nodes[faked];
  node.restricted = true;
  node.enumeration = -1;
  node.first = -1;
  node.bound = raised;
  const CertificateCheck k = check(c);
  EXPECT_FALSE(k.holds);
  EXPECT_EQ(k.failing_node, faked) << k.failure;
  EXPECT_NE(k.failure.find("re-solved, its bound"), std::string::npos) << k.failure;
  EXPECT_GT(k.orders_resolved, 0);
}

// Two levels: the restricted tree (5 of the 6 waypoints) floored by its own restriction
// (4 of those 5); the check re-derives the floors through both.
TEST(Certificate, TwoLevelsOfRestrictionHold) {
  BranchAndBoundOptions options = small_tree();
  options.restriction_size = 5;
  options.restriction_levels = 2;
  TreeCertificate c;
  const Result r = run_branch_and_bound(test_support::random_instance(5, 6, 2.0), options, {}, StopToken::signals(), &c);
  ASSERT_EQ(r.search, SearchOutcome::Complete);
  EXPECT_NEAR(r.energy, exhausted().result.energy, 1e-6 * r.energy);
  ASSERT_TRUE(c.restriction);
  ASSERT_TRUE(c.restriction->restriction);
  EXPECT_EQ(c.restriction->restriction->instance.waypoints.size(), 4u);
  const bool inner_rests = std::any_of(c.restriction->nodes.begin(), c.restriction->nodes.end(),
                                       [](const CertificateNode& n) { return n.restricted; });
  EXPECT_TRUE(inner_rests) << "no leaf of the restricted tree rests on its own restriction";
  EXPECT_EQ(file_fields(r)["restriction"]["restriction"]["waypoints"].size(), 4u);
  const CertificateCheck k = check(c);
  ASSERT_TRUE(k.holds) << k.failure;
  EXPECT_TRUE(k.complete);

  TreeCertificate inner = *c.restriction->restriction;
  ASSERT_GT(inner.nodes.size(), 1u);
  inner.nodes.pop_back();
  TreeCertificate middle = *c.restriction;
  middle.restriction = std::make_shared<const TreeCertificate>(inner);
  c.restriction = std::make_shared<const TreeCertificate>(middle);
  const CertificateCheck broken = check(c);
  EXPECT_FALSE(broken.holds);
  EXPECT_EQ(broken.failure.rfind("restriction: restriction: ", 0), 0u) << broken.failure;
}

// A nested instance that is not the instance restricted (a waypoint moved) fails.
TEST(Certificate, RestrictionOfAnotherInstanceFails) {
  TreeCertificate c = restricted().certificate;
  TreeCertificate nested = *c.restriction;
  nested.instance.waypoints[0].p[0] += 0.01;
  c.restriction = std::make_shared<const TreeCertificate>(nested);
  const CertificateCheck k = check(c);
  EXPECT_FALSE(k.holds);
  EXPECT_NE(k.failure.find("not this one restricted"), std::string::npos) << k.failure;
}

TEST(TreeSizeEstimate, ExhaustedSearchEstimatesItsOwnCount) {
  const Result& r = exhausted().result;
  ASSERT_TRUE(file_fields(r)["tree_estimate"]["nodes"].is_number());
  const double nodes = file_fields(r)["tree_nodes"].get<double>();
  EXPECT_NEAR(file_fields(r)["tree_estimate"]["nodes"].get<double>(), nodes, 1e-9 * nodes);
  EXPECT_NEAR(file_fields(r)["tree_estimate"]["covered"].get<double>(), 1.0, 1e-12);
}

// A tree of 7 nodes: the root has two children, one a leaf, the other with four leaf
// children. Closed whole, the weights sum to 1 and the estimate is the count; with the
// first leaf only (half the weight) after 3 nodes, 6.
TEST(TreeSizeEstimate, TreeWeightOfAnUnbalancedTree) {
  TreeSizeEstimate none;
  EXPECT_FALSE(none.nodes(1).has_value());
  const double a = child_probability(1.0, 2), b = child_probability(a, 4);
  TreeSizeEstimate half;
  half.add_leaf(a);
  EXPECT_NEAR(*half.nodes(3), 6.0, 1e-12);
  TreeSizeEstimate all = half;
  for (int i = 0; i < 4; ++i) all.add_leaf(b);
  EXPECT_NEAR(all.covered(), 1.0, 1e-12);
  EXPECT_NEAR(*all.nodes(7), 7.0, 1e-12);
  EXPECT_EQ(all.leaves(), 5);
}

}  // namespace
}  // namespace multigoal
