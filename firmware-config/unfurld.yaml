# unfurld's configuration (read by unfurl::daemon::load_daemon_config,
# include/unfurl/daemon/daemon_config.hpp). Relative paths are relative to this file's directory,
# so the same file serves the repository and the installed tree (share/unfurl/firmware-config).
# Durations are in milliseconds, angles in radians. A misspelt or unknown field is refused.

control:
  # Used when unfurld is not socket-activated; unfurld.socket's ListenStream= must match.
  socket: /run/unfurld/control.sock
  # The socket is mode 0660 with this group: its members may send read-only commands (status,
  # belief, runs, plan, garments list, tables status, log). Omit for the daemon's own group.
  # group: unfurl
  # Besides the daemon's own user (and root, unless root_allowed: false), members of these
  # groups may send control commands (start, cancel, garments add). estop is always allowed.
  admin_groups: []
  root_allowed: true

# Run records (<state_dir>/runs/run-NNNNNN.jsonl) and added garments (<state_dir>/garments);
# systemd's StateDirectory=unfurld.
state_dir: /var/lib/unfurld

can:
  # loopback: the world process (unfurl-world serve --bus PATH); socketcan: the robot's bus.
  transport: loopback
  loopback_socket: /run/unfurl/can.sock
  interface: can0
  state_deadline_ms: 500  # a drive silent this long is a fault

camera:
  socket: /run/unfurl/camera.sock  # stereo frame stream (unfurl-world serve --camera PATH)
  stale_after_ms: 2000             # no new pair this long is a camera fault

solver_threads: 2  # the solver pool shared by estimator and planner (2 cores on the robot PC)

robot_model: pr2.yaml
camera_calibration: camera.yaml  # the head cameras' intrinsics; extrinsics come from the head joints
# The fitted estimator parameters (unfurl-fit); the built-in defaults when the file is missing.
estimator_config: estimator.yaml
planner_config: planner.yaml  # the regrasp planner's thresholds, lay-down and grasp parameters
garments_dir: ../garments/test  # the default candidate catalogue of `start`
tables_dir: ../tables           # unfurl-tables --out

# Where both arms go to park: tucked above the table's near edge, out of the head camera's view
# of the hanging garment. Within pr2.yaml's limits.
park:
  left_rad: [0.6, 1.0, 1.5, -1.8, 0.0, -0.8, 0.0]
  right_rad: [-0.6, 1.0, -1.5, -1.8, 0.0, -0.8, 0.0]

run:
  lowest_point_regrasps: 2  # k of §IV-A, always done
  max_extra_regrasps: 3     # more while the belief is not confident
  max_reconfigure_steps: 8
  max_attempts: 3           # a failed attempt starts over: from the pick-up where the garment
                            # lies on the table, from the lowest-point regrasps where a gripper
                            # still holds it. Three: in the world, attempts end at a mis-grasp or
                            # a hang the arms cannot lay down about as often as they get through
                            # the regrasps, and each starts afresh (2026-12-24 demo and e2e towels)

# Where a held garment hangs while the head camera looks at it (docs/ARCHITECTURE.md, "The hang
# geometry"): after the pick-up the base backs off the table by base_travel_m (within pr2.yaml's
# base.travel_limits_m) and the garment hangs in front of it, clear of the table, where both arms
# reach it with the tool horizontal and the free arm reaches its lowest point; the head looks
# below it. point_m and look_at_m are in the base frame at that travel.
hang:
  base_travel_m: -0.5
  point_m: [0.60, 0.0, 1.50]
  look_at_m: [0.60, 0.0, 0.95]
  # The two-point view: the grippers view_sep_per_height times the last one-gripper hang's height
  # apart (the paper's §IV-C: "roughly h"), within view_sep_min_m..view_sep_max_m (0.60 m apart
  # the grippers are near the head camera's image corners; the arms reach farther), floored to a
  # multiple of view_sep_step_m so that runs share the pair simulation cache's buckets, at
  # view_z_m, the head looking higher than for a one-gripper hang so that both grippers are in
  # the image. Held 0.30 m apart the world's t-shirt hangs as a narrow V or a wad where every
  # simulated state is a wide U. All seven test articles, 14 runs (unfurl-eval disambiguation
  # --seed 3): article right in 13, grasp state in 8 with this rule; 9 and 5 at a fixed 0.30 m
  # (view_sep_per_height: 0) (README, "The view's separation").
  view_sep_per_height: 0.8
  view_sep_min_m: 0.30
  view_sep_max_m: 0.60
  view_sep_step_m: 0.05
  # A hang the arms cannot lay down taut (nor as held for the view) is laid down this far apart:
  # its hang simulated so, the lay-down's first move brings the grippers together (the side drag
  # lays at most 0.44 m apart, planner.yaml).
  lay_down_sep_m: 0.30
  view_z_m: 1.40
  view_look_at_m: [0.60, 0.0, 1.15]
  # Beyond the paper: after the pick-up and each lowest-point regrasp the holder shakes the hang
  # up and down, shake_cycles times by ±shake_amplitude_m at shake_frequency_hz, before the head
  # looks at it (peak acceleration (2πf)²·A = 14 m/s², faster than the cloth falls; ±6 cm would
  # need 2.6 rad/s of a shoulder, past its 2.08): in the world a crumpled garment held by one
  # point often stays bunched where the simulation hangs it straight. The t-shirt alone, 12 runs
  # (unfurl-eval disambiguation --settings all, seeds 1 and 2): grasp state right in 3 with this
  # shake, 5 at ±6 cm, 1 without (README "The shake"). 0 cycles: the paper's hang.
  shake_cycles: 4
  shake_amplitude_m: 0.04
  shake_frequency_hz: 3.0
  # What the free gripper takes for the two-point view: the lowest point (the paper's §IV-C) or
  # the hang second_grasp_depth_m below the holding gripper. The lowest pair is what the
  # estimator identifies: in the world, 12 towel and t-shirt runs (unfurl-eval disambiguation
  # --second-grasp below-holder, README "The second grasp") had the grasp state right in 7 at
  # the lowest pair and in none after the below-holder grasp, whose point lands anywhere in the
  # ring of cloth at that depth. Held 0.30 m apart, the towel's opposite corners and the
  # t-shirt's hem corner and cuff are laid by the side drag (planner.yaml). below_holder was the
  # default until the twenty-fourth session, while the side drag took only hangs held at least
  # 0.55 of the cloth between the points apart.
  second_grasp: lowest_point
  second_grasp_depth_m: 0.30  # below_holder only
  # below_holder only: first the paper's view of the holder and its lowest point, then the right
  # gripper lets go. The lowest-point regrasps alternate between a t-shirt's cuffs and hem
  # corners, and which one the holder has depends on the first grasp; the lowest pair is the same
  # two ends whichever gripper holds which (the paper's §IV-C view).
  lowest_pair_view: true
  # Before the first lay-down the grippers spread towards the identified state's taut hang
  # taut_step_m at a time (waiting taut_settle_ms after each), reading the cloth's pull on them
  # from the arms' joint efforts, and move back taut_backoff_m from where it has risen
  # taut_pull_n above what it was before the spread: when the grasp state is wrong its taut
  # hang can be wider than the cloth held (README, "The taut spread"). A towel held by two
  # corners pulls 0.15 N at the cloth's length between them, 1.7 N at 1.06 of it; a deep hang
  # leans on grippers close together with its weight (a t-shirt by a hem corner and a cuff
  # 0.30 m apart: 2.2 N).
  taut_pull_n: 1.0
  taut_step_m: 0.01
  taut_backoff_m: 0.03
  taut_settle_ms: 400

identify:
  # The identified article's marginal probability for a confident identification (the grasp
  # state's own probability is spread over symmetric vertices; it is reported, not thresholded).
  min_probability: 0.5
settle_frames: 15       # camera frames (10 Hz) waited after a motion before a frame is used

timeouts_ms:
  bring_up: 20000        # CAN reports and the first camera frame, before READY=1
  park: 20000
  solver_silence: 60000  # the solver pool ran no probe task this long: the watchdog trips
  run_silence: 30000     # the run thread did not check in this long: the watchdog trips
