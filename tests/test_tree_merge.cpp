// A tree searched in parts: a ramp-up stopped by its open limit, each part of its open
// leaves searched alone (bnb --subtree) with a shared incumbent file, and the parts'
// certificates merged (minlp/tree_merge). The merge proves what the whole tree proves
// and passes check-certificate; a missing part leaves its subtrees open; a part alone
// proves nothing; parts that do not fit the ramp-up are refused. A subtree search finds
// the least order of its subtree, against every order of a small instance enumerated.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "certificate_support.hpp"
#include "minlp/branch_and_bound.hpp"
#include "minlp/certificate_check.hpp"
#include "minlp/shared_incumbent.hpp"
#include "minlp/tree_certificate.hpp"
#include "minlp/tree_merge.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

using test_support::check;

namespace fs = std::filesystem;
using Ids = std::vector<int>;

BranchAndBoundOptions small_tree() {
  BranchAndBoundOptions options;
  options.subset_size = 2;  // small enumerations: a tree of many nodes
  options.jobs = 2;
  return options;
}

const Instance& six() {
  static const Instance instance = test_support::random_instance(5, 6, 2.0);
  return instance;
}

struct InParts {
  Result whole;
  TreeCertificate ramp_up;
  Result ramp_up_result;
  std::vector<std::vector<Ids>> subtrees;
  std::vector<TreeCertificate> parts;
  std::vector<Result> part_results;
  std::optional<SharedIncumbent> shared;
};

// The 6-waypoint tree once whole, once as a ramp-up to 6 open nodes and three parts.
const InParts& in_parts() {
  static const InParts p = [] {
    InParts p;
    p.whole = run_branch_and_bound(six(), small_tree());
    const fs::path dir = test_support::make_scratch("tree-merge");
    const std::string file = (dir / "incumbent.json").string();
    BranchAndBoundOptions ramp = small_tree();
    ramp.open_limit = 6;
    ramp.incumbent_file = file;
    p.ramp_up_result = run_branch_and_bound(six(), ramp, {}, StopToken::signals(), &p.ramp_up);
    std::vector<Ids> open;
    for (const CertificateNode& leaf : p.ramp_up.nodes)
      if (!leaf.closed) open.push_back(leaf.prefix);
    p.subtrees.resize(3);
    for (std::size_t i = 0; i < open.size(); ++i) p.subtrees[i % 3].push_back(open[i]);
    for (const auto& s : p.subtrees) {
      BranchAndBoundOptions part = small_tree();
      part.incumbent = BranchAndBoundOptions::IncumbentSource::None;
      part.incumbent_file = file;
      part.subtrees = s;
      TreeCertificate c;
      p.part_results.push_back(run_branch_and_bound(six(), part, {}, StopToken::signals(), &c));
      p.parts.push_back(std::move(c));
    }
    p.shared = read_shared_incumbent(file, six());
    return p;
  }();
  return p;
}

std::vector<TreeMergePart> all_parts(const InParts& p) {
  std::vector<TreeMergePart> parts;
  for (std::size_t i = 0; i < p.parts.size(); ++i) parts.push_back({p.subtrees[i], &p.parts[i]});
  return parts;
}

bool starts_with(const Ids& order, const Ids& prefix) {
  return prefix.size() <= order.size() && std::equal(prefix.begin(), prefix.end(), order.begin());
}

// One fixture computation for what holds of the parts as they ran (each ctest case is a
// process of its own, and the fixture is the expensive part).
TEST(TreeInParts, ARampUpAndItsPartsProveTheWholeTreesOptimumWithACheckedCertificate) {
  const InParts& p = in_parts();
  ASSERT_EQ(p.whole.search, SearchOutcome::Complete);
  EXPECT_EQ(p.ramp_up_result.search, SearchOutcome::NodeLimit);
  long open = 0;
  for (const CertificateNode& leaf : p.ramp_up.nodes) open += !leaf.closed;
  EXPECT_GE(open, 6);
  EXPECT_EQ(file_fields(p.ramp_up_result).value("open_nodes", 0L), open);
  for (const auto& s : p.subtrees) EXPECT_FALSE(s.empty());
  // Its incumbent went to the shared file.
  ASSERT_TRUE(p.shared.has_value());
  EXPECT_LE(p.shared->energy, p.ramp_up_result.energy);

  // Each part searches only its subtrees.
  for (std::size_t i = 0; i < p.parts.size(); ++i) {
    EXPECT_EQ(p.part_results[i].search, SearchOutcome::Complete) << "part " << i;
    EXPECT_EQ(p.parts[i].subtrees, p.subtrees[i]);
    for (const CertificateNode& leaf : p.parts[i].nodes) {
      bool inside = false;
      for (const Ids& root : p.subtrees[i]) inside = inside || starts_with(leaf.prefix, root);
      EXPECT_TRUE(inside) << "part " << i << ": leaf " << format_order(leaf.prefix);
    }
    // Its first incumbent is the shared file's order.
    const auto history = file_fields(p.part_results[i]).at("incumbent_history");
    ASSERT_FALSE(history.empty()) << "part " << i;
    EXPECT_EQ(history[0].at("source"), "incumbent file");
  }

  // Merged, they prove the whole tree's optimum.
  const TreeMerge m = merge_tree_parts(p.ramp_up, all_parts(p), {{p.shared->order, p.shared->energy}});
  EXPECT_TRUE(m.proven);
  EXPECT_TRUE(m.missing_parts.empty());
  EXPECT_EQ(m.open_leaves_ramp_up, 0);
  EXPECT_NEAR(m.certificate.incumbent_energy, p.whole.energy, 1e-6 * p.whole.energy);
  EXPECT_NEAR(m.certificate.lower_bound, m.certificate.incumbent_energy, 1e-12);
  EXPECT_TRUE(m.certificate.subtrees.empty());
  const CertificateCheck k = check(m.certificate);
  ASSERT_TRUE(k.holds) << k.failure;
  EXPECT_TRUE(k.complete);
  EXPECT_EQ(k.completions, 720.0L);  // 6!: the merged leaves partition every order
  // The merged file reads back as it was written.
  const TreeCertificate back = certificate_from_json(certificate_to_json(m.certificate));
  EXPECT_EQ(back.nodes.size(), m.certificate.nodes.size());
  EXPECT_EQ(back.enumerations.size(), m.certificate.enumerations.size());
}

TEST(TreeInParts, AMissingPartLeavesItsSubtreesOpenAndPartsThatDoNotFitAreRefused) {
  const InParts& p = in_parts();
  std::vector<TreeMergePart> parts = all_parts(p);
  parts[1].certificate = nullptr;
  const TreeMerge m = merge_tree_parts(p.ramp_up, parts, {{p.shared->order, p.shared->energy}});
  EXPECT_FALSE(m.proven);
  EXPECT_EQ(m.missing_parts, std::vector<int>{1});
  EXPECT_EQ(m.open_leaves_by_part[1], static_cast<int>(p.subtrees[1].size()));
  EXPECT_EQ(m.open_leaves_by_part[0], 0);
  EXPECT_GT(m.gap, 0.0);
  double least_open = INFINITY;
  for (const CertificateNode& leaf : m.certificate.nodes)
    if (!leaf.closed) least_open = std::min(least_open, leaf.bound);
  EXPECT_DOUBLE_EQ(m.certificate.lower_bound, std::min(least_open, m.certificate.incumbent_energy));
  // An open certificate: what it claims holds, but it proves no optimum.
  const CertificateCheck k = check(m.certificate);
  EXPECT_TRUE(k.holds) << k.failure;
  EXPECT_FALSE(k.complete);
  EXPECT_EQ(k.completions, 720.0L);  // the open leaves still stand for their orders
  EXPECT_EQ(k.open_nodes, static_cast<int>(p.subtrees[1].size()));

  // A part alone proves nothing.
  const CertificateCheck alone = check(p.parts[0]);
  EXPECT_FALSE(alone.holds);
  EXPECT_NE(alone.failure.find("merge"), std::string::npos) << alone.failure;

  // Parts that do not fit the ramp-up are refused.
  {  // a part claiming a subtree it was not given
    std::vector<TreeMergePart> parts = all_parts(p);
    TreeCertificate edited = p.parts[0];
    edited.subtrees.pop_back();
    parts[0].certificate = &edited;
    EXPECT_THROW(merge_tree_parts(p.ramp_up, parts), InputError);
  }
  {  // one open leaf given to two parts
    std::vector<TreeMergePart> parts = all_parts(p);
    parts[1].subtrees.push_back(parts[0].subtrees.front());
    EXPECT_THROW(merge_tree_parts(p.ramp_up, parts), InputError);
  }
  {  // a closed leaf of the ramp-up given as a part
    const auto closed = std::find_if(p.ramp_up.nodes.begin(), p.ramp_up.nodes.end(),
                                     [](const CertificateNode& n) { return n.closed; });
    if (closed != p.ramp_up.nodes.end()) {
      std::vector<TreeMergePart> parts = all_parts(p);
      parts.push_back({{closed->prefix}, nullptr});
      EXPECT_THROW(merge_tree_parts(p.ramp_up, parts), InputError);
    }
  }
  {  // a part of another instance
    std::vector<TreeMergePart> parts = all_parts(p);
    TreeCertificate other = p.parts[2];
    other.instance.t_final += 0.5;
    parts[2].certificate = &other;
    EXPECT_THROW(merge_tree_parts(p.ramp_up, parts), InputError);
  }
  {  // a leaf outside the part's subtrees
    std::vector<TreeMergePart> parts = all_parts(p);
    TreeCertificate stray = p.parts[0];
    stray.nodes.push_back(p.parts[1].nodes.front());
    parts[0].certificate = &stray;
    EXPECT_THROW(merge_tree_parts(p.ramp_up, parts), InputError);
  }
}

// Against every order of a 5-waypoint instance: a search of the orders beginning with one
// waypoint (no incumbent from elsewhere) ends at the least of them.
TEST(TreeInParts, ASubtreeSearchFindsTheLeastOrderOfItsSubtree) {
  const Instance instance = test_support::random_instance(8, 5, 2.0);
  const auto energies = test_support::all_orders(instance);
  for (int first : {2, 4}) {
    BranchAndBoundOptions o = small_tree();
    o.incumbent = BranchAndBoundOptions::IncumbentSource::None;
    o.subtrees = {{first}};
    const Result r = run_branch_and_bound(instance, o);
    ASSERT_EQ(r.search, SearchOutcome::Complete);
    ASSERT_TRUE(has_solution(r.status));
    EXPECT_EQ(r.order.front(), first);
    const double least = test_support::least_completion(energies, {first});
    EXPECT_NEAR(r.energy, least, 1e-4 * least) << "subtree " << first;
    // The tree-weight share is of the part's own orders: all of them when it is done.
    EXPECT_NEAR(file_fields(r).at("tree_estimate").at("covered").get<double>(), 1.0, 1e-12);
  }
}

TEST(SharedIncumbent, OnlyALowerEnergyReplacesIt) {
  const fs::path dir = test_support::make_scratch("shared-incumbent");
  const std::string file = (dir / "incumbent.json").string();
  const Instance& instance = six();
  EXPECT_FALSE(read_shared_incumbent(file, instance).has_value());
  EXPECT_TRUE(offer_shared_incumbent(file, instance, {{1, 2, 3, 4, 5, 6}, 5.0}));
  EXPECT_FALSE(offer_shared_incumbent(file, instance, {{6, 5, 4, 3, 2, 1}, 6.0}));
  EXPECT_FALSE(offer_shared_incumbent(file, instance, {{6, 5, 4, 3, 2, 1}, 5.0}));
  auto s = read_shared_incumbent(file, instance);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->order, (Ids{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(s->energy, 5.0);
  EXPECT_TRUE(offer_shared_incumbent(file, instance, {{2, 1, 3, 4, 5, 6}, 4.0}));
  s = read_shared_incumbent(file, instance);
  EXPECT_EQ(s->order, (Ids{2, 1, 3, 4, 5, 6}));
  // Another instance's file, a malformed one and an order that is no order are refused.
  Instance other = instance;
  other.t_final += 1.0;
  EXPECT_THROW(read_shared_incumbent(file, other), InputError);
  EXPECT_THROW(offer_shared_incumbent(file, other, {{1, 2, 3, 4, 5, 6}, 1.0}), InputError);
  const std::string bad = (dir / "bad.json").string();
  std::ofstream(bad) << "{\"energy\": 1}";
  EXPECT_THROW(read_shared_incumbent(bad, instance), InputError);
  nlohmann::json j = {{"instance_fingerprint", instance_fingerprint(instance)}, {"order", {1, 2, 3}}, {"energy", 1.0}};
  std::ofstream(bad) << j.dump();
  EXPECT_THROW(read_shared_incumbent(bad, instance), InputError);
}

TEST(BranchAndBoundOptionsAsData, SurviveTheirJsonAndRefuseWhatIsNotAnOption) {
  BranchAndBoundOptions o;
  o.subset_size = 3;
  o.prune_tolerance = 2e-4;
  o.node_selection = BranchAndBoundOptions::NodeSelection::Dive;
  o.mesh.tolerance = 3e-6;
  o.setup.segments = 4;
  o.subset_cutoff = true;
  o.time_limit_s = 12.5;
  o.incumbent_file = "/tmp/x.json";
  const nlohmann::json j = branch_and_bound_option_table().to_json(o);
  BranchAndBoundOptions back;
  branch_and_bound_option_table().from_json(back, j);
  EXPECT_EQ(branch_and_bound_option_table().to_json(back), j);
  EXPECT_EQ(back.node_selection, BranchAndBoundOptions::NodeSelection::Dive);
  EXPECT_EQ(back.mesh.tolerance, 3e-6);
  EXPECT_EQ(back.incumbent_file, "/tmp/x.json");
  for (const char* bad : {R"({"subset_sise": 3})", R"({"mesh": {"tolerence": 1e-6}})", R"({"subset_size": "3"})",
                          R"({"subset_size": 2.5})", R"({"subset_size": 99})", R"({"node_selection": "random"})",
                          R"({"subset_cutoff": 1})", R"([1, 2])"}) {
    BranchAndBoundOptions r;
    EXPECT_THROW(branch_and_bound_option_table().from_json(r, nlohmann::json::parse(bad)), InputError) << bad;
  }
}

}  // namespace
}  // namespace multigoal
