#pragma once
// The best order found so far, in a file that several searches of one tree share (the
// parts of `bnb slurm`, on one machine or on the nodes of a cluster): a part that finds a
// better order writes it, the others read it while they run and prune against it.
//
// The file is JSON {"instance_fingerprint", "order", "energy"}. A writer takes an
// exclusive flock on PATH.lock, reads the file, and replaces it (temporary file and
// rename) only when its energy is lower; a reader needs no lock, as a rename shows it the
// old file or the new one, never half of one. flock over NFS needs NFSv4 or a lockd.

#include <optional>
#include <string>
#include <vector>

#include "model/instance.hpp"

namespace multigoal {

struct SharedIncumbent {
  std::vector<int> order;  // waypoint ids
  double energy = 0.0;
};

// The file's incumbent; none when the file does not exist. Throws InputError when it
// exists but is malformed or holds another instance's order.
std::optional<SharedIncumbent> read_shared_incumbent(const std::string& path, const Instance& instance);

// Writes `candidate` when the file holds none or a higher energy; true when it did.
// Throws InputError when the file cannot be locked or written.
bool offer_shared_incumbent(const std::string& path, const Instance& instance, const SharedIncumbent& candidate);

}  // namespace multigoal
