#include "unfurl/daemon/control_server.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>

#include "unfurl/daemon/control_client.hpp"
#include "unfurl/daemon/control_socket.hpp"

namespace unfurl::daemon {
namespace {

class CountingHandler : public RequestHandler {
 public:
  HandlerReply handle(const Request& request, const PeerCredentials& peer) override {
    ++handled;
    last_uid = peer.uid;
    if (request.command == Command::start) return HandlerReply::success({{"run", "run-000001"}});
    if (request.command == Command::belief) {
      return HandlerReply::failure(ErrorCode::not_found, "no run yet");
    }
    return HandlerReply::success({{"state", "Idle"}, {"handled", handled.load()}});
  }
  std::atomic<int> handled{0};
  std::atomic<uid_t> last_uid{0};
};

Request make(Command command) {
  Request r;
  r.command = command;
  return r;
}

class ControlServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/unfurl-ctl-XXXXXX";
    ASSERT_TRUE(mkdtemp(pattern));
    dir_ = pattern;
    path_ = dir_ + "/control.sock";
  }
  void TearDown() override {
    server_.reset();
    std::remove(path_.c_str());
    ::rmdir(dir_.c_str());
  }
  void serve(AccessPolicy policy, ControlServerOptions options = {}) {
    auto socket = acquire_control_socket({path_, "", 0660, 16});
    ASSERT_TRUE(socket) << socket.error().message;
    ASSERT_FALSE(socket->activated);
    socket_ = std::move(*socket);
    server_ = std::make_unique<ControlServer>(std::move(socket_.fd), handler_, policy, options);
    ASSERT_TRUE(server_->start());
  }
  ControlClient client() {
    auto c = ControlClient::connect(path_);
    EXPECT_TRUE(c) << c.error().message;
    return std::move(*c);
  }

  std::string dir_, path_;
  CountingHandler handler_;
  ControlSocket socket_;
  std::unique_ptr<ControlServer> server_;
};

AccessPolicy owner_is_me() {
  return AccessPolicy{::getuid(), {}, false};
}

TEST_F(ControlServerTest, SocketIsCreatedWithMode0660) {
  serve(owner_is_me());
  struct stat info {};
  ASSERT_EQ(::lstat(path_.c_str(), &info), 0);
  EXPECT_TRUE(S_ISSOCK(info.st_mode));
  EXPECT_EQ(info.st_mode & 0777, 0660u);
}

TEST_F(ControlServerTest, MalformedMessageGetsAnErrorReplyAndTheConnectionSurvives) {
  serve(owner_is_me());
  ControlClient c = client();
  ASSERT_TRUE(c.send_line("this is not json\n"));
  auto bad = c.next(2000);
  ASSERT_TRUE(bad) << bad.error().message;
  EXPECT_FALSE(bad->ok);
  EXPECT_EQ(bad->error_code, ErrorCode::bad_request);
  EXPECT_NE(bad->error_message.find("not JSON"), std::string::npos) << bad->error_message;

  ASSERT_TRUE(c.send_line("{\"v\":1,\"id\":5,\"cmd\":\"dance\"}\n"));
  auto unknown = c.next(2000);
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->error_code, ErrorCode::unknown_command);
  EXPECT_EQ(unknown->id, 5);

  // A line over the limit is refused and skipped; the next line is answered.
  ASSERT_TRUE(c.send_line(std::string(70 * 1024, 'x') + "\n"));
  auto long_line = c.next(2000);
  ASSERT_TRUE(long_line);
  EXPECT_EQ(long_line->error_code, ErrorCode::line_too_long);

  auto status = c.call(make(Command::status), 2000);
  ASSERT_TRUE(status) << status.error().message;
  EXPECT_TRUE(status->ok);
  EXPECT_EQ(status->result["state"], "Idle");
  EXPECT_EQ(handler_.handled.load(), 1) << "malformed lines must not reach the handler";
  EXPECT_EQ(server_->stats().error_replies, 3u);
}

TEST_F(ControlServerTest, AClientThatNeverReadsIsDroppedAndDoesNotStallOthers) {
  ControlServerOptions options;
  options.max_output_bytes = 16 * 1024;
  serve(owner_is_me(), options);

  // The hog pipelines status requests and never reads a reply.
  auto hog = ControlClient::connect(path_);
  ASSERT_TRUE(hog);
  std::atomic<bool> hog_cut{false};
  std::thread writer([&] {
    const std::string line = encode_request(make(Command::status));
    std::string burst;
    for (int k = 0; k < 200; ++k) burst += line;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      if (!hog->send_line(burst)) {
        hog_cut = true;  // the server closed it
        return;
      }
    }
  });

  ControlClient other = client();
  for (int k = 0; k < 50; ++k) {
    auto reply = other.call(make(Command::status), 1000);
    ASSERT_TRUE(reply) << "status " << k << ": " << reply.error().message;
    ASSERT_TRUE(reply->ok);
  }
  writer.join();
  EXPECT_TRUE(hog_cut.load()) << "the hog was never disconnected";
  EXPECT_EQ(server_->stats().dropped_slow, 1u);
  auto after = other.call(make(Command::status), 1000);
  ASSERT_TRUE(after) << after.error().message;
}

TEST_F(ControlServerTest, ControlCommandsAreRefusedToOtherUsersEstopIsNot) {
  // The daemon "belongs" to another uid, root is not privileged, no admin groups.
  serve(AccessPolicy{::getuid() + 1, {}, false});
  ControlClient c = client();
  auto start = c.call(make(Command::start), 2000);
  ASSERT_TRUE(start);
  EXPECT_FALSE(start->ok);
  EXPECT_EQ(start->error_code, ErrorCode::permission_denied);
  EXPECT_NE(start->error_message.find(std::to_string(::getuid() + 1)), std::string::npos);
  auto cancel = c.call(make(Command::cancel), 2000);
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->error_code, ErrorCode::permission_denied);
  auto estop = c.call(make(Command::estop), 2000);
  ASSERT_TRUE(estop);
  EXPECT_TRUE(estop->ok);
  auto status = c.call(make(Command::status), 2000);
  ASSERT_TRUE(status);
  EXPECT_TRUE(status->ok);
  EXPECT_EQ(handler_.handled.load(), 2);
}

TEST_F(ControlServerTest, AnAdminGroupMemberMayStart) {
  serve(AccessPolicy{::getuid() + 1, {::getgid()}, false});
  ControlClient c = client();
  auto start = c.call(make(Command::start), 2000);
  ASSERT_TRUE(start);
  EXPECT_TRUE(start->ok) << start->error_message;
  EXPECT_EQ(handler_.last_uid.load(), ::getuid());
}

TEST_F(ControlServerTest, HandlerErrorsAndIdsComeBackInOrder) {
  serve(owner_is_me());
  ControlClient c = client();
  std::string lines;
  for (int id = 0; id < 5; ++id) {
    Request r = make(id % 2 ? Command::belief : Command::status);
    r.id = id;
    lines += encode_request(r);
  }
  ASSERT_TRUE(c.send_line(lines));
  for (int id = 0; id < 5; ++id) {
    auto reply = c.next(2000);
    ASSERT_TRUE(reply);
    EXPECT_EQ(reply->id, id);
    EXPECT_EQ(reply->ok, id % 2 == 0);
    if (id % 2) {
      EXPECT_EQ(reply->error_code, ErrorCode::not_found);
    }
  }
}

TEST_F(ControlServerTest, LogFollowersGetPublishedEvents) {
  serve(owner_is_me());
  ControlClient follower = client();
  Request follow = make(Command::log);
  follow.follow = true;
  auto reply = follower.call(follow, 2000);
  ASSERT_TRUE(reply && reply->ok);
  ControlClient bystander = client();
  ASSERT_TRUE(bystander.call(make(Command::status), 2000));
  server_->publish("log", {{"message", "run-000001: PickUp"}});
  auto event = follower.next(2000);
  ASSERT_TRUE(event) << event.error().message;
  EXPECT_TRUE(event->is_event);
  EXPECT_EQ(event->data["message"], "run-000001: PickUp");
  // Only followers get events: the bystander's next line is its own reply.
  auto status = bystander.call(make(Command::status), 2000);
  ASSERT_TRUE(status);
  EXPECT_FALSE(status->is_event);
}

TEST_F(ControlServerTest, AStaleSocketIsReplacedALiveOneAndOtherFilesAreNot) {
  {
    // A socket file nobody listens on, as a crashed daemon leaves it.
    int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strcpy(address.sun_path, path_.c_str());
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
    ::close(fd);
  }
  auto first = acquire_control_socket({path_, "", 0660, 4});
  ASSERT_TRUE(first) << first.error().message;
  auto second = acquire_control_socket({path_, "", 0660, 4});
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().message.find("another daemon"), std::string::npos);

  const std::string file = dir_ + "/not-a-socket";
  std::ofstream(file) << "keep me";
  auto third = acquire_control_socket({file, "", 0660, 4});
  ASSERT_FALSE(third);
  EXPECT_NE(third.error().message.find("not a socket"), std::string::npos);
  std::ifstream in(file);
  std::string content;
  std::getline(in, content);
  EXPECT_EQ(content, "keep me");
  std::remove(file.c_str());
  EXPECT_FALSE(acquire_control_socket({path_ + "x", "no-such-group-unfurl", 0660, 4}).ok());
}

TEST_F(ControlServerTest, ConnectionsBeyondTheLimitAreToldSoAndClosed) {
  ControlServerOptions options;
  options.max_clients = 2;
  serve(owner_is_me(), options);
  ControlClient a = client();
  ControlClient b = client();
  ASSERT_TRUE(a.call(make(Command::status), 2000));
  ASSERT_TRUE(b.call(make(Command::status), 2000));
  ControlClient c = client();
  auto refusal = c.next(2000);
  ASSERT_TRUE(refusal) << refusal.error().message;
  EXPECT_EQ(refusal->error_code, ErrorCode::busy);
  EXPECT_FALSE(c.next(2000).ok()) << "the refused connection stays open";
  EXPECT_EQ(server_->stats().refused_full, 1u);
  auto still = a.call(make(Command::status), 2000);
  ASSERT_TRUE(still);
  EXPECT_TRUE(still->ok);
}

TEST_F(ControlServerTest, ConnectingWithNoDaemonSaysNotRunning) {
  ConnectProblem problem = ConnectProblem::none;
  auto c = ControlClient::connect(path_, &problem);
  ASSERT_FALSE(c);
  EXPECT_EQ(problem, ConnectProblem::not_running);
}

}  // namespace
}  // namespace unfurl::daemon
