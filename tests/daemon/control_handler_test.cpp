#include "unfurl/daemon/control_handler.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "fake_run_steps.hpp"
#include "unfurl/core/atomic_file.hpp"

namespace unfurl::daemon {
namespace {

class ControlHandlerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/unfurl-handler-XXXXXX";
    ASSERT_TRUE(mkdtemp(pattern));
    dir_ = pattern;
    const char* source = std::getenv("UNFURL_SOURCE_DIR");
    config_.garments_dir = std::string(source ? source : ".") + "/garments/test";
    config_.state_dir = dir_ + "/state";
    config_.tables_dir = dir_ + "/tables";
    std::filesystem::create_directories(config_.tables_dir);
    store_ = std::make_unique<RunStore>(config_.state_dir);
    ASSERT_TRUE(store_->prepare());
    machine_ = std::make_unique<RunStateMachine>(steps_, pool_, *store_, RunPolicy{}, nullptr);
    ASSERT_TRUE(machine_->start());
    handler_ = std::make_unique<ControlHandler>(config_, *machine_, steps_, *store_, events_);
  }
  void TearDown() override {
    handler_.reset();
    machine_.reset();
    std::filesystem::remove_all(dir_);
  }
  HandlerReply ask(Request request) { return handler_->handle(request, peer_); }
  Request make(Command command) {
    Request r;
    r.command = command;
    return r;
  }

  std::string dir_;
  DaemonConfig config_;
  testing::FakeRunSteps steps_;
  ThreadPool pool_{1};
  EventLog events_;
  std::unique_ptr<RunStore> store_;
  std::unique_ptr<RunStateMachine> machine_;
  std::unique_ptr<ControlHandler> handler_;
  PeerCredentials peer_{42, 1000, 1000, {1000}};
};

TEST_F(ControlHandlerTest, GarmentsAddChecksTheFileAndRefusesKnownIds) {
  Request add = make(Command::garments_add);
  add.file = dir_ + "/missing.yaml";
  EXPECT_FALSE(ask(add).ok);

  add.file = dir_ + "/bad.yaml";
  ASSERT_TRUE(write_file_atomic(add.file, "id: x\ntype: spaceship\n"));
  HandlerReply bad = ask(add);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error_message.find(add.file), std::string::npos) << bad.error_message;

  add.file = config_.garments_dir + "/hand_towel.yaml";
  HandlerReply duplicate = ask(add);
  EXPECT_FALSE(duplicate.ok);
  EXPECT_NE(duplicate.error_message.find("already known"), std::string::npos);

  auto towel = read_file(config_.garments_dir + "/hand_towel.yaml");
  ASSERT_TRUE(towel);
  std::string renamed = *towel;
  const size_t id = renamed.find("hand_towel");
  ASSERT_NE(id, std::string::npos);
  renamed.replace(id, 10, "big_towel");
  add.file = dir_ + "/big_towel.yaml";
  ASSERT_TRUE(write_file_atomic(add.file, renamed));
  HandlerReply added = ask(add);
  ASSERT_TRUE(added.ok) << added.error_message;
  EXPECT_EQ(added.result["id"], "big_towel");

  HandlerReply list = ask(make(Command::garments_list));
  ASSERT_TRUE(list.ok);
  bool found = false;
  for (const auto& g : list.result["garments"]) {
    found = found || (g["id"] == "big_towel" && g["origin"] == "added");
  }
  EXPECT_TRUE(found) << list.result.dump();
  EXPECT_GE(list.result["garments"].size(), 8u);
}

TEST_F(ControlHandlerTest, TablesStatusIsCompleteOnlyWithTheHangingTableAndEveryShard) {
  for (const char* name :
       {"hand_towel.hanging.tbl", "hand_towel.pairs.0-of-2.tbl", "hand_towel.pairs.1-of-2.tbl",
        "tshirt_m.hanging.tbl", "tshirt_m.pairs.0-of-2.tbl"}) {
    ASSERT_TRUE(write_file_atomic(config_.tables_dir + "/" + name, "x"));
  }
  HandlerReply reply = ask(make(Command::tables_status));
  ASSERT_TRUE(reply.ok) << reply.error_message;
  int seen = 0;
  for (const auto& t : reply.result["tables"]) {
    if (t["id"] == "hand_towel") {
      EXPECT_TRUE(t["complete"].get<bool>());
      ++seen;
    } else if (t["id"] == "tshirt_m") {
      EXPECT_FALSE(t["complete"].get<bool>());
      EXPECT_TRUE(t["hanging"].get<bool>());
      ++seen;
    } else {
      EXPECT_FALSE(t["hanging"].get<bool>()) << t.dump();
    }
  }
  EXPECT_EQ(seen, 2);
}

TEST_F(ControlHandlerTest, StartChecksTheCandidatesAndRunsAreListed) {
  Request start = make(Command::start);
  start.articles = {"hand_towel", "no_such"};
  HandlerReply refused = ask(start);
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.error_message.find("'no_such' is not in"), std::string::npos);
  start.articles = {"hand_towel"};
  HandlerReply accepted = ask(start);
  ASSERT_TRUE(accepted.ok) << accepted.error_message;
  HandlerReply busy = ask(start);
  EXPECT_FALSE(busy.ok);
  EXPECT_EQ(busy.error_code, ErrorCode::busy);
  ASSERT_TRUE(machine_->wait_idle(5000));
  Request runs = make(Command::runs);
  runs.last = 1;
  HandlerReply listed = ask(runs);
  ASSERT_TRUE(listed.ok);
  ASSERT_EQ(listed.result["runs"].size(), 1u);
  EXPECT_EQ(listed.result["runs"][0]["result"], "done");
  HandlerReply status = ask(make(Command::status));
  ASSERT_TRUE(status.ok);
  EXPECT_EQ(status.result["last_result"]["result"], "done");
  HandlerReply log = ask(make(Command::log));
  ASSERT_TRUE(log.ok);
  EXPECT_NE(log.result["lines"].dump().find("uid 1000 gid 1000 pid 42"), std::string::npos);
}

}  // namespace
}  // namespace unfurl::daemon
