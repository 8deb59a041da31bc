# PR2 kinematic model for unfurl's robot module (loaded by unfurl::robot::load_robot_model).
#
# Frames and units: world = the PR2's base_footprint (x forward, y left, z up, on the floor);
# metres, radians, rad/s. A pose is {xyz: [x, y, z], rpy: [roll, pitch, yaw]} with URDF's
# convention R = Rz(yaw) * Ry(pitch) * Rx(roll); a joint's `origin` is its parent link frame ->
# its joint frame at q = 0, and the child link frame is origin * rotation(axis, q).
#
# Where the numbers come from: pr2_description's URDF xacros in github.com/PR2/pr2_common
# (robots/pr2.urdf.xacro, urdf/shoulder_v0/shoulder.urdf.xacro, urdf/upper_arm_v0/
# upper_arm.urdf.xacro, urdf/forearm_v0/forearm.urdf.xacro, urdf/gripper_v0/gripper.urdf.xacro,
# urdf/head_v0/head.urdf.xacro, urdf/torso_v0/torso.urdf.xacro, urdf/sensors/
# head_sensor_package.urdf.xacro, double_stereo_camera.urdf.xacro, stereo_camera.urdf.xacro).
# Limits are the URDF's hard <limit> values (the safety controller's soft limits are 0.1-0.2 rad
# inside them); velocities are the URDF's VELOCITY_LIMIT_SCALE (0.6) times the "alpha tested"
# figures. base_footprint -> base_link is z = 0.051 (pr2_description base.urdf.xacro; the
# torso_lift_link root at z = 0.790675 = 0.051 + 0.739675 in Stanford's WBC PR2 conversion
# confirms it). Calibration offsets (cal_*) are taken as zero: a real robot's calibrated URDF
# differs by millimetres. The capsules and the table are ours (see below), not the URDF's.

format: unfurl-robot-1

base:
  # base_footprint in the world where the base starts; the world frame is that base_footprint.
  pose_in_world: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
  # The base drives straight back along its x axis (CAN node 19, "base travel") so that a held
  # garment hangs in front of it and clear of the table (docs/ARCHITECTURE.md, "The hang
  # geometry"); it never drives forward of where it started, at the table.
  travel_limits_m: [-0.8, 0.0]
  # ... and sideways along its y axis (CAN node 20, "base lateral"; the PR2's base is holonomic)
  # to lay a long garment down over the table's side edge (docs/ARCHITECTURE.md, "The side
  # drag"); the floor either side of the table is taken to be clear that far.
  lateral_limits_m: [-0.9, 0.9]
  travel_speed_m_s: 0.3

torso:
  # torso_lift_link at zero lift: base_link origin (-0.05, 0, 0.739675) + footprint 0.051.
  origin_in_base: {xyz: [-0.05, 0, 0.790675], rpy: [0, 0, 0]}
  # Fixed during a run: nearly fully up (URDF range [0, 0.31]) so a garment held at full reach
  # hangs clear of the table.
  lift_m: 0.30
  lift_limits_m: [0.0, 0.31]

table:
  # A box: top at z = 0.72, front edge at x = 0.40 (the base's front is at x = 0.334), 0.8 m
  # deep, 1.2 m wide, down to the floor (the arms never reach under it).
  center_m: [0.80, 0.0, 0.36]
  size_m: [0.80, 1.20, 0.72]

# Capsules (radius, segment end points in the link's frame) approximate each link's collision
# mesh, a little generously. Link i is the child link of joint i (fixed children merged: upper_arm
# into upper_arm_roll, forearm into forearm_roll, gripper palm and fingers into wrist_roll). The
# finger capsule ends 3 mm short of the tool frame (0.165 + 0.012 < 0.18): a grasp at the table
# surface touches the cloth, not the table.
arms:
  left:
    mount_in_torso: {xyz: [0, 0.188, 0], rpy: [0, 0, 0]}
    joints:
      - name: l_shoulder_pan_joint
        type: revolute
        origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
        axis: [0, 0, 1]
        limits_rad: [-0.7146018366, 2.2853981634]  # pi/4 -+ 1.5
        velocity_rad_s: 2.088
        capsules:
          - {radius_m: 0.10, a_m: [0, 0, -0.15], b_m: [0, 0, 0.05]}
      - name: l_shoulder_lift_joint
        type: revolute
        origin: {xyz: [0.1, 0, 0], rpy: [0, 0, 0]}
        axis: [0, 1, 0]
        limits_rad: [-0.5236, 1.3963]
        velocity_rad_s: 2.082
        capsules:
          - {radius_m: 0.09, a_m: [0, 0, 0], b_m: [0, 0, 0]}
      - name: l_upper_arm_roll_joint
        type: revolute
        origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
        axis: [1, 0, 0]
        limits_rad: [-0.8, 3.9]  # 1.55 -+ 2.35
        velocity_rad_s: 3.27
        capsules:
          - {radius_m: 0.075, a_m: [0.08, 0, 0], b_m: [0.33, 0, 0]}
      - name: l_elbow_flex_joint
        type: revolute
        origin: {xyz: [0.4, 0, 0], rpy: [0, 0, 0]}
        axis: [0, 1, 0]
        limits_rad: [-2.3213, 0.0]
        velocity_rad_s: 3.3
        capsules:
          - {radius_m: 0.055, a_m: [0, 0, 0], b_m: [0, 0, 0]}
      - name: l_forearm_roll_joint
        type: continuous
        origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
        axis: [1, 0, 0]
        velocity_rad_s: 3.6
        capsules:
          - {radius_m: 0.055, a_m: [0.06, 0, 0], b_m: [0.26, 0, 0]}
      - name: l_wrist_flex_joint
        type: revolute
        origin: {xyz: [0.321, 0, 0], rpy: [0, 0, 0]}
        axis: [0, 1, 0]
        limits_rad: [-2.094, 0.0]
        velocity_rad_s: 3.078
        capsules:
          - {radius_m: 0.04, a_m: [0, 0, 0], b_m: [0, 0, 0]}
      - name: l_wrist_roll_joint
        type: continuous
        origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
        axis: [1, 0, 0]
        velocity_rad_s: 3.6
        capsules:
          - {radius_m: 0.045, a_m: [0.03, 0, 0], b_m: [0.10, 0, 0]}    # palm
          - {radius_m: 0.012, a_m: [0.10, 0, 0], b_m: [0.165, 0, 0]}   # fingers
    # Tool frame: r/l_gripper_tool_frame (0.18 m along the palm's x, between the finger tips),
    # turned so that its z is the approach direction (palm x) and its x the closing direction
    # (palm y): rpy (pi/2, 0, pi/2).
    tool_in_last_link: {xyz: [0.18, 0, 0], rpy: [1.5707963267948966, 0, 1.5707963267948966]}
  right:
    mount_in_torso: {xyz: [0, -0.188, 0], rpy: [0, 0, 0]}
    joints:
      - name: r_shoulder_pan_joint
        type: revolute
        origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
        axis: [0, 0, 1]
        limits_rad: [-2.2853981634, 0.7146018366]  # -pi/4 -+ 1.5
        velocity_rad_s: 2.088
        capsules:
          - {radius_m: 0.10, a_m: [0, 0, -0.15], b_m: [0, 0, 0.05]}
      - name: r_shoulder_lift_joint
        type: revolute
        origin: {xyz: [0.1, 0, 0], rpy: [0, 0, 0]}
        axis: [0, 1, 0]
        limits_rad: [-0.5236, 1.3963]
        velocity_rad_s: 2.082
        capsules:
          - {radius_m: 0.09, a_m: [0, 0, 0], b_m: [0, 0, 0]}
      - name: r_upper_arm_roll_joint
        type: revolute
        origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
        axis: [1, 0, 0]
        limits_rad: [-3.9, 0.8]  # -1.55 -+ 2.35
        velocity_rad_s: 3.27
        capsules:
          - {radius_m: 0.075, a_m: [0.08, 0, 0], b_m: [0.33, 0, 0]}
      - name: r_elbow_flex_joint
        type: revolute
        origin: {xyz: [0.4, 0, 0], rpy: [0, 0, 0]}
        axis: [0, 1, 0]
        limits_rad: [-2.3213, 0.0]
        velocity_rad_s: 3.3
        capsules:
          - {radius_m: 0.055, a_m: [0, 0, 0], b_m: [0, 0, 0]}
      - name: r_forearm_roll_joint
        type: continuous
        origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
        axis: [1, 0, 0]
        velocity_rad_s: 3.6
        capsules:
          - {radius_m: 0.055, a_m: [0.06, 0, 0], b_m: [0.26, 0, 0]}
      - name: r_wrist_flex_joint
        type: revolute
        origin: {xyz: [0.321, 0, 0], rpy: [0, 0, 0]}
        axis: [0, 1, 0]
        limits_rad: [-2.094, 0.0]
        velocity_rad_s: 3.078
        capsules:
          - {radius_m: 0.04, a_m: [0, 0, 0], b_m: [0, 0, 0]}
      - name: r_wrist_roll_joint
        type: continuous
        origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
        axis: [1, 0, 0]
        velocity_rad_s: 3.6
        capsules:
          - {radius_m: 0.045, a_m: [0.03, 0, 0], b_m: [0.10, 0, 0]}    # palm
          - {radius_m: 0.012, a_m: [0.10, 0, 0], b_m: [0.165, 0, 0]}   # fingers
    tool_in_last_link: {xyz: [0.18, 0, 0], rpy: [1.5707963267948966, 0, 1.5707963267948966]}

head:
  mount_in_torso: {xyz: [-0.01707, 0, 0.38145], rpy: [0, 0, 0]}
  pan:
    name: head_pan_joint
    type: revolute
    origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
    axis: [0, 0, 1]
    limits_rad: [-3.007, 3.007]
    velocity_rad_s: 6.0
  tilt:
    # Positive tilt looks down.
    name: head_tilt_joint
    type: revolute
    origin: {xyz: [0.068, 0, 0], rpy: [0, 0, 0]}
    axis: [0, 1, 0]
    limits_rad: [-0.471238, 1.39626]
    velocity_rad_s: 5.0
  # The wide stereo pair's optical frames (OpenCV convention: z out of the lens, x right, y down)
  # in head_tilt_link: head_plate_frame (0.0232, 0, 0.0645) + double_stereo_link (0, 0, 0.003)
  # + wide_stereo_link (0.045, 0.03, 0.0501) + wide_stereo_optical_frame (0, 0.045, 0.0305),
  # rpy (-pi/2, 0, -pi/2); the right camera is 0.09 m to the right of the left one.
  stereo:
    left_optical_in_tilt: {xyz: [0.0682, 0.075, 0.1481], rpy: [-1.5707963267948966, 0, -1.5707963267948966]}
    right_optical_in_tilt: {xyz: [0.0682, -0.015, 0.1481], rpy: [-1.5707963267948966, 0, -1.5707963267948966]}
