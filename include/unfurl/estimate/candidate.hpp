// A candidate article of the HMM (§IV: the set A): its name and the simulation tables the
// transition and observation models read. The hanging table must be complete — every held vertex
// solved to optimality — because a row that failed has no depths to take a softmax of and no
// h_sim to compare a height with; a table with failed rows is recomputed, not half-used.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "unfurl/core/result.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/sim/cloth_model.hpp"
#include "unfurl/sim/tables.hpp"

namespace unfurl::estimate {

struct CandidateArticle {
  std::string id;
  sim::HangingTable hanging;  // §IV-A depths d_ij and §IV-B heights h_sim(i)
  // The mesh the tables were computed on: the contour update (§IV-C) simulates two-point grasps
  // on it and renders its triangles. Null for a candidate made of tables only (the one-gripper
  // updates need nothing else).
  std::shared_ptr<const sim::ClothModel> model;
  uint64_t mesh_fingerprint = 0;  // sim::mesh_fingerprint(*model), 0 without a model
  // The garment mesh the model was made from (landmarks, rest coordinates, sheets), or null.
  std::shared_ptr<const garment::GarmentMesh> garment;

  int vertex_count() const { return hanging.vertex_count; }
};

// Fails (naming the article, the field and the vertex) when the table's sizes disagree with its
// vertex count, a row did not solve to optimality, a depth or height is not finite, or the model
// has another vertex count than the table.
Result<CandidateArticle> make_candidate(std::string id, sim::HangingTable hanging,
                                        std::shared_ptr<const sim::ClothModel> model = nullptr);

}  // namespace unfurl::estimate
