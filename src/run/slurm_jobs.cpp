#include "run/slurm_jobs.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "base/input_error.hpp"
#include "base/run_control.hpp"

namespace multigoal {

std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

CommandRun run_command(const std::vector<std::string>& argv) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::close(fds[0]);
    ::close(fds[1]);
    ::execvp(args[0], args.data());
    const std::string msg = "cannot run " + argv[0] + ": " + std::strerror(errno) + "\n";
    (void)!::write(2, msg.c_str(), msg.size());
    ::_exit(127);
  }
  ::close(fds[1]);
  CommandRun r;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    r.output.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  while (!r.output.empty() && (r.output.back() == '\n' || r.output.back() == ' ')) r.output.pop_back();
  return r;
}

std::string submit_job(const std::vector<std::string>& argv, const std::string& who) {
  const CommandRun r = run_command(argv);
  const std::string id = r.output.substr(0, r.output.find(';'));
  if (r.exit_code != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw InputError(who + ": " + argv[0] + " failed (exit code " + std::to_string(r.exit_code) + "): " + r.output);
  return id;
}

bool job_listed(const std::string& id, int& failures_left, const std::string& who) {
  const CommandRun r = run_command({"squeue", "-h", "-j", id, "-o", "%T"});
  if (r.exit_code != 0) {
    if (r.output.find("Invalid job id") != std::string::npos) return false;
    if (--failures_left <= 0) throw InputError(who + ": squeue keeps failing: " + r.output);
    return true;
  }
  failures_left = 30;
  std::istringstream in(r.output);
  for (std::string state; in >> state;)
    if (state == "PENDING" || state == "RUNNING" || state == "CONFIGURING" || state == "COMPLETING" ||
        state == "SUSPENDED" || state == "REQUEUED" || state == "RESIZING")
      return true;
  return false;
}

void wait_for_job(const std::string& id, double poll_s, const std::string& who,
                  const std::vector<std::string>& cancel_ids,
                  const std::function<void(const std::string&)>& progress) {
  const auto began = std::chrono::steady_clock::now();
  double said_at = 0.0;
  int squeue_failures_left = 30;
  while (job_listed(id, squeue_failures_left, who)) {
    if (StopToken::signals().stop_requested()) {
      std::string ids;
      for (const std::string& c : cancel_ids) ids += " " + c;
      throw InputError(who + ": interrupted while waiting; the jobs go on (scancel" + ids + " stops them)");
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
    if (waited - said_at >= 60) {
      said_at = waited;
      if (progress) progress("waiting for job " + id + ": " + std::to_string(static_cast<int>(waited)) + " s");
    }
  }
}

std::string sbatch_lines(const SbatchRequest& r) {
  std::ostringstream s;
  s << "#SBATCH --job-name=" << r.name << "\n";
  if (!r.array.empty()) s << "#SBATCH --array=" << r.array << "\n";
  s << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << r.cpus << "\n"
    << "#SBATCH --mem=" << r.mem_mb << "M\n"
    << "#SBATCH --time=" << slurm_time(r.time_s) << "\n"
    << "#SBATCH --output=" << r.output << "\n"
    << "#SBATCH --open-mode=append\n";
  if (!r.partition.empty()) s << "#SBATCH --partition=" << r.partition << "\n";
  if (r.exclusive) s << "#SBATCH --exclusive\n";
  return s.str();
}

std::string exit_code_to_merge_exit() {
  return "code=$?\n"
         "echo \"$code\" > \"$D/merge.exit.tmp\" && mv \"$D/merge.exit.tmp\" \"$D/merge.exit\"\n"
         "exit \"$code\"\n";
}

void check_slurm_request(const std::string& out_dir, const std::string& binary, const std::string& partition,
                         bool submit, bool wait, const std::string& who) {
  namespace fs = std::filesystem;
  if (out_dir.empty()) throw InputError("--out: no folder given");
  // #SBATCH lines name files in the folder unquoted.
  if (fs::absolute(out_dir).string().find_first_of(" \t\n'\"") != std::string::npos)
    throw InputError("--out: '" + out_dir + "' has a space or quote in its path, which #SBATCH lines cannot hold");
  if (binary.empty() || !fs::path(binary).is_absolute() || ::access(binary.c_str(), X_OK) != 0)
    throw InputError(who + ": cannot execute the multigoal binary '" + binary + "'");
  if (wait && !submit) throw InputError("wait (--wait) needs --submit");
  if (partition.find_first_of(" \n'\"$`") != std::string::npos)
    throw InputError("partition (--partition): '" + partition + "' is not a partition name");
}

std::string slurm_time(double seconds) {
  const long minutes = std::max(1L, static_cast<long>(std::ceil(seconds / 60.0)));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld-%02ld:%02ld:00", minutes / 1440, (minutes / 60) % 24, minutes % 60);
  return buf;
}

}  // namespace multigoal
