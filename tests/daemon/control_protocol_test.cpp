#include "unfurl/daemon/control_protocol.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "unfurl/core/atomic_file.hpp"

namespace unfurl::daemon {
namespace {

ParsedRequest parsed(const std::string& line) {
  return parse_request(line);
}

void expect_error(const std::string& line, ErrorCode code, const std::string& fragment) {
  const ParsedRequest p = parsed(line);
  ASSERT_FALSE(p.request.ok()) << line;
  EXPECT_EQ(p.error_code, code) << line << ": " << p.request.error().message;
  EXPECT_NE(p.request.error().message.find(fragment), std::string::npos)
      << line << ": '" << p.request.error().message << "' lacks '" << fragment << "'";
}

TEST(ControlProtocol, ParsesEveryCommandWithItsFields) {
  auto start = parsed(R"({"v":1,"id":"a","cmd":"start","garments":"/g","articles":["x","y"]})");
  ASSERT_TRUE(start.request) << start.request.error().message;
  EXPECT_EQ(start.request->command, Command::start);
  EXPECT_EQ(start.request->garments_dir, "/g");
  EXPECT_EQ(start.request->articles, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(start.id, "a");

  auto belief = parsed(R"({"v":1,"cmd":"belief","top":3})");
  ASSERT_TRUE(belief.request);
  EXPECT_EQ(belief.request->top, 3);
  auto runs = parsed(R"({"v":1,"cmd":"runs"})");
  ASSERT_TRUE(runs.request);
  EXPECT_EQ(runs.request->last, 10);
  auto log = parsed(R"({"v":1,"cmd":"log","follow":true})");
  ASSERT_TRUE(log.request);
  EXPECT_TRUE(log.request->follow);
  auto add = parsed(R"({"v":1,"cmd":"garments.add","file":"/tmp/x.yaml"})");
  ASSERT_TRUE(add.request);
  EXPECT_EQ(add.request->file, "/tmp/x.yaml");
  for (const char* name : {"status", "cancel", "estop", "plan", "garments.list", "tables.status"}) {
    auto p = parsed(std::string(R"({"v":1,"cmd":")") + name + "\"}");
    ASSERT_TRUE(p.request) << name << ": " << p.request.error().message;
    EXPECT_STREQ(to_string(p.request->command), name);
  }
}

TEST(ControlProtocol, EncodedRequestsParseBackToTheSameRequest) {
  Request request;
  request.command = Command::start;
  request.id = 17;
  request.garments_dir = "garments/test";
  request.articles = {"tshirt_m", "jeans_32x32"};
  auto back = parse_request(encode_request(request));
  ASSERT_TRUE(back.request);
  EXPECT_EQ(back.request->articles, request.articles);
  EXPECT_EQ(back.request->garments_dir, request.garments_dir);
  EXPECT_EQ(back.id, 17);
}

TEST(ControlProtocol, MalformedRequestsNameTheFieldAndValue) {
  expect_error("{\"v\":1,\"cmd\":", ErrorCode::bad_request, "not JSON: byte");
  expect_error("[1,2]", ErrorCode::bad_request, "must be a JSON object, got [1,2]");
  expect_error(R"({"cmd":"status"})", ErrorCode::bad_request, "v: missing");
  expect_error(R"({"v":"1","cmd":"status"})", ErrorCode::bad_request, "v: must be an integer");
  expect_error(R"({"v":2,"cmd":"status"})", ErrorCode::unsupported_version,
               "v: unsupported version 2");
  expect_error(R"({"v":1})", ErrorCode::bad_request, "cmd: missing");
  expect_error(R"({"v":1,"cmd":"stauts"})", ErrorCode::unknown_command,
               "cmd: unknown command \"stauts\"");
  expect_error(R"({"v":1,"cmd":"belief","top":-3})", ErrorCode::bad_request,
               "top: must be an integer in 1..1000, got -3");
  expect_error(R"({"v":1,"cmd":"belief","top":2.5})", ErrorCode::bad_request, "got 2.5");
  expect_error(R"({"v":1,"cmd":"runs","last":0})", ErrorCode::bad_request, "last:");
  expect_error(R"({"v":1,"cmd":"status","top":3})", ErrorCode::bad_request,
               "top: not a field of 'status'");
  expect_error(R"({"v":1,"cmd":"start","articles":"tshirt"})", ErrorCode::bad_request,
               "articles: must be a list");
  expect_error(R"({"v":1,"cmd":"start","articles":["a",3]})", ErrorCode::bad_request,
               "articles[1]: must be a non-empty string, got 3");
  expect_error(R"({"v":1,"cmd":"garments.add"})", ErrorCode::bad_request, "file: missing");
  expect_error(R"({"v":1,"cmd":"log","follow":"yes"})", ErrorCode::bad_request,
               "follow: must be true or false");
}

TEST(ControlProtocol, TheIdOfABadRequestIsKeptForTheErrorReply) {
  auto p = parsed(R"({"v":1,"id":{"n":4},"cmd":"nope"})");
  ASSERT_FALSE(p.request);
  EXPECT_EQ(p.id, nlohmann::json({{"n", 4}}));
  auto reply = parse_reply(encode_error(p.id, p.error_code, p.request.error().message));
  ASSERT_TRUE(reply);
  EXPECT_FALSE(reply->ok);
  EXPECT_EQ(reply->id, p.id);
  EXPECT_EQ(reply->error_code, ErrorCode::unknown_command);
}

TEST(ControlProtocol, RepliesAndEventsRoundTrip) {
  auto ok = parse_reply(encode_ok(3, {{"state", "Idle"}}));
  ASSERT_TRUE(ok);
  EXPECT_TRUE(ok->ok);
  EXPECT_EQ(ok->result["state"], "Idle");
  auto event = parse_reply(encode_event("log", {{"message", "hi"}}));
  ASSERT_TRUE(event);
  EXPECT_TRUE(event->is_event);
  EXPECT_EQ(event->event, "log");
  EXPECT_EQ(event->data["message"], "hi");
  EXPECT_FALSE(parse_reply("{\"v\":1}").ok());
  EXPECT_FALSE(parse_reply("garbage").ok());
}

TEST(ControlProtocol, CommandClassesFollowThePermissionPolicy) {
  EXPECT_EQ(command_class(Command::status), CommandClass::read_only);
  EXPECT_EQ(command_class(Command::belief), CommandClass::read_only);
  EXPECT_EQ(command_class(Command::runs), CommandClass::read_only);
  EXPECT_EQ(command_class(Command::log), CommandClass::read_only);
  EXPECT_EQ(command_class(Command::start), CommandClass::control);
  EXPECT_EQ(command_class(Command::cancel), CommandClass::control);
  EXPECT_EQ(command_class(Command::estop), CommandClass::estop);
}

// docs/control-protocol.md: every request parses the way its reply says, every reply parses.
TEST(ControlProtocol, TheDocumentsExamplesAgreeWithTheParser) {
  const char* source = std::getenv("UNFURL_SOURCE_DIR");
  const std::string path = std::string(source ? source : ".") + "/docs/control-protocol.md";
  auto text = read_file(path);
  ASSERT_TRUE(text) << text.error().message;
  std::istringstream lines(*text);
  std::string line, request_line;
  int requests = 0, replies = 0, parse_errors = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("> ", 0) == 0) {
      request_line = line.substr(2);
      ++requests;
      continue;
    }
    if (line.rfind("< ", 0) != 0) continue;
    auto reply = parse_reply(line.substr(2));
    ASSERT_TRUE(reply) << line << ": " << reply.error().message;
    ++replies;
    if (reply->is_event) continue;
    ASSERT_FALSE(request_line.empty()) << "a reply without a request: " << line;
    const ParsedRequest parsed = parse_request(request_line);
    EXPECT_EQ(reply->id, parsed.id) << request_line;
    const bool parse_level = !reply->ok && (reply->error_code == ErrorCode::bad_request ||
                                            reply->error_code == ErrorCode::unknown_command ||
                                            reply->error_code == ErrorCode::unsupported_version);
    if (parse_level) {
      ++parse_errors;
      ASSERT_FALSE(parsed.request.ok())
          << request_line << " parses, but the document says " << reply->error_message;
      EXPECT_EQ(parsed.error_code, reply->error_code) << request_line;
      EXPECT_EQ(parsed.request.error().message, reply->error_message) << request_line;
    } else {
      EXPECT_TRUE(parsed.request.ok())
          << request_line << ": " << (parsed.request ? "" : parsed.request.error().message);
    }
  }
  EXPECT_GE(requests, 25);
  EXPECT_GE(replies, requests);
  EXPECT_GE(parse_errors, 8);
}

}  // namespace
}  // namespace unfurl::daemon
