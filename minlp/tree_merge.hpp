#pragma once
// One tree's proof from the proofs of its parts: a search that split the tree (the
// ramp-up, whose open leaves became the parts) and the certificates of the searches of
// those parts (bnb --subtree), as `bnb slurm` runs them.
//
// The merged leaves are the ramp-up's, each open leaf a part searched replaced by that
// part's leaves; a part never run (or whose certificate is missing) keeps the ramp-up's
// open leaf and bound. The incumbent is the lowest of all (and of `others`, the shared
// incumbent file's); every leaf is closed again against it, as a lower incumbent only
// lowers the pruning level. Such a merge is a certificate as bnb writes one, for
// `check-certificate`.

#include <string>
#include <vector>

#include "minlp/tree_certificate.hpp"

namespace multigoal {

struct TreeMergePart {
  std::vector<std::vector<int>> subtrees;  // what the part was given: open leaves of the ramp-up
  const TreeCertificate* certificate = nullptr;  // none: the part left no certificate
};

struct TreeMerge {
  TreeCertificate certificate;
  bool proven = false;         // no open leaf: the incumbent is optimal to the prune tolerance
  double gap = 0.0;            // relative, (incumbent - lower bound) / incumbent; +inf without incumbent
  std::vector<int> missing_parts;                // indices of parts without a certificate
  std::vector<int> open_leaves_by_part;          // per part: open leaves left (a missing part: its subtrees)
  int open_leaves_ramp_up = 0;                   // open leaves of the ramp-up given to no part
};

// Throws InputError naming the part when a certificate is of another instance or settings
// than the ramp-up's, covers other subtrees than the part was given, or has a leaf
// outside them; or when two parts share an open leaf.
TreeMerge merge_tree_parts(const TreeCertificate& ramp_up, const std::vector<TreeMergePart>& parts,
                           const std::vector<std::pair<std::vector<int>, double>>& others = {});

}  // namespace multigoal
