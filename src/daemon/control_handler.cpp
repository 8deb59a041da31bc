#include "unfurl/daemon/control_handler.hpp"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <set>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/candidate_catalogue.hpp"
#include "unfurl/garment/garment_spec.hpp"

namespace unfurl::daemon {
namespace {

using nlohmann::json;

std::vector<std::string> file_names(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* entry = ::readdir(d)) {
      if (entry->d_name[0] != '.') names.emplace_back(entry->d_name);
    }
    ::closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool ends_with(const std::string& text, std::string_view suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

json spec_json(const garment::GarmentSpec& spec, const char* origin) {
  return {{"id", spec.id},
          {"type", std::string(garment::to_string(spec.type))},
          {"desired", {spec.desired[0], spec.desired[1]}},
          {"source", spec.source},
          {"origin", origin}};
}

}  // namespace

ControlHandler::ControlHandler(const DaemonConfig& config, RunStateMachine& machine,
                               RunSteps& steps, const RunStore& store, EventLog& events,
                               std::function<json()> health)
    : config_(config),
      machine_(machine),
      steps_(steps),
      store_(store),
      events_(events),
      health_(std::move(health)) {}

std::string ControlHandler::added_garments_dir() const {
  return config_.state_dir + "/garments";
}

HandlerReply ControlHandler::handle(const Request& request, const PeerCredentials& peer) {
  switch (request.command) {
    case Command::status:
      return status();
    case Command::start:
      return start(request, peer);
    case Command::cancel: {
      const RunStatus before = machine_.status();
      auto cancelled = machine_.request_cancel(peer.describe());
      if (!cancelled) return HandlerReply::failure(ErrorCode::failed, cancelled.error().message);
      if (!*cancelled) return HandlerReply::failure(ErrorCode::not_found, "no run in progress");
      events_.write(log::Level::notice, cat("cancel requested by ", peer.describe()));
      return HandlerReply::success({{"cancelling", true}, {"run", before.run_id}});
    }
    case Command::estop: {
      const Status sent = machine_.estop(peer.describe());
      events_.write(log::Level::warning, cat("e-stop by ", peer.describe()));
      if (!sent) {
        return HandlerReply::failure(
            ErrorCode::failed,
            cat("e-stop latched, but the frame could not be sent: ", sent.error().message));
      }
      return HandlerReply::success({{"estop", "sent"}, {"run", machine_.status().run_id}});
    }
    case Command::belief: {
      json belief = steps_.belief(request.top);
      if (belief.is_null()) {
        return HandlerReply::failure(ErrorCode::not_found, "no belief yet: no run has observed");
      }
      return HandlerReply::success({{"run", machine_.status().run_id}, {"belief", belief}});
    }
    case Command::plan: {
      json plan = steps_.plan_summary();
      if (plan.is_null()) return HandlerReply::failure(ErrorCode::not_found, "no plan yet");
      return HandlerReply::success({{"run", machine_.status().run_id}, {"plan", plan}});
    }
    case Command::garments_list:
      return garments_list();
    case Command::garments_add:
      return garments_add(request, peer);
    case Command::tables_status:
      return tables_status();
    case Command::runs: {
      RunList list = store_.last(static_cast<size_t>(request.last));
      json runs = json::array();
      for (const auto& r : list.runs) runs.push_back(r.to_json());
      return HandlerReply::success({{"runs", runs}, {"problems", list.problems}});
    }
    case Command::log:
      return HandlerReply::success({{"lines", events_.recent()}, {"following", request.follow}});
  }
  return HandlerReply::failure(ErrorCode::unknown_command, "unhandled command");
}

HandlerReply ControlHandler::status() const {
  json out = machine_.status().to_json();
  out["daemon"] = {
      {"pid", ::getpid()},
      {"uptime_s",
       std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count()},
      {"protocol", kProtocolVersion},
      {"config", config_.source}};
  if (health_) out["health"] = health_();
  return HandlerReply::success(out);
}

HandlerReply ControlHandler::start(const Request& request, const PeerCredentials& peer) {
  RunRequest run;
  run.garments_dir = request.garments_dir.empty() ? config_.garments_dir : request.garments_dir;
  run.articles = request.articles;
  run.requested_by = peer.describe();
  // Refused here, at once, rather than as a failed run: the catalogue and the ids.
  auto candidates = load_candidates(run.garments_dir, run.articles);
  if (!candidates) return HandlerReply::failure(ErrorCode::failed, candidates.error().message);
  json ids = json::array();
  for (const auto& spec : *candidates) ids.push_back(spec.id);
  auto accepted = machine_.request_start(std::move(run));
  if (!accepted) return HandlerReply::failure(ErrorCode::busy, accepted.error().message);
  events_.write(log::Level::notice,
                cat("run requested by ", peer.describe(), " with ", ids.size(), " candidates"));
  return HandlerReply::success(
      {{"accepted", true},
       {"garments", request.garments_dir.empty() ? config_.garments_dir : request.garments_dir},
       {"articles", ids}});
}

HandlerReply ControlHandler::garments_list() const {
  json garments = json::array();
  auto catalogue = garment::load_garment_dir(config_.garments_dir);
  if (!catalogue) return HandlerReply::failure(ErrorCode::failed, catalogue.error().message);
  for (const auto& spec : *catalogue) garments.push_back(spec_json(spec, "catalogue"));
  json problems = json::array();
  for (const std::string& name : file_names(added_garments_dir())) {
    if (!ends_with(name, ".yaml")) continue;
    auto spec = garment::load_garment(added_garments_dir() + "/" + name);
    if (!spec) {
      problems.push_back(spec.error().message);
      continue;
    }
    garments.push_back(spec_json(*spec, "added"));
  }
  return HandlerReply::success({{"catalogue", config_.garments_dir},
                                {"added", added_garments_dir()},
                                {"garments", garments},
                                {"problems", problems}});
}

HandlerReply ControlHandler::garments_add(const Request& request, const PeerCredentials& peer) {
  auto text = read_file(request.file);
  if (!text) return HandlerReply::failure(ErrorCode::failed, text.error().message);
  auto spec = garment::parse_garment(*text, request.file);
  if (!spec) return HandlerReply::failure(ErrorCode::failed, spec.error().message);
  std::set<std::string> known;
  if (auto catalogue = garment::load_garment_dir(config_.garments_dir); catalogue) {
    for (const auto& s : *catalogue) known.insert(s.id);
  }
  const std::string dir = added_garments_dir();
  for (const std::string& name : file_names(dir)) {
    if (ends_with(name, ".yaml")) known.insert(name.substr(0, name.size() - 5));
  }
  if (known.count(spec->id)) {
    return HandlerReply::failure(ErrorCode::failed,
                                 cat(request.file, ": id '", spec->id, "' is already known"));
  }
  if (::mkdir(dir.c_str(), 0750) != 0 && errno != EEXIST) {
    return HandlerReply::failure(ErrorCode::failed, cat("mkdir ", dir, ": ", std::strerror(errno)));
  }
  const std::string target = dir + "/" + spec->id + ".yaml";
  if (auto s = write_file_atomic(target, *text); !s) {
    return HandlerReply::failure(ErrorCode::failed, s.error().message);
  }
  events_.write(log::Level::notice,
                cat("garment ", spec->id, " added from ", request.file, " by ", peer.describe()));
  return HandlerReply::success({{"id", spec->id}, {"file", target}, {"tables", "not computed"}});
}

HandlerReply ControlHandler::tables_status() const {
  auto catalogue = garment::load_garment_dir(config_.garments_dir);
  if (!catalogue) return HandlerReply::failure(ErrorCode::failed, catalogue.error().message);
  std::vector<std::string> ids;
  for (const auto& s : *catalogue) ids.push_back(s.id);
  for (const std::string& name : file_names(added_garments_dir())) {
    if (ends_with(name, ".yaml")) ids.push_back(name.substr(0, name.size() - 5));
  }
  const std::vector<std::string> files = file_names(config_.tables_dir);
  json tables = json::array();
  for (const std::string& id : ids) {
    const bool hanging = std::count(files.begin(), files.end(), id + ".hanging.tbl") > 0;
    // <id>.pairs.K-of-N.tbl: complete when shards 0..N-1 of one N are all there.
    std::map<int, std::set<int>> shards;
    const std::string prefix = id + ".pairs.";
    for (const std::string& f : files) {
      if (f.rfind(prefix, 0) != 0 || !ends_with(f, ".tbl")) continue;
      int k = -1, n = -1;
      char tail = 0;
      const std::string middle = f.substr(prefix.size(), f.size() - prefix.size() - 4);
      if (std::sscanf(middle.c_str(), "%d-of-%d%c", &k, &n, &tail) == 2 && k >= 0 && k < n) {
        shards[n].insert(k);
      }
    }
    bool pairs_complete = false;
    json pair_shards = json::object();
    for (const auto& [n, have] : shards) {
      pair_shards[std::to_string(n)] = have.size();
      pairs_complete = pairs_complete || static_cast<int>(have.size()) == n;
    }
    tables.push_back({{"id", id},
                      {"hanging", hanging},
                      {"pair_shards", pair_shards},
                      {"complete", hanging && pairs_complete}});
  }
  return HandlerReply::success({{"dir", config_.tables_dir}, {"tables", tables}});
}

}  // namespace unfurl::daemon
