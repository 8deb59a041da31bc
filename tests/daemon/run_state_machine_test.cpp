#include "unfurl/daemon/run_state_machine.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "fake_run_steps.hpp"
#include "unfurl/core/atomic_file.hpp"

namespace unfurl::daemon {
namespace {

template <class Predicate>
bool wait_until(Predicate done, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return done();
}

class RunStateMachineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/unfurl-run-XXXXXX";
    ASSERT_TRUE(mkdtemp(pattern));
    dir_ = pattern;
    store_ = std::make_unique<RunStore>(dir_);
    ASSERT_TRUE(store_->prepare());
    machine_ = std::make_unique<RunStateMachine>(steps_, pool_, *store_, RunPolicy{}, [this] {
      ++estops_sent_;
      return Status{};
    });
    machine_->set_observer([this](const RunStatus& s) {
      std::lock_guard lock(mutex_);
      states_.push_back(to_string(s.state));
    });
    ASSERT_TRUE(machine_->start());
  }
  void TearDown() override {
    machine_.reset();
    std::filesystem::remove_all(dir_);
  }
  std::vector<std::string> states() {
    std::lock_guard lock(mutex_);
    return states_;
  }
  RunList runs() { return store_->last(10); }

  std::string dir_;
  testing::FakeRunSteps steps_;
  ThreadPool pool_{2};
  std::unique_ptr<RunStore> store_;
  std::unique_ptr<RunStateMachine> machine_;
  std::atomic<int> estops_sent_{0};
  std::mutex mutex_;
  std::vector<std::string> states_;
};

TEST_F(RunStateMachineTest, ARunGoesThroughEveryStateInOrderAndIsRecorded) {
  steps_.confident_after_regrasps = 4;  // two more than k = 2
  ASSERT_TRUE(machine_->request_start({"garments/test", {"tshirt_m"}, "uid 0"}));
  ASSERT_TRUE(wait_until([&] { return !machine_->busy(); }, 5000));
  EXPECT_EQ(steps_.count("lowest_point_regrasp"), 4);
  EXPECT_EQ(steps_.count("reconfigure_step"), 2);
  EXPECT_EQ(steps_.count("park"), 0);
  const auto seen = states();
  const std::vector<std::string> order = {
      "PickUp", "LowestPointRegrasp", "MeasureHeight", "TwoPointView", "Identify",
      "Plan",   "Reconfigure",        "Done",          "Idle"};
  size_t at = 0;
  for (const auto& s : seen) {
    if (at < order.size() && s == order[at]) ++at;
  }
  EXPECT_EQ(at, order.size()) << "states seen out of order";
  const RunStatus status = machine_->status();
  EXPECT_EQ(status.result, "done");
  EXPECT_EQ(status.regrasps, 4);
  EXPECT_EQ(status.reconfigure_steps, 2);

  RunList list = runs();
  ASSERT_EQ(list.runs.size(), 1u);
  EXPECT_TRUE(list.problems.empty());
  EXPECT_EQ(list.runs[0].result, "done");
  EXPECT_EQ(list.runs[0].id, "run-000001");
  EXPECT_EQ(list.runs[0].states.front(), "PickUp");
  EXPECT_EQ(list.runs[0].states.back(), "Reconfigure");
}

TEST_F(RunStateMachineTest, ConfidentBeliefStopsRegraspsAtK) {
  steps_.confident_after_regrasps = 1;
  ASSERT_TRUE(machine_->request_start({"g", {}, "uid 0"}));
  ASSERT_TRUE(wait_until([&] { return !machine_->busy(); }, 5000));
  EXPECT_EQ(steps_.count("lowest_point_regrasp"), 2) << "k = 2 regrasps are always done";
}

TEST_F(RunStateMachineTest, AStepFailingInEveryAttemptFailsTheRunWithItsReasonAndParks) {
  steps_.fail_in = "plan";
  ASSERT_TRUE(machine_->request_start({"g", {}, "uid 0"}));
  ASSERT_TRUE(wait_until([&] { return !machine_->busy(); }, 5000));
  const RunStatus status = machine_->status();
  EXPECT_EQ(status.result, "failed");
  EXPECT_EQ(status.reason, "Plan: plan went wrong (attempt 2 of 2)");
  EXPECT_EQ(steps_.count("pick_up"), 2) << "RunPolicy::max_attempts 2";
  EXPECT_EQ(steps_.count("start_over"), 1);
  EXPECT_EQ(steps_.count("reconfigure_step"), 0);
  EXPECT_EQ(steps_.calls().back(), "park");
  EXPECT_EQ(runs().runs.at(0).reason, "Plan: plan went wrong (attempt 2 of 2)");
}

TEST_F(RunStateMachineTest, AFailedAttemptStartsOverFromThePickUpAndCanReachTheGoal) {
  steps_.fail_in = "reconfigure_step";
  steps_.fail_times = 1;
  ASSERT_TRUE(machine_->request_start({"g", {}, "uid 0"}));
  ASSERT_TRUE(wait_until([&] { return !machine_->busy(); }, 5000));
  const RunStatus status = machine_->status();
  EXPECT_EQ(status.result, "done") << status.reason;
  EXPECT_EQ(status.attempt, 2);
  EXPECT_EQ(status.reconfigure_steps, 2) << "counted in the attempt that reached the goal";
  const auto calls = steps_.calls();
  const auto over = std::find(calls.begin(), calls.end(), "start_over");
  ASSERT_NE(over, calls.end());
  EXPECT_EQ(*std::next(over), "pick_up") << "the second attempt begins at the pick-up";
  EXPECT_EQ(steps_.count("begin"), 1) << "the candidates are loaded once";
  EXPECT_EQ(steps_.count("park"), 0);
  // The run record says what ended the first attempt.
  const RunList list = runs();
  ASSERT_EQ(list.runs.size(), 1u);
  EXPECT_EQ(list.runs[0].result, "done");
  auto text = read_file(dir_ + "/runs/" + list.runs[0].id + ".jsonl");
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("\"type\":\"retry\""), std::string::npos);
  EXPECT_NE(text->find("Reconfigure: reconfigure_step went wrong"), std::string::npos);
}

TEST_F(RunStateMachineTest, AnAttemptAfterOneThatLeftTheGarmentInAGripperStartsAtTheRegrasps) {
  steps_.fail_in = "reconfigure_step";
  steps_.fail_times = 1;
  steps_.start_from = StartFrom::lowest_point_regrasp;
  ASSERT_TRUE(machine_->request_start({"g", {}, "uid 0"}));
  ASSERT_TRUE(wait_until([&] { return !machine_->busy(); }, 5000));
  const RunStatus status = machine_->status();
  EXPECT_EQ(status.result, "done") << status.reason;
  EXPECT_EQ(status.attempt, 2);
  const auto calls = steps_.calls();
  const auto over = std::find(calls.begin(), calls.end(), "start_over");
  ASSERT_NE(over, calls.end());
  EXPECT_EQ(*std::next(over), "lowest_point_regrasp") << "no pick-up: a gripper holds it";
  EXPECT_EQ(steps_.count("pick_up"), 1);
  EXPECT_EQ(steps_.count("identify"), 2) << "identified afresh";
  auto text = read_file(dir_ + "/runs/" + runs().runs.at(0).id + ".jsonl");
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("\"from\":\"lowest_point_regrasp\""), std::string::npos);
}

TEST_F(RunStateMachineTest, AnAttemptThatCannotStartOverFailsTheRunSayingWhy) {
  steps_.fail_in = "two_point_view";
  steps_.start_over_refusal = "the garment hangs in front of the table";
  ASSERT_TRUE(machine_->request_start({"g", {}, "uid 0"}));
  ASSERT_TRUE(wait_until([&] { return !machine_->busy(); }, 5000));
  const RunStatus status = machine_->status();
  EXPECT_EQ(status.result, "failed");
  EXPECT_EQ(status.reason,
            "TwoPointView: two_point_view went wrong; not started over: the garment hangs in front "
            "of the table");
  EXPECT_EQ(steps_.count("pick_up"), 1);
  EXPECT_EQ(steps_.calls().back(), "park");
}

TEST_F(RunStateMachineTest, CancelInEveryStateFinishesTheMotionAndParks) {
  const std::vector<std::string> calls = {
      "pick_up", "lowest_point_regrasp", "measure_height", "two_point_view", "identify",
      "plan",    "reconfigure_step"};
  steps_.step_ms = 40;
  for (const auto& call : calls) {
    const int before = steps_.count(call);
    ASSERT_TRUE(machine_->request_start({"g", {}, "uid 0"}));
    ASSERT_TRUE(wait_until([&] { return steps_.count(call) > before && steps_.in_step; }, 10'000))
        << call << " never ran";
    auto cancelled = machine_->request_cancel("uid 1000 gid 1000 pid 7");
    ASSERT_TRUE(cancelled && *cancelled);
    ASSERT_TRUE(wait_until([&] { return !machine_->busy(); }, 5000)) << call;
    const RunStatus status = machine_->status();
    EXPECT_EQ(status.result, "cancelled") << call;
    EXPECT_EQ(status.reason, "cancelled by uid 1000 gid 1000 pid 7");
    EXPECT_EQ(steps_.calls().back(), "park") << "cancel during " << call << " did not park";
  }
  EXPECT_EQ(estops_sent_.load(), 0);
  EXPECT_EQ(runs().runs.size(), calls.size());
}

TEST_F(RunStateMachineTest, EstopReachesTheHardwareAtOnceEvenWhenTheStepIsStuck) {
  steps_.block = true;  // the step ignores stop requests, as a motion in progress would
  ASSERT_TRUE(machine_->request_start({"g", {}, "uid 0"}));
  ASSERT_TRUE(wait_until([&] { return steps_.in_step.load(); }, 5000));
  ASSERT_TRUE(machine_->estop("uid 0 gid 0 pid 1"));
  EXPECT_EQ(estops_sent_.load(), 1) << "the e-stop frame went out from the caller's thread";
  EXPECT_TRUE(machine_->status().estop_latched);
  EXPECT_TRUE(machine_->busy());
  steps_.block = false;
  ASSERT_TRUE(wait_until([&] { return !machine_->busy(); }, 5000));
  EXPECT_EQ(machine_->status().result, "estopped");
  EXPECT_EQ(steps_.count("park"), 0) << "nothing moves after an e-stop";
  EXPECT_EQ(steps_.count("lowest_point_regrasp"), 0);
}

TEST_F(RunStateMachineTest, StartWhileBusyIsRefusedAndCancelWithoutARunSaysSo) {
  steps_.step_ms = 100;
  ASSERT_TRUE(machine_->request_start({"g", {}, "uid 0"}));
  auto second = machine_->request_start({"g", {}, "uid 0"});
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().message.find("busy"), std::string::npos);
  ASSERT_TRUE(machine_->request_cancel("me"));
  ASSERT_TRUE(wait_until([&] { return !machine_->busy(); }, 5000));
  auto nothing = machine_->request_cancel("me");
  ASSERT_TRUE(nothing);
  EXPECT_FALSE(*nothing);
}

TEST(RunStore, InterruptedRunsAreMarkedAndBadLinesReported) {
  char pattern[] = "/tmp/unfurl-store-XXXXXX";
  ASSERT_TRUE(mkdtemp(pattern));
  const std::string dir = pattern;
  RunStore store(dir);
  ASSERT_TRUE(store.prepare());
  {
    auto a = store.begin({{"articles", {"x"}}});
    ASSERT_TRUE(a);
    ASSERT_TRUE(a->append("state", {{"state", "PickUp"}}));
    ASSERT_TRUE(a->end("done", ""));
    auto b = store.begin({});
    ASSERT_TRUE(b);
    EXPECT_EQ(b->id(), "run-000002");
    ASSERT_TRUE(b->append("state", {{"state", "PickUp"}}));
    // A crash mid-write: a torn line without its newline, and no end record.
    FILE* f = std::fopen(b->path().c_str(), "a");
    std::fputs("{\"type\":\"obser", f);
    std::fclose(f);
  }
  auto marked = store.mark_interrupted();
  ASSERT_TRUE(marked) << marked.error().message;
  ASSERT_EQ(*marked, std::vector<std::string>{"run-000002"});
  auto again = store.mark_interrupted();
  ASSERT_TRUE(again);
  EXPECT_TRUE(again->empty()) << "marked twice";
  RunList list = store.last(5);
  ASSERT_EQ(list.runs.size(), 2u);
  EXPECT_EQ(list.runs[0].result, "done");
  EXPECT_EQ(list.runs[1].result, "interrupted");
  ASSERT_EQ(list.problems.size(), 1u);
  EXPECT_NE(list.problems[0].find("run-000002.jsonl:3: not a JSON object"), std::string::npos)
      << list.problems[0];
  EXPECT_EQ(store.last(1).runs.at(0).id, "run-000002");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace unfurl::daemon
