// A branch-and-bound certificate (minlp/tree_certificate) and its second derivation
// (minlp/certificate_check): the certificate of an exhausted tree holds; one edited by
// hand (a node removed, a bound lowered, an energy changed, a closure faked, the
// incumbent's energy changed) does not, and the check names what fails. The tree-size
// estimate of an exhausted tree is its node count.

#include <algorithm>
#include <cmath>
#include <iostream>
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
