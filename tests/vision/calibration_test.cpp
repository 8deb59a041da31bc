#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_camera.hpp"
#include "unfurl/core/atomic_file.hpp"
#include "unfurl/vision/camera_model.hpp"

namespace unfurl::vision {
namespace {

using testing::calibration_path;
using testing::head_calibration;

TEST(Calibration, ShippedFileLoadsAsDocumented) {
  auto loaded = load_camera_calibration(calibration_path());
  ASSERT_TRUE(loaded) << loaded.error().message;
  const StereoRig& rig = loaded->stereo;
  EXPECT_EQ(rig.left.width, 640);
  EXPECT_EQ(rig.left.height, 480);
  EXPECT_DOUBLE_EQ(rig.left.fx, 340);
  EXPECT_NEAR(rig.baseline_m(), 0.09, 1e-12);
  // The optical axis points forward and down; image right is the robot's right (world −y).
  const Eigen::Matrix3d r = rig.left.world_from_camera.linear();
  EXPECT_GT(r.col(2).x(), 0.5);
  EXPECT_LT(r.col(2).z(), 0);
  EXPECT_NEAR(r.col(0).y(), -1, 1e-12);
  EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0, 1e-14);
  EXPECT_NEAR(loaded->table.point_m.z(), 0.72, 1e-12);
  EXPECT_NEAR(loaded->table.normal.z(), 1, 1e-12);

  auto stereo = load_stereo_calibration(calibration_path());
  ASSERT_TRUE(stereo);
  EXPECT_TRUE(stereo->right.world_from_camera.isApprox(rig.right.world_from_camera));
  auto table = load_table_plane(calibration_path());
  ASSERT_TRUE(table);
  EXPECT_EQ(table->point_m, loaded->table.point_m);
}

TEST(Calibration, BothCamerasSeeTheHangingGarmentAndTheTable) {
  const StereoRig& rig = head_calibration().stereo;
  // The workspace of the issue: a garment hanging from the grippers at x ≈ 0.6 m, z 0.72–1.5 m,
  // |y| ≤ 0.45 m; the table top at z = 0.72 m, x 0.45–1.2 m, |y| ≤ 0.4 m.
  std::vector<Eigen::Vector3d> corners;
  for (double y : {-0.45, 0.45}) {
    for (double z : {0.72, 1.5}) corners.emplace_back(0.6, y, z);
  }
  for (double x : {0.45, 1.2}) {
    for (double y : {-0.4, 0.4}) corners.emplace_back(x, y, 0.72);
  }
  for (const PinholeCamera* camera : {&rig.left, &rig.right}) {
    for (const auto& corner : corners) {
      const auto pixel = camera->project(corner);
      ASSERT_TRUE(pixel) << corner.transpose();
      EXPECT_TRUE(camera->in_image(*pixel)) << corner.transpose() << " → " << pixel->transpose();
    }
  }
  // The robot's left (+y) is on the image's left.
  EXPECT_LT(rig.left.project(Eigen::Vector3d(0.6, 0.2, 1.2))->x(),
            rig.left.project(Eigen::Vector3d(0.6, -0.2, 1.2))->x());
}

class BadCalibration : public ::testing::Test {
 protected:
  // The shipped file with the first `from` replaced by `to`, loaded from a temporary copy.
  Result<CameraCalibration> load_with(const std::string& from, const std::string& to) {
    auto text = read_file(calibration_path());
    EXPECT_TRUE(text);
    std::string changed = *text;
    const auto at = changed.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) changed.replace(at, from.size(), to);
    EXPECT_TRUE(write_file_atomic(path_, changed));
    return load_camera_calibration(path_);
  }

  void TearDown() override { std::filesystem::remove(path_); }

  // Asserts the load failed and its message names the file and every fragment.
  void expect_error(const Result<CameraCalibration>& loaded,
                    std::initializer_list<std::string> fragments) {
    ASSERT_FALSE(loaded) << "accepted a bad file";
    const std::string& message = loaded.error().message;
    EXPECT_NE(message.find(path_), std::string::npos) << message;
    for (const auto& fragment : fragments) {
      EXPECT_NE(message.find(fragment), std::string::npos) << "'" << fragment << "' in " << message;
    }
  }

  std::string path_ = (std::filesystem::temp_directory_path() /
                       ("unfurl-camera-" + std::to_string(::getpid()) + "-" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml"))
                          .string();
};

TEST_F(BadCalibration, NegativeFocalLength) {
  expect_error(load_with("fx_px: 340.0", "fx_px: -340"), {"left.fx_px", "-340", "positive"});
}

TEST_F(BadCalibration, ZeroImageSize) {
  expect_error(load_with("height_px: 480", "height_px: 0"), {"left.height_px", "got 0"});
}

TEST_F(BadCalibration, FractionalImageSize) {
  expect_error(load_with("width_px: 640", "width_px: 640.5"), {"left.width_px", "640.5"});
}

TEST_F(BadCalibration, PrincipalPointOutsideTheImage) {
  expect_error(load_with("cy_px: 239.5", "cy_px: 900"), {"left.cy_px", "900"});
}

TEST_F(BadCalibration, NonOrthonormalRotation) {
  // A typo in one digit of the rotation.
  expect_error(load_with("[-1.0, 0.0, 0.0]", "[-1.0, 0.1, 0.0]"),
               {"left.world_from_camera.rotation", "not orthonormal"});
}

TEST_F(BadCalibration, ReflectionIsNotARotation) {
  expect_error(load_with("[-1.0, 0.0, 0.0]", "[1.0, 0.0, 0.0]"),
               {"left.world_from_camera.rotation", "reflection"});
}

TEST_F(BadCalibration, RotationOfTheWrongShape) {
  expect_error(load_with("[-1.0, 0.0, 0.0]", "[-1.0, 0.0]"),
               {"left.world_from_camera.rotation[1]", "3 numbers"});
}

TEST_F(BadCalibration, NotANumber) {
  expect_error(load_with("fy_px: 340.0", "fy_px: wide"), {"left.fy_px", "'wide'"});
}

TEST_F(BadCalibration, MissingField) {
  expect_error(load_with("  cx_px: 319.5\n", ""), {"left.cx_px", "missing"});
}

TEST_F(BadCalibration, UnknownFieldIsNamed) {
  expect_error(load_with("fx_px: 340.0", "fx: 340.0"), {"left.fx", "unknown field"});
}

TEST_F(BadCalibration, SwappedCamerasAreCaught) {
  expect_error(
      load_with("translation_m: [-0.02, 0.045, 1.5]", "translation_m: [-0.02, -0.135, 1.5]"),
      {"right.world_from_camera.translation_m", "swapped"});
}

TEST_F(BadCalibration, CoincidentCameras) {
  expect_error(
      load_with("translation_m: [-0.02, -0.045, 1.5]", "translation_m: [-0.02, 0.045, 1.5]"),
      {"right.world_from_camera.translation_m", "coincide"});
}

TEST_F(BadCalibration, ZeroTableNormal) {
  expect_error(load_with("normal: [0.0, 0.0, 1.0]", "normal: [0, 0, 0]"), {"table.normal", "zero"});
}

TEST_F(BadCalibration, InvalidYamlNamesTheLine) {
  expect_error(load_with("left:\n", "left: [\n"), {"not valid YAML"});
}

TEST(Calibration, MissingFileIsAnError) {
  auto loaded = load_camera_calibration("/nonexistent/camera.yaml");
  ASSERT_FALSE(loaded);
  EXPECT_NE(loaded.error().message.find("/nonexistent/camera.yaml"), std::string::npos);
}

}  // namespace
}  // namespace unfurl::vision
