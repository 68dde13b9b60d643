#pragma once
// The benchmark runner's child processes: each task runs the multigoal binary in a child
// of its own, with its stderr in a file, killed if the runner dies.

#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/types.h>

namespace multigoal {

// Starts argv[0] with `argv`, stdin and stdout on /dev/null, stderr into `stderr_path`;
// the child gets SIGTERM when the runner dies. Throws std::runtime_error when it cannot fork.
pid_t spawn_child(const std::vector<std::string>& argv, const std::string& stderr_path);

// The last lines of a child's stderr: enough to say why it failed, small enough for a row.
std::string stderr_tail(const std::string& path);

// "exit code N", or "killed by signal N" for a shell-style code above 128.
std::string exit_text(int code);

// User and system time of a child and of every descendant it waited for (Linux's wait4
// counts those in), so a method's worker processes count too.
double cpu_seconds(const struct rusage& u);

}  // namespace multigoal
