#include "unfurl/eval/end_to_end.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <yaml-cpp/yaml.h>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/candidate_catalogue.hpp"
#include "unfurl/daemon/control_client.hpp"
#include "unfurl/daemon/run_record.hpp"
#include "unfurl/eval/disambiguation.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"

extern char** environ;

namespace unfurl::eval {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// A child process, stopped (SIGTERM, then SIGKILL after 5 s) when this goes.
class Child {
 public:
  Child() = default;
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() { stop(); }

  // stdout to `stdout_fd` (−1: the log file), stderr to `log_path`.
  Status spawn(const std::vector<std::string>& args, int stdout_fd, const std::string& log_path) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log_path.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (stdout_fd >= 0) {
      posix_spawn_file_actions_adddup2(&actions, stdout_fd, STDOUT_FILENO);
    } else {
      posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);
    }
    std::vector<std::string> copy = args;
    std::vector<char*> argv;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      pid_ = -1;
      return Error{cat(args[0], ": cannot start: ", std::strerror(rc))};
    }
    return {};
  }
  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    return true;
  }
  void stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    const auto deadline = Clock::now() + std::chrono::seconds(5);
    while (running() && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }

 private:
  pid_t pid_ = -1;
};

// The first line on `fd` within timeout_ms ("" on timeout or end of file).
std::string read_line(int fd, int timeout_ms) {
  std::string line;
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (Clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    const int left_ms = static_cast<int>(
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count());
    if (poll(&p, 1, std::max(left_ms, 1)) <= 0) continue;
    char c = 0;
    if (read(fd, &c, 1) != 1) break;
    if (c == '\n') return line;
    line += c;
  }
  return line;
}

// The shipped unfurld.yaml (firmware_dir) with this run's sockets, state directory, tables and
// catalogue, and every file it names made absolute: the daemon runs as configured.
Result<std::string> daemon_config(const EndToEndSetup& setup, const std::string& dir) {
  const std::string shipped = setup.firmware_dir + "/unfurld.yaml";
  YAML::Node root;
  try {
    root = YAML::LoadFile(shipped);
  } catch (const YAML::Exception& e) {
    return Error{cat(shipped, ": ", e.what())};
  }
  root["control"]["socket"] = dir + "/control.sock";
  root["state_dir"] = dir + "/state";
  root["can"]["transport"] = "loopback";
  root["can"]["loopback_socket"] = dir + "/can.sock";
  root["camera"]["socket"] = dir + "/camera.sock";
  for (const char* key :
       {"robot_model", "camera_calibration", "estimator_config", "planner_config"}) {
    if (root[key]) root[key] = setup.firmware_dir + "/" + root[key].as<std::string>();
  }
  root["garments_dir"] = setup.candidates_dir;
  root["tables_dir"] = setup.tables_dir;
  root["timeouts_ms"]["bring_up"] = 60000;
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

Result<json> status_of(daemon::ControlClient& client) {
  daemon::Request request;
  request.command = daemon::Command::status;
  auto reply = client.call(request, 5000);
  if (!reply) return reply.error();
  if (!reply->ok) return Error{cat("status: ", reply->error_message)};
  return reply->result;
}

// The identify and plan observations of a run record, and its last state.
// The reconfigure steps of the record, each with its attempt, the pair meant and the held-state
// match's best (steps_against_truth scores them).
std::vector<StepAgainstTruth> recorded_steps(const std::string& path) {
  std::vector<StepAgainstTruth> steps;
  std::ifstream in(path);
  std::string text;
  int attempt = 1;
  const auto pair_of = [](const json& j, std::array<int, 2>& out) {
    if (!j.is_array() || j.size() != 2 || !j[0].is_number_integer() || !j[1].is_number_integer())
      return false;
    out = {j[0].get<int>(), j[1].get<int>()};
    return true;
  };
  while (std::getline(in, text)) {
    const json line = json::parse(text, nullptr, false);
    if (line.is_discarded() || !line.is_object() || !line.contains("data")) continue;
    const json& data = line["data"];
    if (line.value("type", "") == "retry" && data.is_object())
      attempt = data.value("attempt", attempt + 1);
    if (!data.is_object() || !data.contains("observation")) continue;
    const json& o = data["observation"];
    if (!o.is_object() || o.value("kind", "") != "reconfigure_step") continue;
    StepAgainstTruth step;
    step.attempt = attempt;
    step.step = o.value("step", 0);
    if (!pair_of(o.value("to", json()), step.meant)) continue;
    step.best = step.meant;
    if (o.contains("held_match") && o["held_match"].is_object())
      (void)pair_of(o["held_match"].value("best", json()), step.best);
    steps.push_back(step);
  }
  return steps;
}

void read_record(const std::string& path, EndToEndRun& run, int& map_left, int& map_right) {
  std::vector<std::string> problems;
  const daemon::RunSummary summary = daemon::read_run(path, problems);
  run.result = summary.result;
  run.reason = summary.reason;
  run.duration_s = summary.duration_s;
  if (!summary.states.empty()) run.reached = summary.states.back();
  run.attempts = summary.states.empty() ? 0 : 1;
  std::ifstream in(path);
  std::string text;
  while (std::getline(in, text)) {
    const json line = json::parse(text, nullptr, false);
    if (line.is_discarded() || !line.is_object() || !line.contains("data")) continue;
    if (line.value("type", "") == "retry") ++run.attempts;
    const json& data = line["data"];
    if (!data.is_object() || !data.contains("observation")) continue;
    const json& o = data["observation"];
    if (!o.is_object()) continue;
    if (o.value("kind", "") == "identify" && o.contains("map")) {
      run.identified_article = o["map"].value("article", "");
      map_left = o["map"].value("left_vertex", -1);
      map_right = o["map"].value("right_vertex", -1);
    }
    if (o.contains("steps") && o["steps"].is_array()) {
      run.plan_steps = static_cast<int>(o["steps"].size());
    }
  }
}

// Per gripper, the catalogue points held (rest shape, metres), from the world's truth file.
// A run's truth that cannot be read holds nothing (the run's report then says so).
std::array<std::vector<Eigen::Vector2d>, 2> held_points(const std::string& truth_path) {
  auto held = read_held_points(truth_path);
  return held ? *held : std::array<std::vector<Eigen::Vector2d>, 2>{};
}

}  // namespace

std::vector<StepAgainstTruth> steps_against_truth(
    const std::string& record_path, const std::string& run_dir, const garment::GarmentMesh& mesh,
    const std::array<std::vector<Eigen::Vector2d>, 2>& held_at_end) {
  std::vector<StepAgainstTruth> steps = recorded_steps(record_path);
  const int n = mesh.mesh.vertex_count();
  for (size_t k = 0; k < steps.size(); ++k) {
    StepAgainstTruth& step = steps[k];
    const std::string after =
        cat(run_dir, "/truth-after-step-", step.attempt, "-", step.step, ".json");
    std::array<std::vector<Eigen::Vector2d>, 2> truth;
    if (std::filesystem::exists(after)) {
      truth = held_points(after);
    } else if (k + 1 == steps.size()) {
      truth = held_at_end;
    }
    if (truth[0].empty() || truth[1].empty()) continue;
    for (auto [pair, error] :
         {std::pair{step.meant, &step.meant_error_m}, std::pair{step.best, &step.best_error_m}}) {
      if (pair[0] < 0 || pair[1] < 0 || pair[0] >= n || pair[1] >= n) continue;
      *error = grasp_error(mesh, pair[0], pair[1], truth[0].front(), truth[1].front()).best_m;
    }
  }
  return steps;
}

Result<std::array<std::vector<Eigen::Vector2d>, 2>> read_held_points(
    const std::string& truth_path) {
  std::ifstream in(truth_path);
  if (!in) return Error{cat(truth_path, ": cannot be read")};
  const json truth = json::parse(in, nullptr, false);
  if (truth.is_discarded()) return Error{cat(truth_path, ": not JSON")};
  if (!truth.is_object() || !truth.contains("held") || !truth["held"].is_object()) {
    return Error{cat(truth_path, ": no \"held\" object (not a world truth file)")};
  }
  std::array<std::vector<Eigen::Vector2d>, 2> out;
  for (int g = 0; g < 2; ++g) {
    const char* side = g == 0 ? "left" : "right";
    const json& list = truth["held"].value(side, json());
    if (!list.is_array()) return Error{cat(truth_path, ": held.", side, ": not a list")};
    for (size_t k = 0; k < list.size(); ++k) {
      const json& uv = list[k].is_object() ? list[k].value("uv_m", json()) : json();
      if (!uv.is_array() || uv.size() != 2 || !uv[0].is_number() || !uv[1].is_number()) {
        return Error{cat(truth_path, ": held.", side, "[", k, "].uv_m: not two numbers")};
      }
      out[size_t(g)].emplace_back(uv[0].get<double>(), uv[1].get<double>());
    }
  }
  return out;
}

std::string classify_end_to_end(const EndToEndRun& run) {
  if (run.success()) return "";
  const std::string& r = run.reason;
  if (run.multi_point_grasp) return "multi-point grasp";
  // A plan from a wrong estimate fails wherever it fails (a regrasp point out of reach where the
  // cloth really lies): the estimate is the cause.
  if (!run.identified_article.empty() && !run.grasp_correct) return "wrong grasp state";
  if (r.find("cannot reach") != std::string::npos || r.find("unreachable") != std::string::npos)
    return "unreachable";
  if (r.find("solve") != std::string::npos || r.find("infeasible") != std::string::npos)
    return "solver";
  if (r.find("not built yet") != std::string::npos) return "not built";
  return "other";
}

Result<EndToEndRun> run_end_to_end(const EndToEndSetup& setup, const std::string& garment_file,
                                   std::uint64_t seed,
                                   const std::function<void(const std::string&)>& progress) {
  auto spec = garment::load_garment(garment_file);
  if (!spec) return spec.error();
  EndToEndRun run;
  run.garment_id = spec->id;
  run.seed = seed;
  run.dir = cat(setup.work_dir, "/", spec->id, "-", seed);
  const std::string& dir = run.dir;
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{cat(dir, ": cannot create: ", ec.message())};
  std::filesystem::create_directories(setup.tables_dir, ec);
  const auto say = [&](const std::string& line) {
    if (progress) progress(cat(spec->id, " seed ", seed, ": ", line));
  };

  int out[2];
  if (pipe(out) != 0) return Error{cat("pipe: ", std::strerror(errno))};
  Child world;
  const Status spawned = world.spawn(
      {setup.bin_dir + "/unfurl-world", "serve", "--garment", garment_file, "--seed",
       std::to_string(seed), "--bus", dir + "/can.sock", "--camera", dir + "/camera.sock",
       "--robot", setup.firmware_dir + "/pr2.yaml", "--calibration",
       setup.firmware_dir + "/camera.yaml", "--truth", dir + "/truth.json", "--fast"},
      out[1], dir + "/world.log");
  close(out[1]);
  if (!spawned) {
    close(out[0]);
    return spawned.error();
  }
  const std::string ready = read_line(out[0], 120'000);
  close(out[0]);
  if (ready.find("\"ready\":true") == std::string::npos) {
    return Error{cat("the world did not come up (", dir, "/world.log): ", ready)};
  }
  auto config = daemon_config(setup, dir);
  if (!config) return config.error();
  if (auto s = write_file_atomic(dir + "/unfurld.yaml", *config); !s) return s.error();
  Child unfurld;
  if (auto s = unfurld.spawn({setup.bin_dir + "/unfurld", "--config", dir + "/unfurld.yaml"}, -1,
                             dir + "/unfurld.log");
      !s) {
    return s.error();
  }
  std::optional<daemon::ControlClient> client;
  for (int k = 0; k < 600 && !client; ++k) {
    if (auto c = daemon::ControlClient::connect(dir + "/control.sock"); c) {
      if (status_of(*c)) client.emplace(std::move(*c));
    }
    if (!client) {
      if (!unfurld.running()) return Error{cat("unfurld exited (", dir, "/unfurld.log)")};
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  if (!client) return Error{cat("unfurld did not answer within 60 s (", dir, "/unfurld.log)")};
  say("world and unfurld up; start");

  daemon::Request start;
  start.command = daemon::Command::start;
  start.garments_dir = setup.candidates_dir;
  start.articles = setup.articles;
  auto accepted = client->call(start, 10'000);
  if (!accepted) return Error{cat("start: ", accepted.error().message)};
  if (!accepted->ok) return Error{cat("start refused: ", accepted->error_message)};

  std::string run_id, last_line;
  const auto deadline = Clock::now() + std::chrono::seconds(setup.run_timeout_s);
  // identify_truth_kept: truth-at-identify.json holds the truth of the latest identification
  // (an attempt's, kept when a later attempt stops before identifying: the record's estimate is
  // still that attempt's); pending: the current attempt's is still to be taken.
  bool timed_out = false, identify_truth_kept = false, identify_truth_pending = true;
  int last_attempt = 0, last_steps_kept = 0;
  while (true) {
    std::this_thread::sleep_for(std::chrono::seconds(2));
    auto status = status_of(*client);
    if (!status) {
      run.reason = cat("unfurld stopped answering: ", status.error().message);
      break;
    }
    if ((*status)["run"].is_string()) run_id = (*status)["run"].get<std::string>();
    // "run-000001: TwoPointView (64.5 s)": shown when the part before the time changes.
    std::string line = (*status).value("line", "");
    if (const size_t time = line.rfind(" ("); time != std::string::npos) line.resize(time);
    if (line != last_line) {
      last_line = line;
      say(line);
    }
    // What the grippers held when the estimate was made, for scoring it (the run goes on to
    // regrasp): the truth file as the run enters Plan.
    const std::string state = (*status).value("state", "");
    // A start over identifies anew.
    if (const int attempt = (*status).value("attempt", 0); attempt != last_attempt) {
      last_attempt = attempt;
      identify_truth_pending = true;
      last_steps_kept = 0;
    }
    if (identify_truth_pending && (state == "Plan" || state == "Reconfigure" || state == "Done")) {
      if (auto text = read_file(dir + "/truth.json"); text) {
        identify_truth_kept = write_file_atomic(dir + "/truth-at-identify.json", *text).ok();
        identify_truth_pending = !identify_truth_kept;
      }
    }
    // What each reconfigure step left in the grippers (truth-after-step-<attempt>-<N>.json), for
    // scoring the held-state match's answers against the world afterwards
    // (steps_against_truth, the report's table): the truth as the next step starts.
    if (const int steps = (*status).value("reconfigure_steps", 0);
        state == "Reconfigure" && steps > last_steps_kept) {
      if (auto text = read_file(dir + "/truth.json"); text) {
        if (write_file_atomic(cat(dir, "/truth-after-step-", last_attempt, "-", steps, ".json"),
                              *text)
                .ok())
          last_steps_kept = steps;
      }
    }
    if (state == "Idle" && status->contains("last_result") && !run_id.empty()) break;
    if (Clock::now() >= deadline) {
      timed_out = true;
      daemon::Request cancel;
      cancel.command = daemon::Command::cancel;
      (void)client->call(cancel, 5000);
      std::this_thread::sleep_for(std::chrono::seconds(20));
      break;
    }
  }
  // The end record follows the park after a failure: wait for it before stopping anything.
  if (!run_id.empty()) {
    const std::string record = cat(dir, "/state/runs/", run_id, ".jsonl");
    for (int k = 0; k < 120; ++k) {
      std::vector<std::string> problems;
      if (daemon::read_run(record, problems).result != "unfinished") break;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
  }
  client.reset();
  unfurld.stop();
  world.stop();

  int map_left = -1, map_right = -1;
  if (run_id.empty()) {
    run.result = "no run";
  } else {
    run.record_path = cat(dir, "/state/runs/", run_id, ".jsonl");
    read_record(run.record_path, run, map_left, map_right);
  }
  if (timed_out) run.reason = cat("timed out after ", setup.run_timeout_s, " s; ", run.reason);

  const auto held = held_points(dir + "/truth.json");
  for (const auto& points : held) {
    for (size_t i = 0; i < points.size(); ++i) {
      for (size_t j = i + 1; j < points.size(); ++j) {
        if ((points[i] - points[j]).norm() > kGraspToleranceM) run.multi_point_grasp = true;
      }
    }
  }
  run.article_correct = run.identified_article == spec->id;
  const auto held_at_identify =
      identify_truth_kept ? held_points(dir + "/truth-at-identify.json") : held;
  run.map_vertices = {map_left, map_right};
  run.held_at_identify_uv_m = held_at_identify;
  run.held_at_end_uv_m = held;
  auto catalogue = daemon::load_candidates(setup.candidates_dir, {spec->id});
  std::optional<garment::GarmentMesh> mesh;
  if (catalogue && !catalogue->empty()) {
    // The estimator's mesh of the article (candidate_set.hpp: ~300 triangles).
    if (auto built = garment::build_garment_mesh_near(catalogue->front(), 300); built) {
      mesh = std::move(*built);
    }
  }
  if (mesh && run.article_correct && map_left >= 0 && map_right >= 0 &&
      map_left < mesh->mesh.vertex_count() && map_right < mesh->mesh.vertex_count() &&
      !held_at_identify[0].empty() && !held_at_identify[1].empty()) {
    run.grasp_error_m = grasp_error(*mesh, map_left, map_right, held_at_identify[0].front(),
                                    held_at_identify[1].front())
                            .best_m;
    run.grasp_correct = run.grasp_error_m <= kGraspToleranceM;
  }
  if (mesh && !held[0].empty() && !held[1].empty()) {
    const auto [a, b] = mesh->desired;
    run.goal_error_m = std::min(grasp_error(*mesh, a, b, held[0].front(), held[1].front()).best_m,
                                grasp_error(*mesh, b, a, held[0].front(), held[1].front()).best_m);
    run.goal_correct = run.goal_error_m <= kGraspToleranceM;
  }
  if (mesh && run.article_correct && !run.record_path.empty()) {
    run.steps = steps_against_truth(run.record_path, dir, *mesh, held);
  }
  if (run.result == "done" && !run.goal_correct && run.reason.empty()) {
    run.reason = std::isfinite(run.goal_error_m)
                     ? cat("done, but the grippers hold points ",
                           std::round(run.goal_error_m * 1000) / 10, " cm from the desired pair")
                     : std::string("done, but the truth does not show both grippers holding");
  }
  run.cause = classify_end_to_end(run);
  say(cat(run.result, run.reason.empty() ? "" : ": " + run.reason));
  return run;
}

Status write_end_to_end_report(const std::string& dir, std::span<const EndToEndRun> runs,
                               const std::string& command) {
  std::map<std::string, int> causes;
  int successes = 0, first_attempt = 0, identified = 0, planned = 0;
  for (const auto& r : runs) {
    if (r.success()) ++successes;
    if (r.success() && r.attempts <= 1) ++first_attempt;
    if (r.article_correct && r.grasp_correct) ++identified;
    if (r.plan_steps >= 0) ++planned;
    if (!r.success()) ++causes[r.cause];
  }
  std::string md =
      cat("# End-to-end runs (Table II)\n\n", "`", command, "`\n\n",
          "Each run: a fresh world and a fresh unfurld on its loopback bus, driven "
          "over the control socket; the ground truth is read only here.\n\n",
          "| runs | reached the desired configuration | of them at the first attempt "
          "| identified (article and grasp within 5 cm) | planned |\n"
          "|---|---|---|---|---|\n",
          "| ", runs.size(), " | ", successes, " | ", first_attempt, " | ", identified, " | ",
          planned, " |\n\n## Failures by cause\n\n| cause | runs |\n|---|---|\n");
  for (const auto& [cause, n] : causes) md += cat("| ", cause, " | ", n, " |\n");
  md +=
      "\n## Runs\n\n| garment | seed | result | attempts | reached | identified | grasp error | "
      "plan steps | goal error | cause | reason |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    std::string reason = r.reason;
    for (char& c : reason) {
      if (c == '|' || c == '\n') c = ' ';
    }
    md += cat("| ", r.garment_id, " | ", r.seed, " | ", r.result, " | ", r.attempts, " | ",
              r.reached, " | ", r.identified_article.empty() ? "-" : r.identified_article, " | ",
              std::isfinite(r.grasp_error_m) ? cat(std::round(r.grasp_error_m * 1000) / 10, " cm")
                                             : std::string("-"),
              " | ", r.plan_steps < 0 ? std::string("-") : cat(r.plan_steps), " | ",
              std::isfinite(r.goal_error_m) ? cat(std::round(r.goal_error_m * 1000) / 10, " cm")
                                            : std::string("-"),
              " | ", r.cause.empty() ? "-" : r.cause, " | ", reason, " |\n");
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{cat(dir, ": cannot create: ", ec.message())};
  return write_file_atomic(dir + "/report.md", md);
}

}  // namespace unfurl::eval
