// The control protocol between unfurlctl (or any program) and unfurld: newline-delimited JSON
// over a UNIX stream socket, one request per line, one reply line per request, in order.
// docs/control-protocol.md documents every request and reply by example; this file and the
// document must agree (tests/daemon/control_protocol_test.cpp parses the document's examples).
//
//   request  {"v":1,"id":7,"cmd":"belief","top":3}
//   reply    {"v":1,"id":7,"ok":true,"result":{...}}
//   error    {"v":1,"id":7,"ok":false,"error":{"code":"bad_request","message":"top: ..."}}
//   event    {"v":1,"event":"log","data":{...}}      (only after {"cmd":"log","follow":true})
//
// "id" is optional and echoed verbatim (any JSON value); a request that cannot be parsed gets an
// error reply and the connection stays usable.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "unfurl/core/result.hpp"

namespace unfurl::daemon {

inline constexpr int kProtocolVersion = 1;

enum class Command {
  status,
  start,
  cancel,
  estop,
  belief,
  plan,
  garments_list,
  garments_add,
  tables_status,
  runs,
  log,
};
// The wire name: "status", "garments.list", "tables.status", ...
const char* to_string(Command command);

// Who may send it (control_server.hpp's AccessPolicy): read-only commands are open to every
// peer the socket's mode lets in; control commands move the robot or change what it knows.
enum class CommandClass { read_only, control, estop };
CommandClass command_class(Command command);

struct Request {
  Command command = Command::status;
  nlohmann::json id;  // null when the request had none
  // start
  std::string garments_dir;           // "" = the daemon's configured catalogue
  std::vector<std::string> articles;  // candidate article ids; empty = every article there
  // belief
  int top = 5;
  // garments.add
  std::string file;
  // runs
  int last = 10;
  // log
  bool follow = false;
};

enum class ErrorCode {
  bad_request,          // not JSON, not an object, a field missing or of the wrong type/value
  unsupported_version,  // "v" is not kProtocolVersion
  unknown_command,
  line_too_long,
  permission_denied,
  busy,       // e.g. start while a run is in progress
  not_found,  // e.g. belief before any run
  failed,     // the command was valid but did not succeed
};
const char* to_string(ErrorCode code);
Result<ErrorCode> parse_error_code(std::string_view name);

// The outcome of parsing one request line: the id (when the line had a readable one, so that the
// error reply can carry it) and either the request or what was wrong with it.
struct ParsedRequest {
  nlohmann::json id;
  ErrorCode error_code = ErrorCode::bad_request;  // meaningful when !request
  Result<Request> request = Error{""};
};
// `line` without its newline. Errors name the field and the value: "top: must be an integer in
// 1..1000, got -3", "cmd: unknown command 'stauts'", "v: unsupported version 2 (this daemon
// speaks 1)".
ParsedRequest parse_request(std::string_view line);

// One request as a line, newline included (what unfurlctl sends).
std::string encode_request(const Request& request);

// Replies and events, newline included.
std::string encode_ok(const nlohmann::json& id, const nlohmann::json& result);
std::string encode_error(const nlohmann::json& id, ErrorCode code, std::string_view message);
std::string encode_event(std::string_view event, const nlohmann::json& data);

// A reply or event line as a client reads it.
struct Reply {
  bool is_event = false;
  std::string event;  // when is_event
  nlohmann::json data;
  nlohmann::json id;
  bool ok = false;
  nlohmann::json result;
  ErrorCode error_code = ErrorCode::failed;
  std::string error_message;
};
Result<Reply> parse_reply(std::string_view line);

}  // namespace unfurl::daemon
