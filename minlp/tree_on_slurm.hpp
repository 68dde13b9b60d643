#pragma once
// `bnb slurm`: one branch-and-bound tree searched in parts by a Slurm job array, and
// `bnb merge`: the parts' proofs made one (tree_merge.hpp).
//
// A ramp-up, here in this process, searches the tree until it has `ramp_up_open` open
// nodes (or for `ramp_up_time_s`); its open leaves, dealt out by bound in turn, are the
// parts. With `continue_from`, the open leaves of an earlier run's merge are. Array task I runs `bnb --subtree ...` on part I for the tree options' time limit,
// with the incumbent file DIR/incumbent.json shared by all: the ramp-up writes its
// incumbent there, a part that finds a better order writes it, and the parts running or
// starting after that prune against it. The merge is a job that depends on the whole
// array (afterany: it runs when parts failed or timed out, and names them).
//
// DIR gets:
//   tree.json             what the run is: instance fingerprint, the parts' subtrees, limits
//   instance.json options.json   what each part runs (the tree options as data)
//   ramp-up.certificate.json ramp-up.result.json
//   incumbent.json        the shared incumbent
//   parts.sbatch          the array; `sbatch --array=I DIR/parts.sbatch` runs part I again
//   merge.sbatch          `bnb merge DIR`; its exit code goes to DIR/merge.exit
//   parts/part-I.certificate.json part-I.result.json   logs/
//   certificate.json merge.json   the merged certificate and what the merge found
// A DIR that is not empty is refused: a tree's parts never mix with another's.

#include <functional>
#include <string>
#include <vector>

#include "base/option_table.hpp"
#include "minlp/branch_and_bound.hpp"
#include "minlp/tree_merge.hpp"

namespace multigoal {

struct TreeOnSlurmOptions {
  std::string out_dir;
  std::string binary;            // the multigoal executable (absolute)
  int parts = 8;                 // array tasks; fewer when the ramp-up leaves fewer open nodes
  long ramp_up_open = 0;         // open nodes the ramp-up stops at; 0: 4 per part
  double ramp_up_time_s = 60.0;  // the ramp-up's own time limit
  int array_limit = 0;           // array tasks running at once (%L); 0: Slurm decides
  std::string partition;         // empty: the cluster's default
  int mem_per_job_mb = 1024;     // per worker process of a part (--mem = jobs x this)
  double startup_s = 120.0;      // added to each part's time limit in its --time
  bool submit = false;
  bool wait = false;             // with submit: until the merge job has ended
  double poll_s = 2.0;
  // A bnb slurm folder whose merge left open leaves: they are the parts, instead of a
  // ramp-up's (a second round, with more time). Its merged certificate, incumbent and
  // the time and nodes spent so far carry over.
  std::string continue_from;

  void validate(const BranchAndBoundOptions& tree) const;  // throws InputError naming the option
};
const OptionTable<TreeOnSlurmOptions>& tree_on_slurm_option_table();

struct TreeOnSlurmOutcome {
  std::string dir;
  Result ramp_up;
  int parts = 0;                  // 0: the ramp-up closed the tree (merged at once)
  std::string array_job, merge_job;
  int merge_exit_code = -1;       // with wait, or when merged at once
};

// Throws InputError on a bad option or DIR, before the ramp-up.
TreeOnSlurmOutcome run_tree_on_slurm(const Instance& instance, const BranchAndBoundOptions& tree,
                                     const TreeOnSlurmOptions& options,
                                     const std::function<void(const std::string&)>& log = {});

struct TreeDirMerge {
  TreeMerge merge;
  std::string certificate_path, summary_path;
  nlohmann::json summary;  // as written to merge.json
};

// Merges what DIR holds and writes DIR/certificate.json and DIR/merge.json. Throws
// InputError when DIR is not a `bnb slurm` folder or a part's files are malformed.
TreeDirMerge merge_tree_dir(const std::string& dir);

}  // namespace multigoal
