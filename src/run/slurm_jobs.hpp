#pragma once
// What a program needs to hand work to Slurm and wait for it: run a command and read what
// it prints, submit a batch script, ask whether a job is still in the queue. Used by
// `bench slurm` (a suite as a job array) and `bnb slurm` (a tree in parts).

#include <functional>
#include <string>
#include <vector>

namespace multigoal {

struct CommandRun {
  int exit_code = 0;
  std::string output;  // stdout and stderr together, trailing blanks removed
};

// Runs argv (no shell) and collects what it prints.
CommandRun run_command(const std::vector<std::string>& argv);

// `sbatch --parsable ...`: the job id it prints ("ID" or "ID;CLUSTER"). Throws InputError
// beginning with `who` when sbatch fails or prints no id.
std::string submit_job(const std::vector<std::string>& argv, const std::string& who);

// true while squeue still lists the job (pending, running, completing, ...). A squeue that
// fails for another reason than an unknown job (the controller restarting) is asked again,
// up to `failures_left` times in a row; then InputError beginning with `who`.
bool job_listed(const std::string& id, int& failures_left, const std::string& who);

// Waits until squeue no longer lists the job, saying so every minute through `progress`;
// throws InputError beginning with `who` on SIGINT/SIGTERM (the jobs go on).
void wait_for_job(const std::string& id, double poll_s, const std::string& who,
                  const std::vector<std::string>& cancel_ids,
                  const std::function<void(const std::string&)>& progress);

// What a batch script asks of Slurm: its #SBATCH lines.
struct SbatchRequest {
  std::string name;          // --job-name
  std::string array;         // --array, e.g. "0-7%2"; empty: one job
  int cpus = 1;              // --cpus-per-task (one task)
  int mem_mb = 1024;         // --mem
  double time_s = 1800;      // --time, rounded up to whole minutes
  std::string output;        // --output (appended to)
  std::string partition;     // empty: the cluster's default
  bool exclusive = false;
};
std::string sbatch_lines(const SbatchRequest& request);

// The end of a merge script: the exit code of the command before it goes to
// "$D/merge.exit" (written atomically; D a variable of the script), and is the script's.
std::string exit_code_to_merge_exit();

// Throws InputError unless the folder the scripts go to can be named in #SBATCH lines (no
// space or quote in its path), `binary` is an absolute executable, `partition` is a name
// and `wait` comes with `submit`. `who` begins the binary's message.
void check_slurm_request(const std::string& out_dir, const std::string& binary, const std::string& partition,
                         bool submit, bool wait, const std::string& who);

// "D-HH:MM:SS" (whole minutes, rounded up), Slurm's --time format.
std::string slurm_time(double seconds);

// A word for a POSIX shell: single-quoted.
std::string shell_quoted(const std::string& s);

}  // namespace multigoal
