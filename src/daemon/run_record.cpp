#include "unfurl/daemon/run_record.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>

#include "unfurl/core/strings.hpp"

namespace unfurl::daemon {
namespace {

using nlohmann::json;

Error errno_error(const std::string& what) {
  return Error{cat(what, ": ", std::strerror(errno))};
}

Status write_all(int fd, std::string_view bytes, const std::string& path) {
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno_error(cat("writing ", path));
    written += static_cast<size_t>(n);
  }
  if (::fdatasync(fd) != 0) return errno_error(cat("fdatasync ", path));
  return {};
}

Status sync_directory(const std::string& dir) {
  hw::UniqueFd fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (!fd.valid()) return errno_error(cat("open ", dir));
  if (::fsync(fd.get()) != 0) return errno_error(cat("fsync ", dir));
  return {};
}

std::string line_of(std::string_view type, const std::string& id, double t_s, const json& data) {
  json line = {{"type", std::string(type)},
               {"run", id},
               {"time", utc_timestamp_now()},
               {"t_s", t_s},
               {"data", data}};
  return line.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

bool is_run_file(const std::string& name) {
  return name.size() == 16 && name.rfind("run-", 0) == 0 &&
         name.compare(name.size() - 6, 6, ".jsonl") == 0 &&
         std::all_of(name.begin() + 4, name.begin() + 10,
                     [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

std::string utc_timestamp_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()) % 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[96];  // room for any int the compiler can imagine in the fields
  std::snprintf(text, sizeof text, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900,
                utc.tm_mon + 1, utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec,
                static_cast<int>(ms.count()));
  return text;
}

RunRecord::RunRecord(hw::UniqueFd fd, std::string id, std::string path)
    : fd_(std::move(fd)),
      id_(std::move(id)),
      path_(std::move(path)),
      started_(std::chrono::steady_clock::now()) {}

double RunRecord::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

Status RunRecord::append(std::string_view type, const json& data) {
  return write_all(fd_.get(), line_of(type, id_, elapsed_s(), data), path_);
}

Status RunRecord::end(std::string_view result, std::string_view reason) {
  return append("end", {{"result", std::string(result)}, {"reason", std::string(reason)}});
}

json RunSummary::to_json() const {
  return {{"id", id},          {"started", started},       {"result", result},
          {"reason", reason},  {"duration_s", duration_s}, {"states", states},
          {"records", records}};
}

RunSummary read_run(const std::string& path, std::vector<std::string>& problems) {
  RunSummary summary;
  const size_t slash = path.find_last_of('/');
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  summary.id = name.substr(0, name.find('.'));
  summary.result = "unfinished";
  std::ifstream in(path);
  if (!in) {
    problems.push_back(cat(name, ": cannot open: ", std::strerror(errno)));
    summary.result = "unreadable";
    return summary;
  }
  std::string text;
  int line_number = 0;
  while (std::getline(in, text)) {
    ++line_number;
    if (trim(text).empty()) continue;
    const json line = json::parse(text, nullptr, false);
    if (line.is_discarded() || !line.is_object()) {
      problems.push_back(cat(name, ":", line_number, ": not a JSON object (", text.substr(0, 40),
                             text.size() > 40 ? "..." : "", ")"));
      continue;
    }
    auto type = line.find("type");
    if (type == line.end() || !type->is_string()) {
      problems.push_back(cat(name, ":", line_number, ": type: missing or not a string"));
      continue;
    }
    ++summary.records;
    if (auto t = line.find("t_s"); t != line.end() && t->is_number()) {
      summary.duration_s = std::max(summary.duration_s, t->get<double>());
    }
    const json data = line.value("data", json::object());
    const std::string kind = type->get<std::string>();
    if (kind == "start") {
      if (auto time = line.find("time"); time != line.end() && time->is_string()) {
        summary.started = time->get<std::string>();
      }
    } else if (kind == "state") {
      if (data.is_object() && data.contains("state") && data["state"].is_string()) {
        summary.states.push_back(data["state"].get<std::string>());
      } else {
        problems.push_back(cat(name, ":", line_number, ": data.state: missing or not a string"));
      }
    } else if (kind == "end") {
      if (data.is_object() && data.contains("result") && data["result"].is_string()) {
        summary.result = data["result"].get<std::string>();
        summary.reason = data.value("reason", "");
      } else {
        problems.push_back(cat(name, ":", line_number, ": data.result: missing or not a string"));
      }
    }
  }
  return summary;
}

RunStore::RunStore(std::string state_dir)
    : state_dir_(std::move(state_dir)), runs_dir_(state_dir_ + "/runs") {}

Status RunStore::prepare() {
  for (const std::string& dir : {state_dir_, runs_dir_}) {
    if (::mkdir(dir.c_str(), 0750) != 0 && errno != EEXIST) return errno_error(cat("mkdir ", dir));
  }
  return {};
}

Result<std::vector<std::string>> RunStore::run_files() const {
  DIR* dir = ::opendir(runs_dir_.c_str());
  if (dir == nullptr) return errno_error(cat("opendir ", runs_dir_));
  std::vector<std::string> names;
  while (dirent* entry = ::readdir(dir)) {
    if (is_run_file(entry->d_name)) names.emplace_back(entry->d_name);
  }
  ::closedir(dir);
  std::sort(names.begin(), names.end());
  return names;
}

Result<std::vector<std::string>> RunStore::mark_interrupted() {
  auto names = run_files();
  if (!names) return names.error();
  std::vector<std::string> marked;
  for (const std::string& name : *names) {
    std::vector<std::string> problems;
    const std::string path = runs_dir_ + "/" + name;
    const RunSummary summary = read_run(path, problems);
    if (summary.result != "unfinished") continue;
    hw::UniqueFd fd(::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC));
    if (!fd.valid()) return errno_error(cat("open ", path));
    // A torn last line (no newline) must not swallow the end record.
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    const auto size = static_cast<long>(in.tellg());
    std::string prefix;
    if (size > 0) {
      in.seekg(size - 1);
      if (in.get() != '\n') prefix = "\n";
    }
    const std::string line =
        prefix +
        line_of("end", summary.id, summary.duration_s,
                {{"result", "interrupted"},
                 {"reason", cat("no end record when unfurld started at ", utc_timestamp_now())}});
    if (auto s = write_all(fd.get(), line, path); !s) return s.error();
    marked.push_back(summary.id);
  }
  return marked;
}

Result<RunRecord> RunStore::begin(const json& start_data) {
  auto names = run_files();
  if (!names) return names.error();
  int next = 1;
  if (!names->empty()) next = std::stoi(names->back().substr(4, 6)) + 1;
  char id[16];
  std::snprintf(id, sizeof id, "run-%06d", next);
  const std::string path = runs_dir_ + "/" + id + ".jsonl";
  hw::UniqueFd fd(::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_EXCL | O_CLOEXEC, 0640));
  if (!fd.valid()) return errno_error(cat("create ", path));
  if (auto s = sync_directory(runs_dir_); !s) return s.error();
  RunRecord record(std::move(fd), id, path);
  if (auto s = record.append("start", start_data); !s) return s.error();
  return record;
}

RunList RunStore::last(size_t count) const {
  RunList list;
  auto names = run_files();
  if (!names) {
    list.problems.push_back(names.error().message);
    return list;
  }
  const size_t first = names->size() > count ? names->size() - count : 0;
  for (size_t k = first; k < names->size(); ++k) {
    list.runs.push_back(read_run(runs_dir_ + "/" + (*names)[k], list.problems));
  }
  return list;
}

}  // namespace unfurl::daemon
