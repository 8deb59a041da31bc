// The world's own copy of a garment: not the estimator's model (issue #3 §3). Its dimensions are
// the catalogue's plus tape-measure noise, and its triangulation is finer and independent of the
// one the estimator simulates, so the estimator never sees its own mesh.
//
// Ground truth is expressed in the garment's rest-shape coordinates (sheet + 2D point of the
// *catalogue* outline), so it maps onto any mesh of that garment, whatever its triangulation.
#pragma once

#include <cstdint>

#include "unfurl/core/result.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"

namespace unfurl::world {

struct WorldGarmentOptions {
  // Each measurement is perturbed by a uniform draw in ±measurement_noise_m (seeded).
  double measurement_noise_m = 0.015;
  // The world mesh aims at this many triangles (two-sided). The estimator's meshes have ~300;
  // the world's are twice as fine, which MuJoCo still runs faster than real time (MEASURED.md).
  int target_triangles = 600;
};

struct WorldGarment {
  garment::GarmentSpec catalogue;  // what the user measured (the estimator's candidate)
  garment::GarmentSpec actual;     // the noisy dimensions the world's cloth really has
  garment::GarmentMesh mesh;       // the world's triangulation of `actual`
  // Rest coordinates of each world vertex mapped into the catalogue outline's frame: the actual
  // outline is scaled per axis onto the catalogue one, so "the left shoulder" stays the left
  // shoulder whatever the noise.
  Eigen::Matrix2Xd catalogue_uv_m;
};

Result<WorldGarment> make_world_garment(const garment::GarmentSpec& catalogue, std::uint64_t seed,
                                        const WorldGarmentOptions& options = {});

}  // namespace unfurl::world
