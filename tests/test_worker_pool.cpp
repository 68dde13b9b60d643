// The worker pool (src/run/worker_pool.hpp): tasks run in forked child processes and come
// back matched to their tickets; a crash, an overrun or an exception in the handler fails
// only its own task, the worker is replaced and the pool goes on; queued work can be
// cancelled; large replies arrive intact; a dead worker does not take the parent down.
//
// The handlers run in the children (forks of this test process), so they only compute
// and return JSON; every check is made in the parent.

#include <signal.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>

#include "run/task_runner.hpp"
#include "run/worker_pool.hpp"
#include "solve/fixed_order_solver.hpp"  // monotonic_seconds

namespace multigoal {
namespace {

using nlohmann::json;

double seconds_since(std::chrono::steady_clock::time_point began) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// A crashing child must not leave a core file behind (or spend time writing one).
void no_core_dump() {
  rlimit none{0, 0};
  ::setrlimit(RLIMIT_CORE, &none);
}

// {"x": n, ...} -> {"square": n * n, "pid": getpid()}; options in the task:
// "abort": std::abort(), "segv": raise(SIGSEGV), "sleep": seconds, "throw": message,
// "big": a reply string of that many bytes.
json handler(const json& task) {
  if (task.value("abort", false)) {
    no_core_dump();
    std::abort();
  }
  if (task.value("segv", false)) {
    no_core_dump();
    ::raise(SIGSEGV);
  }
  if (task.value("sigkill", false)) ::raise(SIGKILL);
  if (task.contains("exit")) ::_exit(task["exit"].get<int>());  // no reply at all
  if (task.contains("sleep")) sleep_s(task["sleep"].get<double>());
  if (task.contains("throw")) throw std::runtime_error(task["throw"].get<std::string>());
  json reply = {{"pid", static_cast<long>(::getpid())}};
  if (task.contains("x")) {
    const long x = task["x"].get<long>();
    reply["square"] = x * x;
  }
  if (task.contains("big")) {
    const std::size_t n = task["big"].get<std::size_t>();
    std::string s(n, 'a');
    for (std::size_t i = 0; i < n; ++i) s[i] = static_cast<char>('a' + (i * 7919) % 26);
    reply["big"] = std::move(s);
  }
  return reply;
}

std::vector<json> squares_tasks(int n) {
  std::vector<json> tasks;
  for (int i = 0; i < n; ++i) tasks.push_back({{"x", i}});
  return tasks;
}

// Every outcome ok, in task order, with the right square and ticket.
void expect_squares(const std::vector<WorkerPool::Outcome>& outcomes, const std::vector<json>& tasks,
                    const std::vector<int>* tickets = nullptr) {
  ASSERT_EQ(outcomes.size(), tasks.size());
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const auto& o = outcomes[i];
    ASSERT_TRUE(o.ok) << "task " << i << ": " << o.failure;
    const long x = tasks[i]["x"].get<long>();
    EXPECT_EQ(o.reply.value("square", -1L), x * x) << "task " << i;
    if (tickets) {
      EXPECT_EQ(o.ticket, (*tickets)[i]) << "task " << i;
    }
    EXPECT_GE(o.wall_time_s, 0.0);
  }
}

// ---------------------------------------------------------------------------------------

TEST(WorkerPool, RejectsNoWorkers) { EXPECT_THROW(WorkerPool(0, handler), std::invalid_argument); }

TEST(WorkerPool, RunAllReturnsRepliesInTaskOrder) {
  for (int workers : {1, 3}) {
    SCOPED_TRACE("workers = " + std::to_string(workers));
    WorkerPool pool(workers, handler);
    EXPECT_EQ(pool.workers(), workers);
    const std::vector<json> tasks = squares_tasks(40);
    std::vector<int> seen;
    const auto outcomes = pool.run_all(tasks, 0.0, [&](const WorkerPool::Outcome& o) { seen.push_back(o.ticket); });
    expect_squares(outcomes, tasks);
    EXPECT_EQ(seen.size(), tasks.size());  // on_done saw every outcome once
    EXPECT_EQ(std::set<int>(seen.begin(), seen.end()).size(), tasks.size());
    for (std::size_t i = 0; i < outcomes.size(); ++i)
      EXPECT_EQ(outcomes[i].ticket, outcomes[0].ticket + static_cast<int>(i));
    std::set<long> pids;
    for (const auto& o : outcomes) pids.insert(o.reply["pid"].get<long>());
    EXPECT_EQ(pids.count(static_cast<long>(::getpid())), 0u) << "a task ran in the parent";
    EXPECT_LE(pids.size(), static_cast<std::size_t>(workers));
    EXPECT_EQ(pool.running(), 0);
    EXPECT_EQ(pool.queued(), 0);
    // A second batch on the same pool: tickets go on, the answers stay matched.
    const auto again = pool.run_all(tasks, 0.0);
    expect_squares(again, tasks);
    EXPECT_EQ(again[0].ticket, outcomes.back().ticket + 1);
  }
}

TEST(WorkerPool, ThreeWorkersShareTheWork) {
  WorkerPool pool(3, handler);
  std::vector<json> tasks;
  for (int i = 0; i < 9; ++i) tasks.push_back({{"x", i}, {"sleep", 0.05}});
  const auto began = std::chrono::steady_clock::now();
  const auto outcomes = pool.run_all(tasks, 0.0);
  const double wall = seconds_since(began);
  expect_squares(outcomes, tasks);
  std::set<long> pids;
  for (const auto& o : outcomes) pids.insert(o.reply["pid"].get<long>());
  EXPECT_EQ(pids.size(), 3u) << "9 tasks of 50 ms on 3 workers should reach every worker";
  EXPECT_LT(wall, 0.45 * 3) << "serial would be 0.45 s";  // generous: a shared machine
}

TEST(WorkerPool, SubmitAndWaitAnyMatchTickets) {
  WorkerPool pool(3, handler);
  std::vector<int> tickets;
  for (int i = 0; i < 12; ++i) tickets.push_back(pool.submit({{"x", 100 + i}, {"sleep", 0.01 * (i % 4)}}, 0.0));
  for (int i = 0; i < 12; ++i) EXPECT_EQ(tickets[i], tickets[0] + i);
  int got = 0;
  while (auto o = pool.wait_any(-1.0)) {
    ASSERT_TRUE(o->ok) << o->failure;
    const int i = o->ticket - tickets[0];
    ASSERT_GE(i, 0);
    ASSERT_LT(i, 12);
    EXPECT_EQ(o->reply["square"].get<long>(), (100L + i) * (100L + i));
    ++got;
  }
  EXPECT_EQ(got, 12);
  EXPECT_FALSE(pool.wait_any(-1.0).has_value()) << "no work left: nothing, at once";
}

TEST(WorkerPool, WaitAnyTimesOut) {
  WorkerPool pool(1, handler);
  pool.submit({{"x", 3}, {"sleep", 0.5}}, 0.0);
  const auto began = std::chrono::steady_clock::now();
  EXPECT_FALSE(pool.wait_any(0.05).has_value());
  EXPECT_LT(seconds_since(began), 0.4);
  EXPECT_EQ(pool.running(), 1);
  const auto o = pool.wait_any(-1.0);
  ASSERT_TRUE(o.has_value());
  EXPECT_TRUE(o->ok) << o->failure;
  EXPECT_EQ(o->reply["square"].get<long>(), 9);
}

void crash_test(bool segv, int signal_number) {
  for (int workers : {1, 3}) {
    SCOPED_TRACE("workers = " + std::to_string(workers));
    WorkerPool pool(workers, handler);
    std::vector<json> tasks = squares_tasks(10);
    tasks[4][segv ? "segv" : "abort"] = true;
    const auto outcomes = pool.run_all(tasks, 0.0);
    ASSERT_EQ(outcomes.size(), tasks.size());
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      if (i == 4) continue;
      EXPECT_TRUE(outcomes[i].ok) << "task " << i << ": " << outcomes[i].failure;
      EXPECT_EQ(outcomes[i].reply.value("square", -1L), static_cast<long>(i * i));
    }
    const auto& bad = outcomes[4];
    EXPECT_FALSE(bad.ok);
    EXPECT_TRUE(bad.reply.is_null());
    EXPECT_NE(bad.failure.find("signal " + std::to_string(signal_number)), std::string::npos) << bad.failure;
    EXPECT_NE(bad.failure.find(strsignal(signal_number)), std::string::npos) << bad.failure;
    // The dead worker was replaced: the pool has its full strength and still works.
    EXPECT_EQ(pool.workers(), workers);
    EXPECT_EQ(pool.running(), 0);
    const std::vector<json> more = squares_tasks(2 * workers + 1);
    expect_squares(pool.run_all(more, 0.0), more);
  }
}

TEST(WorkerPool, AbortInHandlerFailsOnlyItsTask) { crash_test(false, SIGABRT); }
TEST(WorkerPool, SegfaultInHandlerFailsOnlyItsTask) { crash_test(true, SIGSEGV); }

TEST(WorkerPool, CrashedWorkerIsReplacedByANewProcess) {
  WorkerPool pool(1, handler);
  const auto before = pool.run_all({{{"x", 1}}}, 0.0);
  ASSERT_TRUE(before[0].ok);
  const auto crash = pool.run_all({{{"abort", true}}}, 0.0);
  EXPECT_FALSE(crash[0].ok);
  const auto after = pool.run_all({{{"x", 2}}}, 0.0);
  ASSERT_TRUE(after[0].ok) << after[0].failure;
  EXPECT_NE(before[0].reply["pid"], after[0].reply["pid"]);
}

TEST(WorkerPool, OverrunningTaskIsKilledAtItsBudget) {
  for (int workers : {1, 3}) {
    SCOPED_TRACE("workers = " + std::to_string(workers));
    WorkerPool pool(workers, handler);
    std::vector<json> tasks = squares_tasks(6);
    tasks[2]["sleep"] = 5.0;
    const auto began = std::chrono::steady_clock::now();
    const auto outcomes = pool.run_all(tasks, 0.3);
    const double wall = seconds_since(began);
    ASSERT_EQ(outcomes.size(), tasks.size());
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      if (i == 2) continue;
      EXPECT_TRUE(outcomes[i].ok) << "task " << i << ": " << outcomes[i].failure;
      EXPECT_EQ(outcomes[i].reply.value("square", -1L), static_cast<long>(i * i));
    }
    EXPECT_FALSE(outcomes[2].ok);
    EXPECT_NE(outcomes[2].failure.find("overran"), std::string::npos) << outcomes[2].failure;
    EXPECT_GE(outcomes[2].wall_time_s, 0.3 - 1e-3);
    EXPECT_LT(outcomes[2].wall_time_s, 3.0);
    // A behaviour check of the kill (the sleep is 5 s), not a performance target.
    EXPECT_LT(wall, 3.0);
    std::printf("workers %d: overrun killed after %.3f s, run_all took %.3f s\n", workers, outcomes[2].wall_time_s,
                wall);
    const std::vector<json> more = squares_tasks(workers + 1);
    expect_squares(pool.run_all(more, 0.3), more);
  }
}

TEST(WorkerPool, ZeroBudgetMeansNoBudget) {
  WorkerPool pool(1, handler);
  const auto o = pool.run_all({{{"x", 5}, {"sleep", 0.4}}}, 0.0);
  ASSERT_TRUE(o[0].ok) << o[0].failure;
  EXPECT_GE(o[0].wall_time_s, 0.4 - 1e-3);
}

TEST(WorkerPool, HandlerExceptionIsAFailedOutcome) {
  WorkerPool pool(2, handler);
  std::vector<json> tasks = squares_tasks(5);
  tasks[1]["throw"] = "no good";
  const auto outcomes = pool.run_all(tasks, 0.0);
  ASSERT_EQ(outcomes.size(), 5u);
  EXPECT_FALSE(outcomes[1].ok);
  EXPECT_NE(outcomes[1].failure.find("handler error"), std::string::npos) << outcomes[1].failure;
  EXPECT_NE(outcomes[1].failure.find("no good"), std::string::npos) << outcomes[1].failure;
  for (int i : {0, 2, 3, 4}) EXPECT_TRUE(outcomes[i].ok) << i << ": " << outcomes[i].failure;
  // An exception does not cost the worker: the same processes do the next batch.
  std::set<long> pids_before;
  for (int i : {0, 2, 3, 4}) pids_before.insert(outcomes[i].reply["pid"].get<long>());
  const std::vector<json> more = squares_tasks(6);
  const auto again = pool.run_all(more, 0.0);
  expect_squares(again, more);
  std::set<long> pids = pids_before;
  for (const auto& o : again) pids.insert(o.reply["pid"].get<long>());
  EXPECT_LE(pids.size(), 2u) << "a worker was replaced after an exception";
}

TEST(WorkerPool, CancelQueuedDropsUnstartedTasks) {
  WorkerPool pool(1, handler);
  std::vector<int> tickets;
  for (int i = 0; i < 5; ++i) tickets.push_back(pool.submit({{"x", i}, {"sleep", 0.2}}, 0.0));
  EXPECT_EQ(pool.running(), 1);
  EXPECT_EQ(pool.queued(), 4);
  EXPECT_EQ(pool.cancel_queued(), 4);
  EXPECT_EQ(pool.queued(), 0);
  std::vector<WorkerPool::Outcome> back;
  while (auto o = pool.wait_any(-1.0)) back.push_back(std::move(*o));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_TRUE(back[0].ok) << back[0].failure;
  EXPECT_EQ(back[0].ticket, tickets[0]);
  EXPECT_EQ(pool.cancel_queued(), 0);
}

TEST(WorkerPool, RunAllReportsCancelledTasksAsNotRun) {
  WorkerPool pool(1, handler);
  std::vector<json> tasks;
  for (int i = 0; i < 5; ++i) tasks.push_back({{"x", i}, {"sleep", 0.05}});
  int cancelled = -1;
  const auto outcomes = pool.run_all(tasks, 0.0, [&](const WorkerPool::Outcome&) {
    if (cancelled < 0) cancelled = pool.cancel_queued();
  });
  // The first task was done when on_done ran; the second had been dispatched already,
  // the last three were queued.
  EXPECT_EQ(cancelled, 3);
  ASSERT_EQ(outcomes.size(), 5u);
  int ok = 0;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    EXPECT_GE(outcomes[i].ticket, 0);
    if (outcomes[i].ok) {
      ++ok;
      EXPECT_EQ(outcomes[i].reply["square"].get<long>(), static_cast<long>(i * i));
    } else {
      EXPECT_NE(outcomes[i].failure.find("not run"), std::string::npos) << outcomes[i].failure;
    }
  }
  EXPECT_EQ(ok, 2);
  EXPECT_TRUE(outcomes[0].ok && outcomes[1].ok);
}

TEST(WorkerPool, LargeReplyArrivesIntact) {
  WorkerPool pool(2, handler);
  const std::size_t n = 5u << 20;  // 5 MiB, far beyond a pipe's buffer
  const auto outcomes = pool.run_all({{{"big", n}}, {{"x", 7}}, {{"big", n + 1}}}, 0.0);
  for (std::size_t k : {0u, 2u}) {
    ASSERT_TRUE(outcomes[k].ok) << outcomes[k].failure;
    const std::string& s = outcomes[k].reply["big"].get_ref<const std::string&>();
    const std::size_t want = k == 0 ? n : n + 1;
    ASSERT_EQ(s.size(), want);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < want; ++i) bad += s[i] != static_cast<char>('a' + (i * 7919) % 26);
    EXPECT_EQ(bad, 0u);
  }
  ASSERT_TRUE(outcomes[1].ok);
  EXPECT_EQ(outcomes[1].reply["square"].get<long>(), 49);
}

TEST(WorkerPool, LargeTaskArrivesIntact) {
  // The other direction: a 5 MiB task, echoed back by its length and a checksum.
  WorkerPool pool(1, [](const json& task) -> json {
    const std::string& s = task["blob"].get_ref<const std::string&>();
    unsigned long sum = 0;
    for (char c : s) sum = sum * 31 + static_cast<unsigned char>(c);
    return {{"size", s.size()}, {"sum", sum}};
  });
  std::string blob(5u << 20, '\0');
  for (std::size_t i = 0; i < blob.size(); ++i) blob[i] = static_cast<char>('A' + i % 23);
  unsigned long sum = 0;
  for (char c : blob) sum = sum * 31 + static_cast<unsigned char>(c);
  const auto o = pool.run_all({{{"blob", blob}}}, 0.0);
  ASSERT_TRUE(o[0].ok) << o[0].failure;
  EXPECT_EQ(o[0].reply["size"].get<std::size_t>(), blob.size());
  EXPECT_EQ(o[0].reply["sum"].get<unsigned long>(), sum);
}

// A worker that died while idle: the next task written to it hits a pipe without a
// reader. With SIGPIPE at its default action that would kill the parent; the pool must
// survive, report the task, replace the worker and go on. Run in a death-test child so
// that a SIGPIPE is reported as a test failure rather than killing the test binary.
TEST(WorkerPoolDeathTest, ParentSurvivesWritingToADeadWorker) {
  EXPECT_EXIT(
      {
        ::signal(SIGPIPE, SIG_DFL);
        int code = 0;
        {
          WorkerPool pool(1, handler);
          const auto first = pool.run_all({{{"x", 1}}}, 0.0);
          if (!first[0].ok) ::_exit(10);
          const pid_t pid = static_cast<pid_t>(first[0].reply["pid"].get<long>());
          ::kill(pid, SIGKILL);
          sleep_s(0.2);  // let it die; the pool reaps it
          const auto second = pool.run_all({{{"x", 2}}}, 0.0);  // written to the dead worker
          // Either the task is reported failed naming the signal, or the pool retried it
          // on the replacement worker; both keep the parent alive.
          std::fprintf(stderr, "second: ok=%d failure='%s'\n", second[0].ok, second[0].failure.c_str());
          if (!second[0].ok && second[0].failure.find("signal 9") == std::string::npos) code |= 1;
          const auto third = pool.run_all(squares_tasks(3), 0.0);
          for (const auto& o : third)
            if (!o.ok) code |= 2;
          if (third.size() != 3 || third[2].reply.value("square", -1L) != 4) code |= 4;
        }
        ::_exit(code);
      },
      ::testing::ExitedWithCode(0), "");
}

// A worker that dies in the middle of its task while the parent waits: reported with the
// signal, no SIGPIPE for the parent, and the pool continues.
TEST(WorkerPoolDeathTest, ParentSurvivesAWorkerKilledMidTask) {
  EXPECT_EXIT(
      {
        ::signal(SIGPIPE, SIG_DFL);
        int code = 0;
        {
          WorkerPool pool(2, [](const json& task) -> json {
            if (task.value("die", false)) ::raise(SIGKILL);
            return {{"square", task["x"].get<long>() * task["x"].get<long>()}};
          });
          std::vector<json> tasks = squares_tasks(6);
          tasks[3]["die"] = true;
          const auto outcomes = pool.run_all(tasks, 0.0);
          for (int i = 0; i < 6; ++i) {
            if (i == 3) {
              if (outcomes[i].ok || outcomes[i].failure.find("signal 9") == std::string::npos) code |= 1;
            } else if (!outcomes[i].ok || outcomes[i].reply["square"].get<long>() != i * i) {
              code |= 2;
            }
          }
        }
        ::_exit(code);
      },
      ::testing::ExitedWithCode(0), "");
}

// BUG (src/run/worker_pool.cpp:95, WorkerPool::spawn): fork() is called without flushing the
// parent's stdio buffers first, so each child inherits a copy of whatever the parent had
// written to stdout but not yet flushed, and the first child that flushes stdout writes
// it again. Ipopt does flush stdout at the end of every solve, even at print_level 0, so
// with stdout redirected to a file or a pipe (fully buffered) every line the parent
// printed since its last flush appears once more per worker (seen in test_multistart:
// a progress line printed between two run_multistart calls came out five times). The
// handler below flushes stdout as Ipopt does. Fix: std::fflush(nullptr) before ::fork()
// in spawn(). This test fails until then: the line is found 3 times instead of once.
TEST(WorkerPoolDeathTest, BufferedParentOutputIsNotRepeatedByWorkers) {
  const std::string path = ::testing::TempDir() + "worker_pool_stdout_" + std::to_string(::getpid()) + ".txt";
  EXPECT_EXIT(
      {
        if (!std::freopen(path.c_str(), "w", stdout)) ::_exit(20);  // a file: fully buffered
        std::printf("a line of the parent\n");
        {
          WorkerPool pool(2, [](const json& task) -> json {
            std::fflush(stdout);  // as Ipopt's journalist does after a solve
            return task;
          });
          pool.run_all(squares_tasks(4), 0.0);
        }
        std::fflush(stdout);
        ::_exit(0);
      },
      ::testing::ExitedWithCode(0), "");
  std::ifstream in(path);
  std::string line;
  int count = 0;
  while (std::getline(in, line)) count += line == "a line of the parent";
  in.close();
  std::remove(path.c_str());
  EXPECT_EQ(count, 1) << "the parent's unflushed output was written again by the workers";
}

// BUG (src/run/worker_pool.cpp:81-90, ~WorkerPool; cause in spawn(), lines 98-104): a
// child closes only the pipe ends of its own pool's other workers, so the workers of a
// pool created later inherit this pool's write ends (to_child). When the older pool is
// destroyed first, closing its to_child no longer gives its idle child EOF (a worker of
// the newer pool still holds a copy), and the destructor's waitpid() waits forever. The
// same happens to a pool whose worker was replaced while another pool was alive. The
// multi-start has one pool at a time, so it does not hit this today; two pools alive
// together (nested or overlapping runs) hang. Possible fixes: SIGKILL idle children in
// the destructor too, or close every inherited descriptor but the child's own two after
// fork(). This test fails until then (the alarm ends the hang: killed by SIGALRM).
TEST(WorkerPoolDeathTest, OlderPoolCanBeDestroyedWhileANewerOneLives) {
  EXPECT_EXIT(
      {
        ::alarm(3);
        auto older = std::make_unique<WorkerPool>(1, handler);
        auto newer = std::make_unique<WorkerPool>(1, handler);
        const bool ok = older->run_all(squares_tasks(2), 0.0)[1].ok && newer->run_all(squares_tasks(2), 0.0)[1].ok;
        older.reset();  // hangs here
        newer.reset();
        ::_exit(ok ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
}

// ---------------------------------------------------------------------------------------
// TaskRunner (src/run/task_runner.hpp): the loop over a pool that every search uses.

TEST(TaskRunner, EveryOutcomeReachesTheCallbackOnce) {
  WorkerPool pool(2, handler);
  TaskRunner runner(pool);
  std::vector<int> tickets;
  for (int i = 0; i < 7; ++i) tickets.push_back(runner.submit({{"x", i}}, 0.0));
  std::multiset<int> seen;
  long sum = 0;
  int ticks = 0;
  RunHooks hooks;
  hooks.on_outcome = [&](WorkerPool::Outcome& o) {
    EXPECT_TRUE(o.ok) << o.failure;
    seen.insert(o.ticket);
    sum += o.reply.value("square", 0L);
  };
  hooks.tick = [&] { ++ticks; };
  const RunReport report = runner.run(RunLimits{}, hooks);
  EXPECT_EQ(report.end, SearchOutcome::Complete);
  EXPECT_EQ(report.cancelled, 0);
  EXPECT_TRUE(report.killed.empty());
  EXPECT_EQ(seen, std::multiset<int>(tickets.begin(), tickets.end()));
  EXPECT_EQ(sum, 0 + 1 + 4 + 9 + 16 + 25 + 36);
  EXPECT_GE(ticks, 7);
  EXPECT_EQ(runner.outstanding(), 0);
}

TEST(TaskRunner, RefillKeepsAtMostMaxInFlightAndCallbacksMaySubmit) {
  WorkerPool pool(2, handler);
  TaskRunner runner(pool);
  int handed_out = 0, follow_ups = 0, done = 0, most_in_flight = 0;
  RunLimits limits;
  limits.max_in_flight = 3;
  RunHooks hooks;
  hooks.refill = [&] {
    if (handed_out == 10) return false;
    runner.submit({{"x", handed_out++}}, 0.0);
    most_in_flight = std::max(most_in_flight, runner.outstanding());
    return true;
  };
  // Every even square asks for one follow-up task, as a search's node asks for its children.
  hooks.on_outcome = [&](WorkerPool::Outcome& o) {
    EXPECT_TRUE(o.ok) << o.failure;
    ++done;
    if (!o.reply.contains("follow_up") && o.reply.value("square", 1L) % 2 == 0) {
      runner.submit({{"x", 1}, {"follow_up", true}}, 0.0);
      ++follow_ups;
    }
  };
  EXPECT_EQ(runner.run(limits, hooks).end, SearchOutcome::Complete);
  EXPECT_EQ(handed_out, 10);
  EXPECT_EQ(follow_ups, 5);
  EXPECT_EQ(done, 15);
  EXPECT_LE(most_in_flight, 3);
}

TEST(TaskRunner, DeadlineStopsHandingOutAndKillsWhatOverrunsTheGrace) {
  WorkerPool pool(2, handler);
  TaskRunner runner(pool);
  RunLimits limits;
  limits.deadline = monotonic_seconds() + 0.5;
  limits.grace_s = 0.5;
  limits.max_in_flight = 4;
  int handed_out = 0, ok = 0, stops = 0;
  RunHooks hooks;
  // The first task sleeps far past deadline + grace; the others take 0.1 s each.
  hooks.refill = [&] {
    if (handed_out == 100) return false;
    runner.submit({{"x", handed_out}, {"sleep", handed_out == 0 ? 60.0 : 0.1}}, 0.0);
    ++handed_out;
    return true;
  };
  hooks.on_outcome = [&](WorkerPool::Outcome& o) { ok += o.ok; };
  hooks.on_stop = [&](SearchOutcome why) {
    ++stops;
    EXPECT_EQ(why, SearchOutcome::TimeLimit);
  };
  const auto began = std::chrono::steady_clock::now();
  const RunReport report = runner.run(limits, hooks);
  EXPECT_LT(seconds_since(began), 20.0);
  EXPECT_EQ(report.end, SearchOutcome::TimeLimit);
  EXPECT_EQ(stops, 1);
  EXPECT_LT(handed_out, 100);  // one worker does about 5 tasks before the deadline
  EXPECT_GT(report.cancelled, 0);
  ASSERT_EQ(report.killed.size(), 1u);
  EXPECT_FALSE(report.killed[0].ok);
  EXPECT_NE(report.killed[0].failure.find("killed"), std::string::npos) << report.killed[0].failure;
  EXPECT_EQ(ok + report.cancelled + 1, handed_out);  // every task: done, cancelled or killed
  // The pool goes on with a fresh worker in place of the killed one.
  expect_squares(pool.run_all(squares_tasks(4), 0.0), squares_tasks(4));
}

TEST(TaskRunner, StopFromACallbackDropsTheQueueAndOutcomesOfAbandonedTasks) {
  WorkerPool pool(1, handler);
  TaskRunner runner(pool);
  for (int i = 0; i < 5; ++i) runner.submit({{"x", i}, {"sleep", 0.05}}, 0.0);
  int seen = 0;
  RunLimits limits;
  limits.interrupt_grace_s = 0.0;  // abandon at once what still runs
  RunHooks hooks;
  hooks.on_outcome = [&](WorkerPool::Outcome&) {
    ++seen;
    runner.stop(SearchOutcome::Interrupted);
  };
  const RunReport report = runner.run(limits, hooks);
  EXPECT_EQ(report.end, SearchOutcome::Interrupted);
  EXPECT_EQ(seen, 1);
  EXPECT_EQ(report.cancelled + static_cast<int>(report.killed.size()), 4);
  // A later run on the same pool sees only its own tasks.
  const int ticket = runner.submit({{"x", 9}}, 0.0);
  std::vector<int> later;
  hooks.on_outcome = [&](WorkerPool::Outcome& o) { later.push_back(o.ticket); };
  EXPECT_EQ(runner.run(limits, hooks).end, SearchOutcome::Complete);
  EXPECT_EQ(later, std::vector<int>{ticket});
}

TEST(TaskRunner, OverBudgetTaskIsAFailedOutcomeNotACrash) {
  WorkerPool pool(1, handler);
  TaskRunner runner(pool);
  runner.submit({{"x", 1}, {"sleep", 30.0}}, 0.3);
  runner.submit({{"x", 2}}, 0.3);
  std::vector<WorkerPool::Outcome> outcomes;
  RunHooks hooks;
  hooks.on_outcome = [&](WorkerPool::Outcome& o) { outcomes.push_back(std::move(o)); };
  EXPECT_EQ(runner.run(RunLimits{}, hooks).end, SearchOutcome::Complete);
  ASSERT_EQ(outcomes.size(), 2u);
  EXPECT_FALSE(outcomes[0].ok);
  EXPECT_NE(outcomes[0].failure.find("budget"), std::string::npos) << outcomes[0].failure;
  ASSERT_TRUE(outcomes[1].ok) << outcomes[1].failure;
  EXPECT_EQ(outcomes[1].reply["square"].get<long>(), 4);
}

// A worker killed by SIGKILL (as the kernel's OOM killer does), one over its budget and
// one that exits without a reply: each is counted and named by the runner, and the other
// tasks are still answered.
TEST(TaskRunner, LostTasksAreCountedAndNamed) {
  WorkerPool pool(2, handler);
  TaskRunner runner(pool);
  const int killed = runner.submit({{"x", 1}, {"sigkill", true}}, 0.0);
  const int slow = runner.submit({{"x", 2}, {"sleep", 30.0}}, 0.3);
  const int gone = runner.submit({{"x", 3}, {"exit", 3}}, 0.0);
  runner.submit({{"x", 4}}, 0.0);
  std::vector<WorkerPool::Outcome> outcomes;
  RunHooks hooks;
  hooks.on_outcome = [&](WorkerPool::Outcome& o) { outcomes.push_back(std::move(o)); };
  EXPECT_EQ(runner.run(RunLimits{}, hooks).end, SearchOutcome::Complete);
  ASSERT_EQ(outcomes.size(), 4u);
  std::map<int, std::string> failed;
  for (const auto& f : runner.failures()) failed[f.ticket] = f.failure;
  ASSERT_EQ(failed.size(), 3u);
  EXPECT_NE(failed[killed].find("signal 9"), std::string::npos) << failed[killed];
  EXPECT_NE(failed[slow].find("budget"), std::string::npos) << failed[slow];
  EXPECT_NE(failed[gone].find("exited with code 3"), std::string::npos) << failed[gone];
  const json j = task_failures_to_json(runner.failures());
  EXPECT_EQ(j["count"], 3);
  EXPECT_EQ(j["tasks"].size(), 3u);
  int answered = 0;
  for (const auto& o : outcomes) {
    if (!o.ok) continue;
    ++answered;
    EXPECT_EQ(o.reply["square"].get<long>(), 16);
  }
  EXPECT_EQ(answered, 1);
}

}  // namespace
}  // namespace multigoal
