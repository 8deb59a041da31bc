#include "unfurl/world/world_garment.hpp"

#include <Eigen/Geometry>
#include <random>

#include "unfurl/core/strings.hpp"

namespace unfurl::world {
namespace {

Eigen::AlignedBox2d bounds(const std::vector<Eigen::Vector2d>& polygon_m) {
  Eigen::AlignedBox2d box;
  for (const auto& p : polygon_m) box.extend(p);
  return box;
}

}  // namespace

Result<WorldGarment> make_world_garment(const garment::GarmentSpec& catalogue, std::uint64_t seed,
                                        const WorldGarmentOptions& options) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> noise(-options.measurement_noise_m,
                                               options.measurement_noise_m);
  garment::GarmentSpec actual = catalogue;
  for (const auto& name : garment::measurement_names(catalogue.type)) {
    const double delta_m = noise(rng);
    // A draw can make a proportion invalid (an inseam reaching the waist); keep the catalogue
    // value for that measurement rather than failing a seed.
    auto changed = garment::make_variant(actual, name, delta_m);
    if (changed) actual.measurements_m = changed->measurements_m;
  }
  actual.id = catalogue.id;

  auto mesh = garment::build_garment_mesh_near(actual, options.target_triangles);
  if (!mesh) return Error{cat("world garment ", catalogue.id, ": ", mesh.error().message)};
  auto catalogue_outline = garment::make_outline(catalogue);
  if (!catalogue_outline) return catalogue_outline.error();

  const Eigen::AlignedBox2d from = bounds(mesh->outline.polygon_m);
  const Eigen::AlignedBox2d to = bounds(catalogue_outline->polygon_m);
  const Eigen::Array2d scale = to.sizes().array() / from.sizes().array();

  WorldGarment world{catalogue, actual, std::move(*mesh), {}};
  world.catalogue_uv_m.resize(2, world.mesh.rest_uv_m.cols());
  for (Eigen::Index v = 0; v < world.mesh.rest_uv_m.cols(); ++v) {
    const Eigen::Array2d local = world.mesh.rest_uv_m.col(v).array() - from.min().array();
    world.catalogue_uv_m.col(v) = (to.min().array() + local * scale).matrix();
  }
  return world;
}

}  // namespace unfurl::world
