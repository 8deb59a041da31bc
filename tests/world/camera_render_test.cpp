// The world's rendered frames are what the daemon's vision must cope with: segmenting them must
// recover the cloth that was rendered.
#include "unfurl/world/camera_render.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/vision/mask_region.hpp"
#include "unfurl/vision/segmentation.hpp"
#include "unfurl/vision/silhouette.hpp"
#include "unfurl/world/motion.hpp"
#include "unfurl/world/world_garment.hpp"

namespace unfurl::world {
namespace {

double iou(const cv::Mat1b& a, const cv::Mat1b& b) {
  cv::Mat1b both, either;
  cv::bitwise_and(a, b, both);
  cv::bitwise_or(a, b, either);
  return static_cast<double>(cv::countNonZero(both)) / std::max(1, cv::countNonZero(either));
}

TEST(CameraRender, SegmentingAFrameRecoversTheRenderedCloth) {
  const char* dir = std::getenv("UNFURL_SOURCE_DIR");
  auto spec =
      garment::load_garment(std::string(dir ? dir : ".") + "/garments/test/hand_towel.yaml");
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  auto garment = make_world_garment(*spec, 9);
  ASSERT_TRUE(garment.ok()) << garment.error().message;

  // A towel hanging flat from two corners in front of the head, like the paper's two-point view.
  const Eigen::Matrix3Xd& rest = garment->mesh.mesh.rest_m;
  Eigen::Matrix3Xd hanging(3, rest.cols());
  const Eigen::Vector3d top = rest.rowwise().maxCoeff();
  const double centre_u = 0.5 * (rest.row(0).maxCoeff() + rest.row(0).minCoeff());
  for (Eigen::Index v = 0; v < rest.cols(); ++v) {
    hanging.col(v) << 0.55, rest(0, v) - centre_u, 1.45 - (top.y() - rest(1, v));
  }
  RenderScene scene;
  scene.positions_m = &hanging;
  scene.triangles = &garment->mesh.mesh.triangles;
  scene.grippers = {park_pose(kLeftGripper), park_pose(kRightGripper)};

  vision::PinholeCamera camera;
  camera.world_from_camera.linear() << 0, -0.5, 0.8660254, -1, 0, 0, 0, -0.8660254, -0.5;
  camera.world_from_camera.translation() << -0.02, 0.0, 1.5;

  const cv::Mat3b frame = render_camera_frame(camera, scene, {}, 1);
  const cv::Mat1b mask = vision::segment_garment(frame, {}, {});
  const cv::Mat1b truth = vision::render_silhouette(camera, hanging, garment->mesh.mesh.triangles);
  ASSERT_GT(cv::countNonZero(truth), 5000) << "the towel is not in view";
  EXPECT_GT(iou(mask, truth), 0.95);

  // Frames differ by their noise and lighting seed, not by content.
  const cv::Mat3b other = render_camera_frame(camera, scene, {}, 2);
  EXPECT_GT(cv::norm(frame, other, cv::NORM_L1) / frame.total(), 1.0);
  EXPECT_GT(iou(vision::segment_garment(other, {}, {}), truth), 0.95);
}

}  // namespace
}  // namespace unfurl::world
