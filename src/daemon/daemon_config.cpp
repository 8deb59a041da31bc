#include "unfurl/daemon/daemon_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/core/yaml_reader.hpp"

namespace unfurl::daemon {

double ViewSeparation::at_height_m(double height_m) const {
  const double wanted_m = std::clamp(per_height * height_m, min_m, max_m);
  if (!(step_m > 0)) return wanted_m;
  // 1e-9: a height at a step's edge in binary floating point stays in the step.
  return std::max(min_m, std::floor(wanted_m / step_m + 1e-9) * step_m);
}

namespace {

class ConfigParser {
 public:
  ConfigParser(const std::string& source, std::string base_dir)
      : reader_(source), base_dir_(std::move(base_dir)) {}

  Result<std::string> text(const YAML::Node& parent, const std::string& parent_field,
                           const char* key, bool required, bool path) const {
    const std::string field = parent_field.empty() ? key : parent_field + "." + key;
    const YAML::Node node = parent[key];
    if (!node) {
      if (required) return Error{cat(reader_.where(parent), field, ": missing")};
      return std::string();
    }
    if (!node.IsScalar() || node.Scalar().empty()) {
      return reader_.error(node, field,
                           cat("expected a non-empty string, got ", reader_.shown(node)));
    }
    std::string value = node.Scalar();
    if (path && value.front() != '/') value = base_dir_ + "/" + value;
    return value;
  }

  Result<int> integer(const YAML::Node& parent, const std::string& parent_field, const char* key,
                      int fallback, int lo, int hi) const {
    const std::string field = parent_field.empty() ? key : parent_field + "." + key;
    const YAML::Node node = parent[key];
    if (!node) return fallback;
    auto value = reader_.number(node, field);
    if (!value) return value.error();
    if (*value != std::floor(*value) || *value < lo || *value > hi) {
      return reader_.error(
          node, field, cat("expected an integer in ", lo, "..", hi, ", got ", reader_.shown(node)));
    }
    return static_cast<int>(*value);
  }

  const YamlReader& reader() const { return reader_; }

 private:
  YamlReader reader_;
  std::string base_dir_;
};

}  // namespace

const char* to_string(HangPoint point) {
  return point == HangPoint::lowest_point ? "lowest_point" : "below_holder";
}

Result<DaemonConfig> load_daemon_config(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return parse_daemon_config(*text, path, dir.empty() ? "/" : dir);
}

Result<DaemonConfig> parse_daemon_config(const std::string& yaml_text, const std::string& source,
                                         const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return Error{cat(source, ":", e.mark.line + 1, ": not valid YAML: ", e.msg)};
  }
  ConfigParser p(source, base_dir);
  const YamlReader& r = p.reader();
  DaemonConfig c;
  c.source = source;
  if (auto s = r.known_keys(
          root, "",
          {"control", "state_dir", "can", "camera", "solver_threads", "robot_model", "garments_dir",
           "tables_dir", "park", "run", "timeouts_ms", "hang", "camera_calibration",
           "estimator_config", "planner_config", "identify", "settle_frames"});
      !s) {
    return s.error();
  }

  auto control = r.child(root, "", "control");
  if (!control) return control.error();
  if (auto s =
          r.known_keys(*control, "control", {"socket", "group", "admin_groups", "root_allowed"});
      !s) {
    return s.error();
  }
  auto socket = p.text(*control, "control", "socket", true, true);
  if (!socket) return socket.error();
  c.socket_path = *socket;
  auto group = p.text(*control, "control", "group", false, false);
  if (!group) return group.error();
  c.socket_group = *group;
  if (const YAML::Node admins = (*control)["admin_groups"]; admins) {
    if (!admins.IsSequence()) {
      return r.error(admins, "control.admin_groups",
                     cat("expected a list of group names, got ", r.shown(admins)));
    }
    for (size_t k = 0; k < admins.size(); ++k) {
      if (!admins[k].IsScalar() || admins[k].Scalar().empty()) {
        return r.error(admins[k], cat("control.admin_groups[", k, "]"),
                       cat("expected a group name, got ", r.shown(admins[k])));
      }
      c.admin_groups.push_back(admins[k].Scalar());
    }
  }
  if (const YAML::Node root_allowed = (*control)["root_allowed"]; root_allowed) {
    if (!root_allowed.IsScalar() || !YAML::convert<bool>::decode(root_allowed, c.root_allowed)) {
      return r.error(root_allowed, "control.root_allowed",
                     cat("expected true or false, got ", r.shown(root_allowed)));
    }
  }

  auto state_dir = p.text(root, "", "state_dir", true, true);
  if (!state_dir) return state_dir.error();
  c.state_dir = *state_dir;

  auto can = r.child(root, "", "can");
  if (!can) return can.error();
  if (auto s = r.known_keys(*can, "can",
                            {"transport", "loopback_socket", "interface", "state_deadline_ms"});
      !s) {
    return s.error();
  }
  auto transport = p.text(*can, "can", "transport", true, false);
  if (!transport) return transport.error();
  if (*transport == "loopback") {
    c.can_transport = CanTransportKind::loopback;
    auto path = p.text(*can, "can", "loopback_socket", true, true);
    if (!path) return path.error();
    c.can_loopback_socket = *path;
  } else if (*transport == "socketcan") {
    c.can_transport = CanTransportKind::socketcan;
    auto name = p.text(*can, "can", "interface", true, false);
    if (!name) return name.error();
    c.can_interface = *name;
  } else {
    return r.error((*can)["transport"], "can.transport",
                   cat("expected loopback or socketcan, got '", *transport, "'"));
  }
  auto deadline = p.integer(*can, "can", "state_deadline_ms", 500, 10, 60'000);
  if (!deadline) return deadline.error();
  c.can_state_deadline_ms = *deadline;

  auto camera = r.child(root, "", "camera");
  if (!camera) return camera.error();
  if (auto s = r.known_keys(*camera, "camera", {"socket", "stale_after_ms"}); !s) return s.error();
  auto camera_socket = p.text(*camera, "camera", "socket", true, true);
  if (!camera_socket) return camera_socket.error();
  c.camera_socket = *camera_socket;
  auto stale = p.integer(*camera, "camera", "stale_after_ms", 2000, 10, 600'000);
  if (!stale) return stale.error();
  c.camera_stale_after_ms = *stale;

  auto threads = p.integer(root, "", "solver_threads", 2, 1, 256);
  if (!threads) return threads.error();
  c.solver_threads = *threads;
  for (auto [key, target] :
       {std::pair{"robot_model", &c.robot_model}, std::pair{"garments_dir", &c.garments_dir},
        std::pair{"tables_dir", &c.tables_dir}}) {
    auto value = p.text(root, "", key, true, true);
    if (!value) return value.error();
    *target = *value;
  }

  auto park = r.child(root, "", "park");
  if (!park) return park.error();
  if (auto s = r.known_keys(*park, "park", {"left_rad", "right_rad"}); !s) return s.error();
  for (int side = 0; side < 2; ++side) {
    const char* key = side == 0 ? "left_rad" : "right_rad";
    auto node = r.child(*park, "park", key);
    if (!node) return node.error();
    auto values = r.numbers(*node, cat("park.", key), 7);
    if (!values) return values.error();
    for (int j = 0; j < 7; ++j) c.park_rad[side][j] = (*values)[j];
  }

  if (const YAML::Node run = root["run"]; run) {
    if (auto s = r.known_keys(run, "run",
                              {"lowest_point_regrasps", "max_extra_regrasps",
                               "max_reconfigure_steps", "max_attempts"});
        !s) {
      return s.error();
    }
    auto k = p.integer(run, "run", "lowest_point_regrasps", 2, 1, 20);
    if (!k) return k.error();
    auto extra = p.integer(run, "run", "max_extra_regrasps", 3, 0, 20);
    if (!extra) return extra.error();
    auto steps = p.integer(run, "run", "max_reconfigure_steps", 8, 1, 100);
    if (!steps) return steps.error();
    c.run.lowest_point_regrasps = *k;
    c.run.max_extra_regrasps = *extra;
    c.run.max_reconfigure_steps = *steps;
    auto attempts = p.integer(run, "run", "max_attempts", 2, 1, 10);
    if (!attempts) return attempts.error();
    c.run.max_attempts = *attempts;
  }
  if (const YAML::Node timeouts = root["timeouts_ms"]; timeouts) {
    if (auto s = r.known_keys(timeouts, "timeouts_ms",
                              {"bring_up", "park", "solver_silence", "run_silence"});
        !s) {
      return s.error();
    }
    for (auto [key, target, fallback] : {std::tuple{"bring_up", &c.bring_up_timeout_ms, 20'000},
                                         std::tuple{"park", &c.park_timeout_ms, 20'000},
                                         std::tuple{"solver_silence", &c.solver_silence_ms, 60'000},
                                         std::tuple{"run_silence", &c.run_silence_ms, 30'000}}) {
      auto value = p.integer(timeouts, "timeouts_ms", key, fallback, 100, 3'600'000);
      if (!value) return value.error();
      *target = *value;
    }
  }
  for (auto [key, target, file] :
       {std::tuple{"camera_calibration", &c.camera_calibration, "camera.yaml"},
        std::tuple{"estimator_config", &c.estimator_config, "estimator.yaml"},
        std::tuple{"planner_config", &c.planner_config, "planner.yaml"}}) {
    auto value = p.text(root, "", key, false, true);
    if (!value) return value.error();
    *target = value->empty() ? base_dir + "/" + file : *value;
  }
  if (const YAML::Node hang = root["hang"]; hang) {
    // Before 2026-12-25 one separation served the view and the lay-downs.
    if (const YAML::Node old = hang["spread_sep_m"]; old) {
      return r.error(old, "hang.spread_sep_m",
                     "no longer read: the two-point view's separation follows the hang's height "
                     "(view_sep_per_height, view_sep_min_m, view_sep_max_m, view_sep_step_m) and "
                     "a hang too deep to lay down taut is laid down lay_down_sep_m apart");
    }
    if (auto s = r.known_keys(
            hang, "hang",
            {"base_travel_m",    "point_m",        "look_at_m",         "view_sep_per_height",
             "view_sep_min_m",   "view_sep_max_m", "view_sep_step_m",   "lay_down_sep_m",
             "view_z_m",         "view_look_at_m", "second_grasp",      "second_grasp_depth_m",
             "lowest_pair_view", "taut_pull_n",    "taut_step_m",       "taut_backoff_m",
             "taut_settle_ms",   "shake_cycles",   "shake_amplitude_m", "shake_frequency_hz"});
        !s) {
      return s.error();
    }
    // pr2.yaml's base.travel_limits_m bound base_travel_m further (checked when unfurld loads
    // the robot).
    struct Ranged {
      const char* key;
      double* target;
      double lowest, highest;
      const char* expected;
    };
    for (const Ranged& f :
         {Ranged{"base_travel_m", &c.hang.base_travel_m, -2.0, 0.0,
                 "-2..0 m (backwards from the table)"},
          Ranged{"view_sep_per_height", &c.hang.view_sep.per_height, 0.0, 1.5, "0..1.5"},
          Ranged{"view_sep_min_m", &c.hang.view_sep.min_m, 0.05, 1.0, "0.05..1.0 m"},
          Ranged{"view_sep_max_m", &c.hang.view_sep.max_m, 0.05, 1.0, "0.05..1.0 m"},
          Ranged{"view_sep_step_m", &c.hang.view_sep.step_m, 0.0, 0.2, "0..0.2 m"},
          Ranged{"lay_down_sep_m", &c.hang.lay_down_sep_m, 0.05, 1.0, "0.05..1.0 m"},
          Ranged{"view_z_m", &c.hang.view_z_m, 0.8, 2.0, "0.8..2.0 m"},
          Ranged{"second_grasp_depth_m", &c.hang.second_grasp_depth_m, 0.1, 0.6, "0.1..0.6 m"},
          Ranged{"taut_pull_n", &c.hang.taut_pull_n, 0.1, 15.0, "0.1..15 N"},
          Ranged{"taut_step_m", &c.hang.taut_step_m, 0.002, 0.05, "0.002..0.05 m"},
          Ranged{"taut_backoff_m", &c.hang.taut_backoff_m, 0.0, 0.1, "0..0.1 m"},
          Ranged{"shake_amplitude_m", &c.hang.shake_amplitude_m, 0.005, 0.15, "0.005..0.15 m"},
          Ranged{"shake_frequency_hz", &c.hang.shake_frequency_hz, 0.2, 5.0, "0.2..5 Hz"}}) {
      if (const YAML::Node node = hang[f.key]; node) {
        const std::string field = cat("hang.", f.key);
        auto value = r.number(node, field);
        if (!value) return value.error();
        if (!(*value >= f.lowest && *value <= f.highest)) {
          return r.error(node, field, cat("expected ", f.expected, ", got ", r.shown(node)));
        }
        *f.target = *value;
      }
    }
    if (c.hang.view_sep.max_m < c.hang.view_sep.min_m) {
      return r.error(hang["view_sep_max_m"] ? hang["view_sep_max_m"] : hang["view_sep_min_m"],
                     "hang.view_sep_max_m",
                     cat("expected at least view_sep_min_m (", c.hang.view_sep.min_m, " m), got ",
                         c.hang.view_sep.max_m, " m"));
    }
    auto settle = p.integer(hang, "hang", "taut_settle_ms", c.hang.taut_settle_ms, 0, 10'000);
    if (!settle) return settle.error();
    c.hang.taut_settle_ms = *settle;
    auto shakes = p.integer(hang, "hang", "shake_cycles", c.hang.shake_cycles, 0, 20);
    if (!shakes) return shakes.error();
    c.hang.shake_cycles = *shakes;
    auto second = p.text(hang, "hang", "second_grasp", false, false);
    if (!second) return second.error();
    if (*second == "lowest_point") {
      c.hang.second_grasp = HangPoint::lowest_point;
    } else if (*second == "below_holder") {
      c.hang.second_grasp = HangPoint::below_holder;
    } else if (!second->empty()) {
      return r.error(hang["second_grasp"], "hang.second_grasp",
                     cat("expected lowest_point or below_holder, got '", *second, "'"));
    }
    if (const YAML::Node node = hang["lowest_pair_view"]; node) {
      if (!node.IsScalar() || !YAML::convert<bool>::decode(node, c.hang.lowest_pair_view)) {
        return r.error(node, "hang.lowest_pair_view",
                       cat("expected true or false, got ", r.shown(node)));
      }
    }
    for (auto [key, target] :
         {std::pair{"point_m", &c.hang.point_m}, std::pair{"look_at_m", &c.hang.look_at_m},
          std::pair{"view_look_at_m", &c.hang.view_look_at_m}}) {
      if (const YAML::Node node = hang[key]; node) {
        auto value = r.vector3(node, cat("hang.", key));
        if (!value) return value.error();
        *target = *value;
      }
    }
  }
  if (const YAML::Node identify = root["identify"]; identify) {
    if (auto s = r.known_keys(identify, "identify", {"min_probability"}); !s) return s.error();
    if (const YAML::Node node = identify["min_probability"]; node) {
      auto value = r.number(node, "identify.min_probability");
      if (!value) return value.error();
      if (!(*value > 0 && *value <= 1)) {
        return r.error(node, "identify.min_probability",
                       cat("expected a probability in (0, 1], got ", r.shown(node)));
      }
      c.identify_min_probability = *value;
    }
  }
  auto settle = p.integer(root, "", "settle_frames", 15, 0, 600);
  if (!settle) return settle.error();
  c.settle_frames = *settle;
  return c;
}

}  // namespace unfurl::daemon
