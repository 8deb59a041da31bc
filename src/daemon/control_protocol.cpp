#include "unfurl/daemon/control_protocol.hpp"

#include <array>
#include <utility>

#include "unfurl/core/strings.hpp"

namespace unfurl::daemon {
namespace {

using nlohmann::json;

constexpr std::array<std::pair<Command, const char*>, 11> kCommandNames = {{
    {Command::status, "status"},
    {Command::start, "start"},
    {Command::cancel, "cancel"},
    {Command::estop, "estop"},
    {Command::belief, "belief"},
    {Command::plan, "plan"},
    {Command::garments_list, "garments.list"},
    {Command::garments_add, "garments.add"},
    {Command::tables_status, "tables.status"},
    {Command::runs, "runs"},
    {Command::log, "log"},
}};

constexpr std::array<std::pair<ErrorCode, const char*>, 8> kErrorNames = {{
    {ErrorCode::bad_request, "bad_request"},
    {ErrorCode::unsupported_version, "unsupported_version"},
    {ErrorCode::unknown_command, "unknown_command"},
    {ErrorCode::line_too_long, "line_too_long"},
    {ErrorCode::permission_denied, "permission_denied"},
    {ErrorCode::busy, "busy"},
    {ErrorCode::not_found, "not_found"},
    {ErrorCode::failed, "failed"},
}};

// A value as an error message shows it: short JSON, cut at 60 characters.
std::string shown(const json& value) {
  std::string text = value.dump(-1, ' ', false, json::error_handler_t::replace);
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

// The fields each command takes besides v, id and cmd; anything else is refused, so that a
// misspelt option is never silently ignored.
std::vector<std::string_view> fields_of(Command command) {
  switch (command) {
    case Command::start:
      return {"garments", "articles"};
    case Command::belief:
      return {"top"};
    case Command::garments_add:
      return {"file"};
    case Command::runs:
      return {"last"};
    case Command::log:
      return {"follow"};
    default:
      return {};
  }
}

Result<int> bounded_int(const json& object, const char* field, int fallback, int lo, int hi) {
  auto it = object.find(field);
  if (it == object.end()) return fallback;
  if (!it->is_number_integer() || it->get<int64_t>() < lo || it->get<int64_t>() > hi) {
    return Error{cat(field, ": must be an integer in ", lo, "..", hi, ", got ", shown(*it))};
  }
  return static_cast<int>(it->get<int64_t>());
}

Result<std::string> string_field(const json& object, const char* field, bool required) {
  auto it = object.find(field);
  if (it == object.end()) {
    if (required) return Error{cat(field, ": missing (a string is required)")};
    return std::string();
  }
  if (!it->is_string()) return Error{cat(field, ": must be a string, got ", shown(*it))};
  std::string value = it->get<std::string>();
  if (required && value.empty()) return Error{cat(field, ": must not be empty")};
  return value;
}

}  // namespace

const char* to_string(Command command) {
  for (const auto& [c, name] : kCommandNames) {
    if (c == command) return name;
  }
  return "?";
}

CommandClass command_class(Command command) {
  switch (command) {
    case Command::start:
    case Command::cancel:
    case Command::garments_add:
      return CommandClass::control;
    case Command::estop:
      return CommandClass::estop;
    default:
      return CommandClass::read_only;
  }
}

const char* to_string(ErrorCode code) {
  for (const auto& [c, name] : kErrorNames) {
    if (c == code) return name;
  }
  return "failed";
}

Result<ErrorCode> parse_error_code(std::string_view name) {
  for (const auto& [c, n] : kErrorNames) {
    if (name == n) return c;
  }
  return Error{cat("unknown error code '", name, "'")};
}

ParsedRequest parse_request(std::string_view line) {
  ParsedRequest out;
  auto fail = [&](ErrorCode code, std::string message) {
    out.error_code = code;
    out.request = Error{std::move(message)};
    return out;
  };
  json object = json::parse(line.begin(), line.end(), nullptr, false);
  if (object.is_discarded()) {
    // The non-throwing parse gives no position; the throwing one does, so the (rare) bad line
    // is parsed again for its message. The exception never leaves this function.
    try {
      json again = json::parse(line.begin(), line.end());
      (void)again;
    } catch (const json::parse_error& e) {
      // what() is "[json.exception.parse_error.101] parse error at line 1, column 1: syntax
      // error while parsing value - invalid literal; last read: 'h'": keep what follows the
      // position.
      std::string what = e.what();
      if (const size_t column = what.find("column "); column != std::string::npos) {
        if (const size_t colon = what.find(": ", column); colon != std::string::npos) {
          what = what.substr(colon + 2);
        }
      }
      if (what.size() > 160) what = what.substr(0, 157) + "...";
      return fail(ErrorCode::bad_request, cat("not JSON: byte ", e.byte, ": ", what));
    }
    return fail(ErrorCode::bad_request, "not JSON");
  }
  if (!object.is_object()) {
    return fail(ErrorCode::bad_request,
                cat("a request must be a JSON object, got ", shown(object)));
  }
  if (auto it = object.find("id"); it != object.end()) out.id = *it;

  auto v = object.find("v");
  if (v == object.end())
    return fail(ErrorCode::bad_request, "v: missing (the protocol version, 1)");
  if (!v->is_number_integer()) {
    return fail(ErrorCode::bad_request, cat("v: must be an integer, got ", shown(*v)));
  }
  if (v->get<int64_t>() != kProtocolVersion) {
    return fail(
        ErrorCode::unsupported_version,
        cat("v: unsupported version ", shown(*v), " (this daemon speaks ", kProtocolVersion, ")"));
  }
  auto cmd = object.find("cmd");
  if (cmd == object.end()) return fail(ErrorCode::bad_request, "cmd: missing");
  if (!cmd->is_string()) {
    return fail(ErrorCode::bad_request, cat("cmd: must be a string, got ", shown(*cmd)));
  }
  Request request;
  request.id = out.id;
  const std::string name = cmd->get<std::string>();
  bool known = false;
  for (const auto& [c, n] : kCommandNames) {
    if (name == n) {
      request.command = c;
      known = true;
    }
  }
  if (!known) return fail(ErrorCode::unknown_command, cat("cmd: unknown command ", shown(*cmd)));

  for (const auto& [key, value] : object.items()) {
    if (key == "v" || key == "id" || key == "cmd") continue;
    bool allowed = false;
    for (std::string_view field : fields_of(request.command)) allowed = allowed || key == field;
    if (!allowed) {
      return fail(ErrorCode::bad_request,
                  cat(key, ": not a field of '", name, "' (value ", shown(value), ")"));
    }
  }

  switch (request.command) {
    case Command::start: {
      auto dir = string_field(object, "garments", false);
      if (!dir) return fail(ErrorCode::bad_request, dir.error().message);
      request.garments_dir = *dir;
      if (auto it = object.find("articles"); it != object.end()) {
        if (!it->is_array()) {
          return fail(ErrorCode::bad_request,
                      cat("articles: must be a list of article ids, got ", shown(*it)));
        }
        for (size_t k = 0; k < it->size(); ++k) {
          const json& a = (*it)[k];
          if (!a.is_string() || a.get<std::string>().empty()) {
            return fail(ErrorCode::bad_request,
                        cat("articles[", k, "]: must be a non-empty string, got ", shown(a)));
          }
          request.articles.push_back(a.get<std::string>());
        }
      }
      break;
    }
    case Command::belief: {
      auto top = bounded_int(object, "top", 5, 1, 1000);
      if (!top) return fail(ErrorCode::bad_request, top.error().message);
      request.top = *top;
      break;
    }
    case Command::garments_add: {
      auto file = string_field(object, "file", true);
      if (!file) return fail(ErrorCode::bad_request, file.error().message);
      request.file = *file;
      break;
    }
    case Command::runs: {
      auto last = bounded_int(object, "last", 10, 1, 10000);
      if (!last) return fail(ErrorCode::bad_request, last.error().message);
      request.last = *last;
      break;
    }
    case Command::log: {
      if (auto it = object.find("follow"); it != object.end()) {
        if (!it->is_boolean()) {
          return fail(ErrorCode::bad_request,
                      cat("follow: must be true or false, got ", shown(*it)));
        }
        request.follow = it->get<bool>();
      }
      break;
    }
    default:
      break;
  }
  out.request = std::move(request);
  return out;
}

std::string encode_request(const Request& request) {
  json object = {{"v", kProtocolVersion}};
  if (!request.id.is_null()) object["id"] = request.id;
  object["cmd"] = to_string(request.command);
  switch (request.command) {
    case Command::start:
      if (!request.garments_dir.empty()) object["garments"] = request.garments_dir;
      if (!request.articles.empty()) object["articles"] = request.articles;
      break;
    case Command::belief:
      object["top"] = request.top;
      break;
    case Command::garments_add:
      object["file"] = request.file;
      break;
    case Command::runs:
      object["last"] = request.last;
      break;
    case Command::log:
      if (request.follow) object["follow"] = true;
      break;
    default:
      break;
  }
  return object.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

std::string encode_ok(const json& id, const json& result) {
  json object = {{"v", kProtocolVersion}};
  if (!id.is_null()) object["id"] = id;
  object["ok"] = true;
  object["result"] = result;
  return object.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

std::string encode_error(const json& id, ErrorCode code, std::string_view message) {
  json object = {{"v", kProtocolVersion}};
  if (!id.is_null()) object["id"] = id;
  object["ok"] = false;
  object["error"] = {{"code", to_string(code)}, {"message", std::string(message)}};
  return object.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

std::string encode_event(std::string_view event, const json& data) {
  json object = {{"v", kProtocolVersion}, {"event", std::string(event)}, {"data", data}};
  return object.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

Result<Reply> parse_reply(std::string_view line) {
  json object = json::parse(line.begin(), line.end(), nullptr, false);
  if (object.is_discarded() || !object.is_object()) {
    return Error{cat("reply: not a JSON object: ", std::string(line.substr(0, 80)))};
  }
  auto v = object.find("v");
  if (v == object.end() || !v->is_number_integer() || v->get<int64_t>() != kProtocolVersion) {
    return Error{cat("reply: v: expected ", kProtocolVersion, ", got ",
                     v == object.end() ? std::string("(nothing)") : shown(*v))};
  }
  Reply reply;
  if (auto e = object.find("event"); e != object.end()) {
    if (!e->is_string()) return Error{cat("reply: event: must be a string, got ", shown(*e))};
    reply.is_event = true;
    reply.event = e->get<std::string>();
    if (auto d = object.find("data"); d != object.end()) reply.data = *d;
    return reply;
  }
  if (auto id = object.find("id"); id != object.end()) reply.id = *id;
  auto ok = object.find("ok");
  if (ok == object.end() || !ok->is_boolean()) {
    return Error{cat("reply: ok: must be true or false, got ",
                     ok == object.end() ? std::string("(nothing)") : shown(*ok))};
  }
  reply.ok = ok->get<bool>();
  if (reply.ok) {
    if (auto r = object.find("result"); r != object.end()) reply.result = *r;
    return reply;
  }
  auto error = object.find("error");
  if (error == object.end() || !error->is_object()) {
    return Error{"reply: error: missing or not an object"};
  }
  auto code = error->find("code");
  auto message = error->find("message");
  if (code == error->end() || !code->is_string()) {
    return Error{"reply: error.code: missing or not a string"};
  }
  auto parsed_code = parse_error_code(code->get<std::string>());
  reply.error_code = parsed_code ? *parsed_code : ErrorCode::failed;
  reply.error_message =
      message != error->end() && message->is_string() ? message->get<std::string>() : "";
  return reply;
}

}  // namespace unfurl::daemon
