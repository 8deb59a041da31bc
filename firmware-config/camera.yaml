# Calibration of the PR2 head's wide stereo pair and of the table top (read by
# unfurl::vision::load_camera_calibration, include/unfurl/vision/camera_model.hpp).
#
# Conventions
# - world frame = the robot base: x forward, y left, z up; metres.
# - camera frame = OpenCV: origin at the optical centre, z forward along the optical axis, x right
#   and y down in the image.
# - world_from_camera maps camera-frame points to the world: p_world = rotation · p_camera +
#   translation_m. `rotation` is row-major (its columns are the camera's x, y, z axes written in
#   the world frame) and must be orthonormal with determinant +1 (checked to 1e-6).
# - pixels: (u, v) = (column, row), integer coordinates at pixel centres; fx_px, fy_px, cx_px,
#   cy_px in pixels. Images are rectified (no distortion terms): the PR2's wide stereo driver
#   publishes rectified frames and the world renders ideal ones.
# - `right` must sit along the left camera's +x (the robot's right, world −y).
#
# Values: 640×480, fx = fy = 340 px (86° horizontal, 70° vertical field of view), baseline
# 0.09 m, optical centres at (−0.02, ±0.045, 1.5) m and the head pitched 30° down. That sees a
# garment hanging from the grippers at x ≈ 0.6 m, z 0.72–1.55 m, across y = ±0.45 m, and the
# table top (z = 0.72 m, x 0.45–1.2 m) in front (tests/vision/calibration_test.cpp checks it).
# Camera axes in the world: x = (0, −1, 0), y = (−sin 30°, 0, −cos 30°), z = (cos 30°, 0, −sin 30°).

left:
  width_px: 640
  height_px: 480
  fx_px: 340.0
  fy_px: 340.0
  cx_px: 319.5
  cy_px: 239.5
  world_from_camera:
    rotation:
      - [0.0, -0.5, 0.8660254037844386]
      - [-1.0, 0.0, 0.0]
      - [0.0, -0.8660254037844386, -0.5]
    translation_m: [-0.02, 0.045, 1.5]

right:
  width_px: 640
  height_px: 480
  fx_px: 340.0
  fy_px: 340.0
  cx_px: 319.5
  cy_px: 239.5
  world_from_camera:
    rotation:
      - [0.0, -0.5, 0.8660254037844386]
      - [-1.0, 0.0, 0.0]
      - [0.0, -0.8660254037844386, -0.5]
    translation_m: [-0.02, -0.045, 1.5]

# The table top: a point on it and its normal (world frame; the normal is made unit length and
# pointing up when loaded).
table:
  point_m: [0.8, 0.0, 0.72]
  normal: [0.0, 0.0, 1.0]
