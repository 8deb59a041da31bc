#include "unfurl/world/ground_truth.hpp"

#include <limits>
#include <nlohmann/json.hpp>

#include "unfurl/world/motion.hpp"

namespace unfurl::world {

GroundTruth ground_truth(const ClothWorld& world, const WorldGarment& garment) {
  GroundTruth truth;
  truth.time_s = world.time_s();
  truth.max_stretch = world.max_stretch();
  const Eigen::Matrix3Xd positions = world.positions_m();
  if (positions.cols() > 0) {
    truth.cloth_min_m = positions.rowwise().minCoeff();
    truth.cloth_max_m = positions.rowwise().maxCoeff();
    Eigen::Index lowest = 0;
    positions.row(2).minCoeff(&lowest);
    truth.lowest_point = {int(lowest), garment.mesh.sheet[size_t(lowest)],
                          garment.catalogue_uv_m.col(lowest)};
  }
  truth.on_table_fraction = fraction_on_table(world);
  for (int g = 0; g < 2; ++g) {
    truth.gripper_position_m[g] = world.gripper_pose(g).translation();
    for (int v : world.grasp(g).vertices) {
      truth.held[g].push_back({v, garment.mesh.sheet[v], garment.catalogue_uv_m.col(v)});
    }
  }
  return truth;
}

int nearest_model_vertex(const garment::GarmentMesh& model, const HeldPoint& point) {
  int best = -1;
  double best_m = std::numeric_limits<double>::infinity();
  for (int v = 0; v < model.mesh.vertex_count(); ++v) {
    const garment::Sheet sheet = model.sheet[v];
    // An outline point of the world may fall just inside either sheet of the model and vice
    // versa; only front/back mismatches are excluded.
    const bool compatible = sheet == garment::Sheet::outline ||
                            point.sheet == garment::Sheet::outline || sheet == point.sheet;
    if (!compatible) continue;
    const double distance_m = (model.rest_uv_m.col(v) - point.catalogue_uv_m).norm();
    if (distance_m < best_m) {
      best_m = distance_m;
      best = v;
    }
  }
  return best;
}

std::string to_json(const GroundTruth& truth) {
  nlohmann::json out;
  out["time_s"] = truth.time_s;
  out["max_stretch"] = truth.max_stretch;
  const auto xyz = [](const Eigen::Vector3d& p) { return nlohmann::json{p.x(), p.y(), p.z()}; };
  out["cloth"] = {
      {"min_m", xyz(truth.cloth_min_m)},
      {"max_m", xyz(truth.cloth_max_m)},
      {"on_table_fraction", truth.on_table_fraction},
      {"lowest_point",
       {{"world_vertex", truth.lowest_point.world_vertex},
        {"sheet", std::string(garment::to_string(truth.lowest_point.sheet))},
        {"uv_m", {truth.lowest_point.catalogue_uv_m.x(), truth.lowest_point.catalogue_uv_m.y()}}}}};
  const char* names[2] = {"left", "right"};
  for (int g = 0; g < 2; ++g) {
    const Eigen::Vector3d& p = truth.gripper_position_m[g];
    out["gripper_position_m"][names[g]] = xyz(p);
    auto& held = out["held"][names[g]];
    held = nlohmann::json::array();
    for (const auto& p : truth.held[g]) {
      held.push_back({{"world_vertex", p.world_vertex},
                      {"sheet", std::string(garment::to_string(p.sheet))},
                      {"uv_m", {p.catalogue_uv_m.x(), p.catalogue_uv_m.y()}}});
    }
  }
  return out.dump();
}

}  // namespace unfurl::world
