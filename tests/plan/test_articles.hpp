// A simulated article for the planner tests: a small towel (0.25 × 0.40 m, ~100 triangles) with
// its geodesics, its hanging table and its complete pair table (every pair solved with the IPM
// solver), computed once per test binary (a few seconds on two threads).
#pragma once

#include <Eigen/Core>

#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/sim/tables.hpp"

namespace unfurl::plan::testing {

struct SimulatedArticle {
  garment::GarmentMesh garment;
  Eigen::MatrixXd geodesic_m;
  sim::HangingTable hanging;
  sim::PairTable pairs;

  int landmark(const std::string& name) const { return garment.landmarks.at(name); }
  // The record of the unordered pair {a, b} (the table is complete and in order).
  const sim::PairRecord& record(int a, int b) const;
};

const SimulatedArticle& small_towel();

}  // namespace unfurl::plan::testing
