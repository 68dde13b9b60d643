#include "minlp/tree_on_slurm.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "base/file_write.hpp"
#include "base/number_format.hpp"
#include "minlp/shared_incumbent.hpp"
#include "minlp/tree_size_estimate.hpp"
#include "run/slurm_jobs.hpp"
#include "run/task_runner.hpp"  // resolve_jobs
#include "solve/tree_search_report.hpp"

namespace multigoal {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Ids = std::vector<int>;

constexpr const char* kWho = "bnb slurm";
// How long a part may run past its time limit: the drain of its last solves and writing
// its files.
constexpr double kPartOverrun_s = 30.0;

// The nodes a bnb result's tree created, 0 for a result without a tree.
long tree_nodes_of(const Result& r) {
  const auto* tree = report_as<TreeSearchReport>(r);
  return tree && tree->bnb ? tree->bnb->tree_nodes : 0L;
}

std::string prefix_flags(const std::vector<Ids>& subtrees) {
  std::string flags;
  for (const Ids& p : subtrees) {
    flags += (flags.empty() ? "" : " ") + std::string("--subtree ");
    for (std::size_t k = 0; k < p.size(); ++k) flags += (k ? "," : "") + std::to_string(p[k]);
  }
  return flags;
}

// A job name Slurm and a shell both take as it is.
std::string job_name(const std::string& instance_name) {
  std::string name = "mg-bnb-";
  for (char c : instance_name) name += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_';
  return name;
}

std::string parts_script(const TreeOnSlurmOptions& o, const fs::path& dir, const std::string& name,
                         const std::vector<std::vector<Ids>>& parts, int jobs, double seconds) {
  std::ostringstream s;
  const std::string n = std::to_string(parts.size());
  s << "#!/bin/bash\n"
    << "# multigoal bnb slurm: the tree of '" << name << "' in " << n << " parts.\n"
    << "# Array task I searches part I (its subtrees below) into parts/part-I.*; `sbatch --array=I "
    << (dir / "parts.sbatch").string() << "` runs it again, then `sbatch " << (dir / "merge.sbatch").string()
    << "` merges again.\n";
  s << sbatch_lines({job_name(name), "0-" + std::to_string(parts.size() - 1) +
                                         (o.array_limit > 0 ? "%" + std::to_string(o.array_limit) : ""),
                     jobs, o.mem_per_job_mb * jobs, seconds, (dir / "logs" / "part-%a.log").string(), o.partition});
  s << "set -u\n"
    << "I=${SLURM_ARRAY_TASK_ID:?run this script with sbatch (an array task)}\n"
    << "PARTS=(\n";
  for (const auto& part : parts) s << "  " << shell_quoted(prefix_flags(part)) << "\n";
  s << ")\n"
    << "D=" << shell_quoted(dir.string()) << "\n"
    << "echo \"[$(date -u +%FT%TZ)] part $I/" << n << " on $(hostname), job ${SLURM_JOB_ID:-?}\"\n"
    << "# The subtree flags are digits and commas: split into words on purpose.\n"
    << "exec " << shell_quoted(o.binary) << " bnb \"$D/instance.json\" --options \"$D/options.json\" ${PARTS[$I]} "
    << "--certificate \"$D/parts/part-$I.certificate.json\" --out \"$D/parts/part-$I.result.json\"\n";
  return s.str();
}

std::string merge_script(const TreeOnSlurmOptions& o, const fs::path& dir, const std::string& name, int parts) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# multigoal bnb slurm: merges the " << parts << " parts of the tree of '" << name
    << "'; the exit code (0: proven, 3: open parts left) goes to merge.exit.\n";
  s << sbatch_lines({job_name(name) + "-merge", "", 1, 2048, 1800, (dir / "logs" / "merge.log").string(), o.partition});
  s << "set -u\n"
    << "D=" << shell_quoted(dir.string()) << "\n"
    << "echo \"[$(date -u +%FT%TZ)] merge on $(hostname), job ${SLURM_JOB_ID:-?}\"\n"
    << shell_quoted(o.binary) << " bnb merge \"$D\"\n"
    << exit_code_to_merge_exit();
  return s.str();
}

void write_json(const fs::path& path, const json& j) { write_file_atomically(path.string(), j.dump(1) + "\n"); }

}  // namespace

const OptionTable<TreeOnSlurmOptions>& tree_on_slurm_option_table() {
  using namespace option_range;
  using O = TreeOnSlurmOptions;
  static const OptionTable<O> table =
      OptionTable<O>()
          .number("parts", "--parts", &O::parts, closed(1, 1000), "Array tasks the tree is split into")
          .number("ramp_up_open", "--ramp-up-open", &O::ramp_up_open, closed(1, 1e6),
                  "Open nodes at which the ramp-up stops", "4 per part")
          .number("ramp_up_time_s", "--ramp-up-time", &O::ramp_up_time_s, above(0),
                  "Wall-clock limit of the ramp-up, run here [s]")
          .number("array_limit", "--array-limit", &O::array_limit, at_least(1), "Array tasks running at once",
                  "no limit")
          .text("partition", "--partition", &O::partition, "Slurm partition (default: the cluster's)")
          .number("mem_per_job_mb", "--mem-per-job", &O::mem_per_job_mb, at_least(64),
                  "MiB per worker process of a part (--mem = --jobs x this)")
          .number("startup_s", "--startup", &O::startup_s, at_least(0),
                  "Seconds added to each part's time limit in its Slurm --time")
          .flag("submit", "--submit", &O::submit, "Submit the array and the merge with sbatch")
          .flag("wait", "--wait", &O::wait, "With --submit: wait until the merge job has ended; exit with its code")
          .number("poll_s", "", &O::poll_s, above(0), "Seconds between two looks at the queue while waiting")
          .text("continue_from", "--continue", &O::continue_from,
                "A bnb slurm folder whose merge left open leaves: search those as the parts (no ramp-up)");
  return table;
}

void TreeOnSlurmOptions::validate(const BranchAndBoundOptions& tree) const {
  check_slurm_request(out_dir, binary, partition, submit, wait, kWho);
  tree_on_slurm_option_table().validate(*this);
  if (tree.time_limit_s <= 0) throw InputError("--time-limit: each part needs one (it sets the array's --time)");
  if (tree.bound != BranchAndBoundOptions::Bound::Subset)
    throw InputError("bnb slurm needs --bound subset (the parts' proofs are merged as certificates)");
  if (tree.restriction_size > 0)
    throw InputError("bnb slurm cannot nest the restricted tree's proof in its certificates: drop --restriction-size");
  if (!tree.subtrees.empty()) throw InputError("bnb slurm splits the whole tree: drop --subtree");
  if (!tree.incumbent_file.empty()) throw InputError("bnb slurm shares DIR/incumbent.json: drop --incumbent-file");
  if (tree.open_limit > 0) throw InputError("bnb slurm sets the ramp-up's open limit (--ramp-up-open): drop --open-limit");
  std::error_code ec;
  if (!continue_from.empty() && !fs::exists(fs::path(continue_from) / "certificate.json", ec))
    throw InputError("--continue: '" + continue_from + "' has no certificate.json (run bnb merge on it first)");
  if (fs::exists(out_dir, ec) && !(fs::is_directory(out_dir, ec) && fs::is_empty(out_dir, ec)))
    throw InputError("--out: '" + out_dir + "' exists and is not an empty folder (a tree's parts never mix with "
                     "another's): use another --out");
}

TreeOnSlurmOutcome run_tree_on_slurm(const Instance& instance, const BranchAndBoundOptions& tree,
                                     const TreeOnSlurmOptions& o, const std::function<void(const std::string&)>& log) {
  tree.validate(instance);
  o.validate(tree);
  auto say = [&log](const std::string& line) {
    if (log) log(line);
  };
  // A continued tree's certificate is checked before anything is written.
  TreeCertificate ramp_certificate;
  json earlier = {{"cpu_time_s", 0.0}, {"nodes_so_far", 0}};
  const fs::path from = o.continue_from.empty() ? fs::path() : fs::absolute(o.continue_from).lexically_normal();
  if (!o.continue_from.empty()) {
    ramp_certificate = load_certificate((from / "certificate.json").string());
    if (instance_fingerprint(ramp_certificate.instance) != instance_fingerprint(instance))
      throw InputError("--continue: '" + from.string() + "' holds the tree of another instance ('" +
                       ramp_certificate.instance.name + "')");
    if (!ramp_certificate.subtrees.empty())
      throw InputError("--continue: '" + from.string() + "/certificate.json' covers parts of a tree only");
    if (ramp_certificate.segments != tree.setup.segments ||
        ramp_certificate.min_phase_duration != tree.setup.min_phase_duration ||
        ramp_certificate.mesh_tolerance != tree.mesh.tolerance || ramp_certificate.prune_tolerance != tree.prune_tolerance)
      throw InputError("--continue: '" + from.string() + "' was searched with other --segments, --min-phase, "
                       "--mesh-tol or --prune-tol than given here");
    const json before = read_json_file((from / "merge.json").string(), "earlier merge");
    const json& t = before.at("tree");
    earlier = {{"cpu_time_s", t.value("cpu_time_s", 0.0)}, {"nodes_so_far", t.value("nodes_so_far", 0L)},
               {"from", from.string()}};
  }
  const fs::path dir = fs::absolute(o.out_dir).lexically_normal();
  std::error_code ec;
  for (const char* sub : {"parts", "logs"}) {
    fs::create_directories(dir / sub, ec);
    if (ec) throw InputError("--out: cannot create '" + (dir / sub).string() + "': " + ec.message());
  }
  const std::string incumbent_path = (dir / "incumbent.json").string();
  write_json(dir / "instance.json", instance_to_json(instance));

  BranchAndBoundOptions ramp = tree;
  ramp.time_limit_s = o.ramp_up_time_s;
  ramp.open_limit = o.ramp_up_open > 0 ? o.ramp_up_open : 4L * o.parts;
  ramp.incumbent_file = incumbent_path;
  TreeOnSlurmOutcome out;
  out.dir = dir.string();
  if (o.continue_from.empty()) {
    // The ramp-up: the tree options, its own limits, and the shared incumbent from the start.
    say("ramp-up: until " + std::to_string(ramp.open_limit) + " nodes are open, at most " +
        format_number(ramp.time_limit_s, 4) + " s");
    out.ramp_up = run_branch_and_bound(instance, ramp, [&](const std::string& line) { say("ramp-up: " + line); },
                                       StopToken::signals(), &ramp_certificate);
    write_json(dir / "ramp-up.result.json", result_to_json(out.ramp_up));
    write_json(dir / "ramp-up.certificate.json", certificate_to_json(ramp_certificate));
    if (StopToken::signals().stop_requested())
      throw InputError(std::string(kWho) + ": interrupted during the ramp-up; nothing submitted (" + dir.string() +
                       " holds its certificate)");
  } else {
    if (!ramp_certificate.incumbent_order.empty())
      offer_shared_incumbent(incumbent_path, instance, {ramp_certificate.incumbent_order, ramp_certificate.incumbent_energy});
    if (const auto s = read_shared_incumbent((from / "incumbent.json").string(), instance))
      offer_shared_incumbent(incumbent_path, instance, *s);
    write_json(dir / "ramp-up.certificate.json", certificate_to_json(ramp_certificate));
    say("continuing " + from.string() + ": its open leaves are the parts");
  }

  // Open leaves by bound, dealt out in turn: each part gets some of the hardest.
  std::vector<const CertificateNode*> open;
  for (const CertificateNode& leaf : ramp_certificate.nodes)
    if (!leaf.closed) open.push_back(&leaf);
  std::stable_sort(open.begin(), open.end(),
                   [](const CertificateNode* a, const CertificateNode* b) { return a->bound < b->bound; });
  const int parts = std::min<int>(o.parts, static_cast<int>(open.size()));
  std::vector<std::vector<Ids>> subtrees(parts);
  for (std::size_t i = 0; i < open.size(); ++i) subtrees[i % parts].push_back(open[i]->prefix);
  out.parts = parts;

  BranchAndBoundOptions part = tree;
  part.incumbent = BranchAndBoundOptions::IncumbentSource::None;  // the ramp-up's is in the file
  part.incumbent_file = incumbent_path;
  json part_options = part.to_json();
  part_options.erase("subtrees");
  const int jobs = resolve_jobs(tree.jobs);
  const double seconds = tree.time_limit_s + kPartOverrun_s + o.startup_s;
  json parts_json = json::array();
  for (const auto& s : subtrees) parts_json.push_back(s);
  write_json(dir / "tree.json", {{"tree", "multigoal bnb slurm"},
                                 {"instance", instance.name},
                                 {"instance_fingerprint", instance_fingerprint(instance)},
                                 {"parts", parts_json},
                                 {"part_time_limit_s", tree.time_limit_s},
                                 {"jobs_per_part", jobs},
                                 {"slurm_time", slurm_time(seconds)},
                                 {"ramp_up_open_limit", ramp.open_limit},
                                 {"earlier", earlier},
                                 {"binary", o.binary}});
  if (parts == 0) {
    say(o.continue_from.empty() ? "the ramp-up closed the tree: no parts to submit"
                                : "no open leaf is left: nothing to submit");
    const TreeDirMerge m = merge_tree_dir(dir.string());
    out.merge_exit_code = m.merge.proven ? 0 : 3;
    return out;
  }
  write_json(dir / "options.json", part_options);
  write_file_atomically((dir / "parts.sbatch").string(), parts_script(o, dir, instance.name, subtrees, jobs, seconds));
  write_file_atomically((dir / "merge.sbatch").string(), merge_script(o, dir, instance.name, parts));
  say("wrote " + (dir / "parts.sbatch").string() + " (" + std::to_string(parts) + " parts of " +
      std::to_string(open.size()) + " open nodes, " + slurm_time(seconds) + " and " +
      std::to_string(o.mem_per_job_mb * jobs) + " MiB each) and " + (dir / "merge.sbatch").string());
  if (!o.submit) return out;

  out.array_job = submit_job({"sbatch", "--parsable", (dir / "parts.sbatch").string()}, kWho);
  out.merge_job =
      submit_job({"sbatch", "--parsable", "--dependency=afterany:" + out.array_job, (dir / "merge.sbatch").string()},
                 kWho);
  write_json(dir / "jobs.json", {{"array_job", out.array_job}, {"merge_job", out.merge_job}});
  say("submitted: array job " + out.array_job + ", merge job " + out.merge_job + " (afterany)");
  if (!o.wait) return out;
  wait_for_job(out.merge_job, o.poll_s, kWho, {out.array_job, out.merge_job}, say);
  std::ifstream in(dir / "merge.exit");
  if (!(in >> out.merge_exit_code))
    throw InputError(std::string(kWho) + ": merge job " + out.merge_job + " ended without writing " +
                     (dir / "merge.exit").string() + " (see " + (dir / "logs" / "merge.log").string() + ")");
  return out;
}

TreeDirMerge merge_tree_dir(const std::string& dir_text) {
  const fs::path dir = fs::absolute(dir_text).lexically_normal();
  const json t = read_json_file((dir / "tree.json").string(), "bnb slurm folder");
  if (t.value("tree", "") != "multigoal bnb slurm")
    throw InputError("'" + (dir / "tree.json").string() + "' is not a bnb slurm folder's tree.json");
  const TreeCertificate ramp_up = load_certificate((dir / "ramp-up.certificate.json").string());
  if (instance_fingerprint(ramp_up.instance) != t.value("instance_fingerprint", ""))
    throw InputError("'" + dir.string() + "': the ramp-up's certificate is of another instance than tree.json's");
  const int n = static_cast<int>(ramp_up.instance.waypoints.size());

  std::vector<TreeCertificate> certificates(t.at("parts").size());
  std::vector<TreeMergePart> parts;
  json part_records = json::array();
  double cpu_s = 0.0;
  long tree_nodes = 0;
  const double jobs = t.value("jobs_per_part", 1);
  if (t.contains("earlier")) {  // a run continued: what its earlier rounds spent
    cpu_s += t["earlier"].value("cpu_time_s", 0.0);
    tree_nodes += t["earlier"].value("nodes_so_far", 0L);
  }
  if (fs::exists(dir / "ramp-up.result.json")) {
    const Result r = load_result((dir / "ramp-up.result.json").string());
    cpu_s += r.wall_time_s * jobs;
    tree_nodes += tree_nodes_of(r);
  }
  for (std::size_t i = 0; i < certificates.size(); ++i) {
    TreeMergePart p;
    p.subtrees = t["parts"][i].get<std::vector<Ids>>();
    const std::string stem = "part-" + std::to_string(i);
    const fs::path cert = dir / "parts" / (stem + ".certificate.json");
    const fs::path result = dir / "parts" / (stem + ".result.json");
    json record = {{"part", i}, {"subtrees", p.subtrees.size()}};
    if (fs::exists(cert)) {
      certificates[i] = load_certificate(cert.string());
      p.certificate = &certificates[i];
      record["state"] = "merged";
      if (fs::exists(result)) {
        const Result r = load_result(result.string());
        record["search_outcome"] = r.search ? to_string(*r.search) : "-";
        const auto* tree = report_as<TreeSearchReport>(r);
        record["nodes"] = tree && tree->nodes ? *tree->nodes : 0L;
        record["wall_time_s"] = r.wall_time_s;
        cpu_s += r.wall_time_s * jobs;
        // Its subtrees are nodes of the ramp-up's tree already.
        tree_nodes += tree_nodes_of(r) - static_cast<long>(p.subtrees.size());
      }
    } else {
      record["state"] = "missing";
      record["log"] = (dir / "logs" / (stem + ".log")).string();
    }
    parts.push_back(std::move(p));
    part_records.push_back(std::move(record));
  }
  std::vector<std::pair<Ids, double>> others;
  if (const auto s = read_shared_incumbent((dir / "incumbent.json").string(), ramp_up.instance))
    others.emplace_back(s->order, s->energy);

  TreeDirMerge out;
  out.merge = merge_tree_parts(ramp_up, parts, others);
  for (std::size_t i = 0; i < part_records.size(); ++i) part_records[i]["open_leaves"] = out.merge.open_leaves_by_part[i];
  double covered = 0.0;
  long closed = 0, open_leaves = 0;
  for (const CertificateNode& leaf : out.merge.certificate.nodes) {
    if (leaf.closed) covered += prefix_probability(leaf.prefix.size(), n), ++closed;
    else ++open_leaves;
  }
  const TreeCertificate& c = out.merge.certificate;
  out.summary = {{"instance", c.instance.name},
                 {"proven", out.merge.proven},
                 {"incumbent", {{"order", c.incumbent_order}, {"energy", finite_or_null(c.incumbent_energy)}}},
                 {"lower_bound", finite_or_null(c.lower_bound)},
                 {"gap", finite_or_null(out.merge.gap)},
                 {"leaves", {{"closed", closed}, {"open", open_leaves}}},
                 {"open_leaves_ramp_up", out.merge.open_leaves_ramp_up},
                 {"missing_parts", out.merge.missing_parts},
                 {"parts", part_records},
                 {"tree", {{"nodes_so_far", tree_nodes},
                           {"covered", covered},
                           {"projected_nodes", covered > 0 ? json(tree_nodes / covered) : json(nullptr)},
                           {"cpu_time_s", cpu_s},
                           {"projected_cpu_time_s", covered > 0 ? json(cpu_s / covered) : json(nullptr)}}}};
  out.certificate_path = (dir / "certificate.json").string();
  out.summary_path = (dir / "merge.json").string();
  write_file_atomically(out.certificate_path, certificate_to_json(c).dump() + "\n");
  write_json(out.summary_path, out.summary);
  return out;
}

}  // namespace multigoal
