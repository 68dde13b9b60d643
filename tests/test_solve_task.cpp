// The one protocol between a search and its workers (src/solve/solve_task.hpp): the codecs
// round-trip, a reply carries neither the instance nor the trajectory, the final point
// comes only where it was asked for, and the result the parent keeps is the one a solve in
// the parent would have given, trajectory included.

#include <cstdio>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "model/instance.hpp"
#include "solve/fixed_order_solver.hpp"
#include "solve/solve_task.hpp"

namespace {

using namespace multigoal;

Instance lin12a() { return load_instance(std::string(MULTIGOAL_INSTANCES_DIR) + "/LIN-12A.json"); }
const std::vector<int> kOrder = {12, 11, 10, 9, 8, 7, 1, 2, 3, 4, 5, 6};

TEST(SolveTask, TaskRoundTripsThroughItsCodec) {
  SolveTask task;
  task.order = kOrder;
  task.deadline = 123.5;
  task.guess = DurationGuess::Spline;
  task.final_x_if_at_most = 2.5;
  task.want_point = true;
  task.base_order = {1, 2, 3};
  task.base = NlpPoint{{1.0, 2.0}, {0.5}, {0.25}, {3.0}};
  task.warm_duals = true;
  const SolveTask back = solve_task_from_json(solve_task_to_json(task));
  EXPECT_EQ(back.order, task.order);
  EXPECT_EQ(back.deadline, task.deadline);
  ASSERT_TRUE(back.guess.has_value());
  EXPECT_EQ(*back.guess, DurationGuess::Spline);
  EXPECT_EQ(back.final_x_if_at_most, 2.5);
  EXPECT_TRUE(back.want_point);
  EXPECT_EQ(back.base_order, task.base_order);
  ASSERT_TRUE(back.base.has_value());
  EXPECT_EQ(back.base->x, task.base->x);
  EXPECT_EQ(back.base->multipliers, task.base->multipliers);
  EXPECT_TRUE(back.warm_duals);
  // The thresholds JSON cannot spell: always and never.
  for (double t : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    SolveTask a;
    a.order = kOrder;
    a.final_x_if_at_most = t;
    EXPECT_EQ(solve_task_from_json(solve_task_to_json(a)).final_x_if_at_most, t);
  }
}

TEST(SolveTask, ReplyIsLeanAndTheKeptResultIsTheParentsOwnSolve) {
  const Instance instance = lin12a();
  const FixedOrderOptions options;
  SolveTask task;
  task.order = kOrder;
  const SolveReply reply = run_solve_task(instance, options, task, StopToken::signals());
  ASSERT_TRUE(reply.skipped.empty());
  ASSERT_FALSE(reply.final_x.empty());
  EXPECT_EQ(reply.result.trajectory.size(), 2u);
  const nlohmann::json j = solve_reply_to_json(reply);
  EXPECT_FALSE(j.at("result").contains("instance"));

  // What bnb sent for an order before: the whole result, instance and trajectory.
  const Result whole = solve_fixed_order(instance, kOrder, options);
  const std::size_t whole_bytes = result_to_json(whole).dump().size(), reply_bytes = j.dump().size();
  SolveTask without = task;
  without.final_x_if_at_most = -std::numeric_limits<double>::infinity();
  const std::size_t lean_bytes =
      solve_reply_to_json(run_solve_task(instance, options, without, StopToken::signals())).dump().size();
  std::printf("LIN-12A, one order: whole result %zu bytes; reply with final point %zu, without %zu\n", whole_bytes,
              reply_bytes, lean_bytes);
  RecordProperty("whole_result_bytes", static_cast<int>(whole_bytes));
  RecordProperty("reply_bytes", static_cast<int>(reply_bytes));
  RecordProperty("reply_without_final_point_bytes", static_cast<int>(lean_bytes));
  EXPECT_LT(reply_bytes * 3, whole_bytes);
  EXPECT_LT(lean_bytes * 20, whole_bytes);

  // The parent's result: the same energy, passage times and samples as a solve of its own.
  SolveReply decoded = solve_reply_from_json(j, instance);
  const Result kept = keep_solution(instance, options, std::move(decoded));
  EXPECT_EQ(kept.energy, whole.energy);
  EXPECT_EQ(kept.status, whole.status);
  ASSERT_EQ(kept.passage_times.size(), whole.passage_times.size());
  for (std::size_t i = 0; i < kept.passage_times.size(); ++i)
    EXPECT_DOUBLE_EQ(kept.passage_times[i], whole.passage_times[i]);
  ASSERT_EQ(kept.trajectory.size(), whole.trajectory.size());
  for (std::size_t i = 0; i < kept.trajectory.size(); i += 97) {
    EXPECT_DOUBLE_EQ(kept.trajectory.q1[i], whole.trajectory.q1[i]);
    EXPECT_DOUBLE_EQ(kept.trajectory.tau2[i], whole.trajectory.tau2[i]);
  }
}

TEST(SolveTask, FinalPointOnlyWhereAskedAndATaskPastItsDeadlineIsSkipped) {
  const Instance instance = lin12a();
  const FixedOrderOptions options;
  SolveTask task;
  task.order = kOrder;
  task.final_x_if_at_most = 1.0;  // below this order's energy (1.3646)
  SolveReply reply = run_solve_task(instance, options, task, StopToken::signals());
  EXPECT_TRUE(reply.final_x.empty());
  EXPECT_FALSE(reply.point.has_value());
  task.final_x_if_at_most = 2.0;
  task.want_point = true;
  reply = run_solve_task(instance, options, task, StopToken::signals());
  EXPECT_FALSE(reply.final_x.empty());
  ASSERT_TRUE(reply.point.has_value());
  EXPECT_FALSE(reply.point->multipliers.empty());

  task.deadline = monotonic_seconds() - 1.0;
  reply = run_solve_task(instance, options, task, StopToken::signals());
  EXPECT_FALSE(reply.skipped.empty());
  const SolveReply back = solve_reply_from_json(solve_reply_to_json(reply), instance);
  EXPECT_EQ(back.skipped, reply.skipped);
}

}  // namespace
