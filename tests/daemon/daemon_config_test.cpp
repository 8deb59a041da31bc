#include "unfurl/daemon/daemon_config.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

namespace unfurl::daemon {
namespace {

const std::string kGood = R"(control:
  socket: /run/unfurld/control.sock
  admin_groups: [wheel]
state_dir: /var/lib/unfurld
can:
  transport: loopback
  loopback_socket: can.sock
camera:
  socket: /run/unfurl/camera.sock
solver_threads: 2
robot_model: pr2.yaml
garments_dir: ../garments/test
tables_dir: /var/lib/unfurld/tables
park:
  left_rad: [0.6, 1.0, 1.5, -1.8, 0.0, -0.8, 0.0]
  right_rad: [-0.6, 1.0, -1.5, -1.8, 0.0, -0.8, 0.0]
run:
  lowest_point_regrasps: 3
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

void expect_refused(const std::string& yaml, const std::string& fragment) {
  auto config = parse_daemon_config(yaml, "unfurld.yaml", "/etc/unfurl");
  ASSERT_FALSE(config) << "accepted, expected: " << fragment;
  EXPECT_NE(config.error().message.find(fragment), std::string::npos)
      << config.error().message << "\nlacks: " << fragment;
}

TEST(DaemonConfig, ParsesAndResolvesRelativePathsAgainstTheFile) {
  auto config = parse_daemon_config(kGood, "unfurld.yaml", "/etc/unfurl");
  ASSERT_TRUE(config) << config.error().message;
  EXPECT_EQ(config->can_transport, CanTransportKind::loopback);
  EXPECT_EQ(config->can_loopback_socket, "/etc/unfurl/can.sock");
  EXPECT_EQ(config->robot_model, "/etc/unfurl/pr2.yaml");
  EXPECT_EQ(config->garments_dir, "/etc/unfurl/../garments/test");
  EXPECT_EQ(config->tables_dir, "/var/lib/unfurld/tables");
  EXPECT_EQ(config->admin_groups, std::vector<std::string>{"wheel"});
  EXPECT_EQ(config->run.lowest_point_regrasps, 3);
  EXPECT_EQ(config->run.max_extra_regrasps, 3);
  EXPECT_DOUBLE_EQ(config->park_rad[1][2], -1.5);
}

TEST(DaemonConfig, BadFilesNameLineFieldAndValue) {
  expect_refused(replaced(kGood, "transport: loopback", "transport: carrier-pigeon"),
                 "unfurld.yaml:6: can.transport: expected loopback or socketcan, got "
                 "'carrier-pigeon'");
  expect_refused(replaced(kGood, "solver_threads: 2", "solver_threads: 0"),
                 "solver_threads: expected an integer in 1..256, got '0'");
  expect_refused(replaced(kGood, "solver_threads: 2", "solver_thread: 2"),
                 "solver_thread: unknown field");
  expect_refused(replaced(kGood, "  left_rad: [0.6, 1.0, 1.5, -1.8, 0.0, -0.8, 0.0]\n", ""),
                 "park.left_rad: missing");
  expect_refused(replaced(kGood, "[0.6, 1.0, 1.5, -1.8, 0.0, -0.8, 0.0]", "[0.6, 1.0]"),
                 "park.left_rad: expected a list of 7 numbers, got a list of 2");
  expect_refused(replaced(kGood, "  loopback_socket: can.sock\n", ""),
                 "can.loopback_socket: missing");
  expect_refused(replaced(kGood, "admin_groups: [wheel]", "admin_groups: wheel"),
                 "control.admin_groups: expected a list of group names");
  expect_refused("control: [\n", "unfurld.yaml:2: not valid YAML");
  expect_refused(replaced(kGood, "state_dir: /var/lib/unfurld\n", ""), "state_dir: missing");
}

// The hang geometry and the identify threshold: defaults without the sections, values when given,
// bad values refused with the field.
TEST(DaemonConfig, HangAndIdentifySections) {
  auto defaults = parse_daemon_config(kGood, "unfurld.yaml", "/etc/unfurl");
  ASSERT_TRUE(defaults) << defaults.error().message;
  EXPECT_EQ(defaults->camera_calibration, "/etc/unfurl/camera.yaml");
  EXPECT_EQ(defaults->estimator_config, "/etc/unfurl/estimator.yaml");
  EXPECT_EQ(defaults->planner_config, "/etc/unfurl/planner.yaml");
  const std::string with_hang = kGood +
                                "hang:\n  base_travel_m: -0.4\n  point_m: [0.3, -0.1, 1.3]\n"
                                "  view_sep_per_height: 0.7\n  view_sep_min_m: 0.25\n"
                                "  view_sep_max_m: 0.5\n  view_sep_step_m: 0.1\n"
                                "  lay_down_sep_m: 0.2\n  view_z_m: 1.3\n"
                                "  second_grasp: below_holder\n  second_grasp_depth_m: 0.35\n"
                                "  lowest_pair_view: false\n"
                                "  taut_pull_n: 2.5\n  taut_step_m: 0.02\n  taut_backoff_m: 0.04\n"
                                "  taut_settle_ms: 250\n"
                                "  shake_cycles: 3\n  shake_amplitude_m: 0.04\n"
                                "  shake_frequency_hz: 2.5\n"
                                "identify:\n  min_probability: 0.8\nsettle_frames: 4\n";
  auto config = parse_daemon_config(with_hang, "unfurld.yaml", "/etc/unfurl");
  ASSERT_TRUE(config) << config.error().message;
  EXPECT_DOUBLE_EQ(config->hang.point_m.y(), -0.1);
  EXPECT_DOUBLE_EQ(config->hang.view_sep.per_height, 0.7);
  EXPECT_DOUBLE_EQ(config->hang.view_sep.min_m, 0.25);
  EXPECT_DOUBLE_EQ(config->hang.view_sep.max_m, 0.5);
  EXPECT_DOUBLE_EQ(config->hang.view_sep.step_m, 0.1);
  EXPECT_DOUBLE_EQ(config->hang.lay_down_sep_m, 0.2);
  EXPECT_DOUBLE_EQ(defaults->hang.lay_down_sep_m, HangConfig{}.lay_down_sep_m);
  EXPECT_DOUBLE_EQ(config->hang.base_travel_m, -0.4);
  EXPECT_DOUBLE_EQ(config->hang.view_z_m, 1.3);
  EXPECT_EQ(config->hang.second_grasp, HangPoint::below_holder);
  EXPECT_DOUBLE_EQ(config->hang.second_grasp_depth_m, 0.35);
  EXPECT_EQ(defaults->hang.second_grasp, HangPoint::lowest_point);
  EXPECT_FALSE(config->hang.lowest_pair_view);
  EXPECT_TRUE(defaults->hang.lowest_pair_view);
  EXPECT_DOUBLE_EQ(config->hang.view_look_at_m.z(), HangConfig{}.view_look_at_m.z());
  EXPECT_DOUBLE_EQ(defaults->hang.base_travel_m, HangConfig{}.base_travel_m);
  EXPECT_DOUBLE_EQ(config->hang.look_at_m.z(), HangConfig{}.look_at_m.z());
  EXPECT_DOUBLE_EQ(config->hang.taut_pull_n, 2.5);
  EXPECT_DOUBLE_EQ(config->hang.taut_step_m, 0.02);
  EXPECT_EQ(config->hang.taut_settle_ms, 250);
  EXPECT_DOUBLE_EQ(config->hang.taut_backoff_m, 0.04);
  EXPECT_DOUBLE_EQ(defaults->hang.taut_pull_n, HangConfig{}.taut_pull_n);
  EXPECT_EQ(config->hang.shake_cycles, 3);
  EXPECT_DOUBLE_EQ(config->hang.shake_amplitude_m, 0.04);
  EXPECT_DOUBLE_EQ(config->hang.shake_frequency_hz, 2.5);
  EXPECT_EQ(defaults->hang.shake_cycles, 0);
  expect_refused(replaced(with_hang, "shake_cycles: 3", "shake_cycles: -1"),
                 "hang.shake_cycles: expected an integer in 0..20, got '-1'");
  expect_refused(replaced(with_hang, "shake_amplitude_m: 0.04", "shake_amplitude_m: 0.5"),
                 "hang.shake_amplitude_m: expected 0.005..0.15 m, got '0.5'");
  expect_refused(replaced(with_hang, "shake_frequency_hz: 2.5", "shake_frequency_hz: 0"),
                 "hang.shake_frequency_hz: expected 0.2..5 Hz, got '0'");
  EXPECT_DOUBLE_EQ(config->identify_min_probability, 0.8);
  EXPECT_EQ(config->settle_frames, 4);
  expect_refused(replaced(with_hang, "taut_pull_n: 2.5", "taut_pull_n: 0"),
                 "hang.taut_pull_n: expected 0.1..15 N, got '0'");
  expect_refused(replaced(with_hang, "taut_step_m: 0.02", "taut_step_m: 0.5"),
                 "hang.taut_step_m: expected 0.002..0.05 m, got '0.5'");
  expect_refused(replaced(with_hang, "taut_backoff_m: 0.04", "taut_backoff_m: -0.01"),
                 "hang.taut_backoff_m: expected 0..0.1 m, got '-0.01'");
  expect_refused(replaced(with_hang, "taut_settle_ms: 250", "taut_settle_ms: 2.5"),
                 "hang.taut_settle_ms: expected an integer in 0..10000, got '2.5'");
  expect_refused(replaced(with_hang, "view_sep_min_m: 0.25", "view_sep_min_m: 3"),
                 "hang.view_sep_min_m: expected 0.05..1.0 m, got '3'");
  expect_refused(replaced(with_hang, "view_sep_per_height: 0.7", "view_sep_per_height: -1"),
                 "hang.view_sep_per_height: expected 0..1.5, got '-1'");
  expect_refused(replaced(with_hang, "view_sep_max_m: 0.5", "view_sep_max_m: 0.2"),
                 "hang.view_sep_max_m: expected at least view_sep_min_m (0.25 m), got 0.2 m");
  expect_refused(replaced(with_hang, "lay_down_sep_m: 0.2", "lay_down_sep_m: 0"),
                 "hang.lay_down_sep_m: expected 0.05..1.0 m, got '0'");
  // A file from before the view followed the height says what replaced the field.
  expect_refused(replaced(with_hang, "lay_down_sep_m: 0.2", "spread_sep_m: 0.3"),
                 "hang.spread_sep_m: no longer read");
  expect_refused(replaced(with_hang, "base_travel_m: -0.4", "base_travel_m: 0.4"),
                 "hang.base_travel_m: expected -2..0 m (backwards from the table), got '0.4'");
  expect_refused(replaced(with_hang, "second_grasp: below_holder", "second_grasp: highest"),
                 "hang.second_grasp: expected lowest_point or below_holder, got 'highest'");
  expect_refused(replaced(with_hang, "lowest_pair_view: false", "lowest_pair_view: maybe"),
                 "hang.lowest_pair_view: expected true or false, got 'maybe'");
  expect_refused(replaced(with_hang, "second_grasp_depth_m: 0.35", "second_grasp_depth_m: 0.9"),
                 "hang.second_grasp_depth_m: expected 0.1..0.6 m, got '0.9'");
  expect_refused(replaced(with_hang, "view_z_m: 1.3", "view_z_m: 0.3"),
                 "hang.view_z_m: expected 0.8..2.0 m, got '0.3'");
  expect_refused(replaced(with_hang, "min_probability: 0.8", "min_probability: 0"),
                 "identify.min_probability: expected a probability in (0, 1]");
  expect_refused(replaced(with_hang, "point_m: [0.3, -0.1, 1.3]", "point_m: [0.3]"),
                 "hang.point_m");
  expect_refused(replaced(with_hang, "  lay_down_sep_m", "  spread_m"),
                 "hang.spread_m: unknown field");
}

TEST(DaemonConfig, TheShippedConfigLoads) {
  const char* source = std::getenv("UNFURL_SOURCE_DIR");
  auto config =
      load_daemon_config(std::string(source ? source : ".") + "/firmware-config/unfurld.yaml");
  ASSERT_TRUE(config) << config.error().message;
  EXPECT_EQ(config->socket_path, "/run/unfurld/control.sock");
  EXPECT_EQ(config->state_dir, "/var/lib/unfurld");
  EXPECT_EQ(config->solver_threads, 2);
  EXPECT_EQ(config->run.max_attempts, 3);
}

}  // namespace
}  // namespace unfurl::daemon
