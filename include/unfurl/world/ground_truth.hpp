// What the world knows and the daemon must not: which points of the garment each gripper holds.
// For tests and evaluation only (a separate channel/file, never the camera or the bus).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/world/cloth_world.hpp"
#include "unfurl/world/world_garment.hpp"

namespace unfurl::world {

struct HeldPoint {
  int world_vertex = -1;
  garment::Sheet sheet = garment::Sheet::outline;
  Eigen::Vector2d catalogue_uv_m = Eigen::Vector2d::Zero();  // rest shape of the catalogue outline
};

struct GroundTruth {
  double time_s = 0;
  std::array<std::vector<HeldPoint>, 2> held;  // per gripper, nearest the tool point first
  std::array<Eigen::Vector3d, 2> gripper_position_m{Eigen::Vector3d::Zero(),
                                                    Eigen::Vector3d::Zero()};
  double max_stretch = 1;
  // Where the cloth is (world frame): its bounding box and the fraction of its vertices lying on
  // the table top (motion.hpp's fraction_on_table), so that a run that lost the garment says where.
  Eigen::Vector3d cloth_min_m = Eigen::Vector3d::Zero(), cloth_max_m = Eigen::Vector3d::Zero();
  double on_table_fraction = 0;
  // The cloth's lowest vertex (its z is cloth_min_m.z()) in the same rest-shape terms as a held
  // point, so that it maps onto any mesh of the garment: the point a lowest-point grasp goes for.
  HeldPoint lowest_point;
};

GroundTruth ground_truth(const ClothWorld& world, const WorldGarment& garment);

// The estimator's vertex nearest to a held point, on the same sheet where that sheet exists in
// `model` (outline points match any sheet): how a world grasp maps onto any mesh of the garment.
int nearest_model_vertex(const garment::GarmentMesh& model, const HeldPoint& point);

std::string to_json(const GroundTruth& truth);

}  // namespace unfurl::world
