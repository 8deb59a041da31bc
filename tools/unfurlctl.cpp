// unfurlctl: control unfurld over its socket (docs/control-protocol.md).
//
//   unfurlctl [--socket PATH] [--json] [--timeout-ms N] COMMAND
//     status | start [--garments DIR] [--article ID ...] | cancel | estop | belief [--top K]
//     | plan | garments list | garments add FILE | tables status | runs [--last N] | log [-f]
//
// Human output by default, the daemon's JSON result with --json. The socket is --socket, else
// $UNFURL_SOCKET, else /run/unfurld/control.sock.
//
// Exit status: 0 ok, 1 the command failed, 2 usage, 3 unfurld is not running, 4 permission
// denied.
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iomanip>
#include <iostream>

#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/control_client.hpp"

namespace {

using namespace unfurl;
using namespace unfurl::daemon;
using nlohmann::json;

constexpr int kOk = 0, kFailed = 1, kUsage = 2, kNotRunning = 3, kPermission = 4;

std::string text_of(const json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_null()) return "-";
  return value.dump();
}

void print_human(Command command, const json& result) {
  switch (command) {
    case Command::status: {
      std::cout << result.value("line", "") << "\n";
      std::cout << "state: " << text_of(result["state"]) << "   run: " << text_of(result["run"])
                << "\n";
      if (result.contains("last_result")) {
        std::cout << "last result: " << text_of(result["last_result"]["result"]);
        const std::string reason = result["last_result"].value("reason", "");
        if (!reason.empty()) std::cout << " (" << reason << ")";
        std::cout << "\n";
      }
      if (result.contains("health")) {
        const json& h = result["health"];
        if (h.contains("can")) {
          std::cout << "CAN: " << text_of(h["can"]["transport"]) << ", "
                    << text_of(h["can"]["health"]) << "\n";
        }
        if (h.contains("camera")) {
          std::cout << "camera: " << text_of(h["camera"]["health"]) << ", "
                    << text_of(h["camera"]["frames"]) << " frames\n";
        }
        if (h.contains("watchdog")) {
          std::cout << "threads: " << text_of(h["watchdog"]["threads"]) << "\n";
        }
      }
      return;
    }
    case Command::start:
      std::cout << "run accepted: " << result["articles"].size() << " candidate articles from "
                << text_of(result["garments"]) << "\n";
      return;
    case Command::cancel:
      std::cout << "cancelling " << text_of(result["run"])
                << " (the current motion finishes, then the arms park)\n";
      return;
    case Command::estop:
      std::cout << "e-stop sent\n";
      return;
    case Command::garments_list:
      for (const auto& g : result["garments"]) {
        std::cout << std::left << std::setw(24) << text_of(g["id"]) << std::setw(20)
                  << text_of(g["type"]) << text_of(g["origin"]) << "\n";
      }
      for (const auto& p : result["problems"]) std::cout << "problem: " << text_of(p) << "\n";
      return;
    case Command::garments_add:
      std::cout << "added " << text_of(result["id"]) << " as " << text_of(result["file"]) << "\n";
      return;
    case Command::tables_status:
      for (const auto& t : result["tables"]) {
        std::cout << std::left << std::setw(24) << text_of(t["id"])
                  << (t.value("complete", false) ? "complete" : "incomplete")
                  << (t.value("hanging", false) ? "" : " (no hanging table)") << "\n";
      }
      return;
    case Command::runs:
      for (const auto& r : result["runs"]) {
        std::cout << text_of(r["id"]) << "  " << text_of(r["started"]) << "  "
                  << text_of(r["result"]);
        const std::string reason = r.value("reason", "");
        if (!reason.empty()) std::cout << ": " << reason;
        std::cout << "  (" << r.value("duration_s", 0.0) << " s)\n";
      }
      for (const auto& p : result["problems"]) std::cout << "problem: " << text_of(p) << "\n";
      return;
    case Command::plan: {
      const json& plan = result["plan"];
      const json& steps = plan["steps"];
      std::cout << text_of(result["run"]) << ": " << text_of(plan["article"]) << " from ("
                << text_of(plan["start"][0]) << ", " << text_of(plan["start"][1]) << ") to ("
                << text_of(plan["desired"][0]) << ", " << text_of(plan["desired"][1])
                << "): " << steps.size() << " regrasp" << (steps.size() == 1 ? "" : "s") << "\n";
      int k = 0;
      for (const auto& step : steps) {
        std::cout << "  " << ++k << ". lay (" << text_of(step["from"][0]) << ", "
                  << text_of(step["from"][1]) << ") down";
        if (step["lay_down"].is_object()) {
          std::cout << " by the " << text_of(step["lay_down"]["way"]) << " from "
                    << step["lay_down"]["start_m"].dump() << " to "
                    << step["lay_down"]["release_m"].dump();
        }
        std::cout << "; grasp " << text_of(step["grasps"]["left"]["vertex"]) << " at "
                  << step["grasps"]["left"]["table_point_m"].dump() << " (left) and "
                  << text_of(step["grasps"]["right"]["vertex"]) << " at "
                  << step["grasps"]["right"]["table_point_m"].dump() << " (right)\n";
      }
      std::cout << "pair table: " << text_of(plan["pair_table"]) << "\n";
      return;
    }
    case Command::log:
      for (const auto& line : result["lines"]) {
        std::cout << text_of(line["time"]) << " " << text_of(line["message"]) << "\n";
      }
      return;
    default:
      std::cout << result.dump(2) << "\n";
  }
}

int exit_code_of(ErrorCode code) {
  return code == ErrorCode::permission_denied ? kPermission : kFailed;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"unfurlctl: control unfurld"};
  app.require_subcommand(1);
  const char* env_socket = std::getenv("UNFURL_SOCKET");
  std::string socket_path = env_socket ? env_socket : "/run/unfurld/control.sock";
  bool as_json = false;
  int timeout_ms = 5000;
  app.add_option("--socket", socket_path, "unfurld's control socket");
  app.add_flag("--json", as_json, "print the daemon's JSON result");
  app.add_option("--timeout-ms", timeout_ms, "how long to wait for a reply")
      ->check(CLI::PositiveNumber);

  Request request;
  auto* status = app.add_subcommand("status", "the daemon's state, run and hardware");
  auto* start = app.add_subcommand("start", "start a run");
  start->add_option("--garments", request.garments_dir, "candidate catalogue directory");
  start->add_option("--article", request.articles, "candidate article id (repeatable)");
  auto* cancel = app.add_subcommand("cancel", "finish the current motion, park, end the run");
  auto* estop = app.add_subcommand("estop", "stop the drives at once");
  auto* belief = app.add_subcommand("belief", "the most likely (article, grasp state)s");
  belief->add_option("--top", request.top, "how many")->check(CLI::Range(1, 1000));
  auto* plan = app.add_subcommand("plan", "the current regrasp plan");
  auto* garments = app.add_subcommand("garments", "the garment catalogue");
  garments->require_subcommand(1);
  auto* garments_list = garments->add_subcommand("list", "list the known garments");
  auto* garments_add = garments->add_subcommand("add", "add a garment file");
  garments_add->add_option("FILE", request.file, "garment file (YAML)")->required();
  auto* tables = app.add_subcommand("tables", "simulation tables");
  tables->require_subcommand(1);
  auto* tables_status = tables->add_subcommand("status", "which tables are computed");
  auto* runs = app.add_subcommand("runs", "recorded runs");
  runs->add_option("--last", request.last, "how many")->check(CLI::Range(1, 10000));
  auto* log = app.add_subcommand("log", "recent events");
  log->add_flag("-f,--follow", request.follow, "keep printing new events");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kOk : kUsage;
  }
  const std::pair<CLI::App*, Command> commands[] = {{status, Command::status},
                                                    {start, Command::start},
                                                    {cancel, Command::cancel},
                                                    {estop, Command::estop},
                                                    {belief, Command::belief},
                                                    {plan, Command::plan},
                                                    {garments_list, Command::garments_list},
                                                    {garments_add, Command::garments_add},
                                                    {tables_status, Command::tables_status},
                                                    {runs, Command::runs},
                                                    {log, Command::log}};
  for (const auto& [sub, command] : commands) {
    if (sub->parsed()) request.command = command;
  }

  ConnectProblem problem = ConnectProblem::none;
  auto client = ControlClient::connect(socket_path, &problem);
  if (!client) {
    std::cerr << "unfurlctl: " << client.error().message << "\n";
    if (problem == ConnectProblem::not_running) return kNotRunning;
    if (problem == ConnectProblem::permission) return kPermission;
    return kFailed;
  }
  auto reply = client->call(request, timeout_ms);
  if (!reply) {
    std::cerr << "unfurlctl: " << reply.error().message << "\n";
    return kFailed;
  }
  if (!reply->ok) {
    if (as_json) {
      std::cout << json{{"error",
                         {{"code", to_string(reply->error_code)},
                          {"message", reply->error_message}}}}
                       .dump()
                << "\n";
    }
    std::cerr << "unfurlctl: " << to_string(request.command) << ": " << reply->error_message
              << "\n";
    return exit_code_of(reply->error_code);
  }
  if (as_json) {
    std::cout << reply->result.dump() << std::endl;
  } else {
    print_human(request.command, reply->result);
    std::cout.flush();
  }
  if (request.command == Command::log && request.follow) {
    while (true) {
      auto event = client->next(-1);
      if (!event) {
        std::cerr << "unfurlctl: " << event.error().message << "\n";
        return kFailed;
      }
      if (!event->is_event) continue;
      if (as_json) {
        std::cout << json{{"event", event->event}, {"data", event->data}}.dump() << std::endl;
      } else if (event->event == "log") {
        std::cout << text_of(event->data.value("time", json(""))) << " "
                  << text_of(event->data["message"]) << std::endl;
      } else if (event->event == "state") {
        std::cout << "state: " << text_of(event->data["line"]) << std::endl;
      }
    }
  }
  return kOk;
}
