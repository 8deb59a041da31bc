// table_top_mask against pr2.yaml's table seen by camera.yaml's head camera: the top face's
// pixels and nothing beyond its edges.
#include "unfurl/daemon/table_region.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "../support/test_support.hpp"
#include "unfurl/eval/world_sequence.hpp"

namespace unfurl::daemon {
namespace {

using testing_support::require;
using testing_support::source_dir;

bool covered(const cv::Mat1b& mask, const vision::PinholeCamera& camera,
             const Eigen::Vector3d& point_m) {
  const auto px = camera.project(point_m);
  EXPECT_TRUE(px && camera.in_image(*px)) << "the test point must be in view";
  if (!px || !camera.in_image(*px)) return false;
  return mask(int(std::lround(px->y())), int(std::lround(px->x()))) != 0;
}

TEST(TableTopMask, CoversTheTopFaceAndNothingBeyondItsEdges) {
  const robot::RobotModel robot =
      require(robot::load_robot_model(source_dir() + "/firmware-config/pr2.yaml"));
  const vision::CameraCalibration calibration =
      require(vision::load_camera_calibration(source_dir() + "/firmware-config/camera.yaml"));
  const robot::OrientedBox& table = robot.table;
  const Eigen::Vector3d half = table.half_extents_m;
  // The head as the pick-up points it: at the table's middle, 25 cm in from its near edge.
  const vision::StereoRig head = require(eval::head_cameras_looking_at(
      robot, calibration.stereo, table.pose * Eigen::Vector3d(-half.x() + 0.25, 0, half.z())));
  const vision::PinholeCamera& camera = head.left;
  const cv::Mat1b mask = table_top_mask(camera, table);
  ASSERT_EQ(mask.rows, camera.height);
  ASSERT_EQ(mask.cols, camera.width);
  const auto on_top = [&](double x, double y) {
    return table.pose * Eigen::Vector3d(x, y, half.z());
  };
  EXPECT_TRUE(covered(mask, camera, on_top(0, 0)));
  EXPECT_TRUE(covered(mask, camera, on_top(-half.x() + 0.03, 0)));  // 3 cm in from the near edge
  EXPECT_TRUE(covered(mask, camera, on_top(0, half.y() - 0.03)));
  EXPECT_FALSE(covered(mask, camera, on_top(-half.x() - 0.10, 0)));  // 10 cm before the near edge
  EXPECT_FALSE(covered(mask, camera, on_top(0, half.y() + 0.10)));   // beyond a side
  // At the top's height below the near edge: where the demo's fallen t-shirt was seen.
  EXPECT_FALSE(covered(mask, camera, table.pose * Eigen::Vector3d(-half.x() - 0.02, 0, -half.z())));
  // The margin grows the face by about its width in pixels.
  const cv::Mat1b exact = table_top_mask(camera, table, 0);
  EXPECT_GT(cv::countNonZero(mask), cv::countNonZero(exact));
  EXPECT_EQ(cv::countNonZero(exact & ~mask), 0);
}

}  // namespace
}  // namespace unfurl::daemon
