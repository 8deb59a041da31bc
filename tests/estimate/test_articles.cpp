#include "test_articles.hpp"

#include <gtest/gtest.h>

#include "../support/test_support.hpp"

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>

#include "unfurl/core/thread_pool.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/sim/cloth_model.hpp"
#include "unfurl/sim/tables.hpp"

namespace unfurl::estimate::testing {

namespace {

using testing_support::require;
using testing_support::source_dir;

CandidateArticle simulate(const garment::GarmentSpec& spec, ThreadPool& pool) {
  const auto mesh = require(garment::build_garment_mesh_near(spec, 100));
  auto model = std::make_shared<const sim::ClothModel>(
      require(sim::ClothModel::create(mesh.mesh, 1.03, spec.id)));
  return require(make_candidate(
      spec.id, sim::compute_hanging_table(pool, *model, sim::ipm_solver_factory()), model));
}

std::vector<CandidateArticle> make_towels() {
  const auto towel =
      require(garment::load_garment(source_dir() + "/garments/test/hand_towel.yaml"));
  const auto narrow = require(garment::make_variant(towel, "width_m", -0.25));
  const auto small = require(garment::make_variant(narrow, "length_m", -0.50));
  const auto wide = require(garment::make_variant(towel, "width_m", +0.20));
  const auto large = require(garment::make_variant(wide, "length_m", +0.30));
  ThreadPool pool(2);
  std::vector<CandidateArticle> towels;
  for (const auto* spec : {&towel, &small, &large}) towels.push_back(simulate(*spec, pool));
  return towels;
}

std::vector<CandidateArticle> make_close_towels() {
  const auto towel =
      require(garment::load_garment(source_dir() + "/garments/test/hand_towel.yaml"));
  const auto longer = require(garment::make_variant(towel, "length_m", +0.10));
  ThreadPool pool(2);
  return {towels().front(), simulate(longer, pool)};
}

}  // namespace

const std::vector<CandidateArticle>& close_towels() {
  static const std::vector<CandidateArticle> cached = make_close_towels();
  return cached;
}

const std::vector<CandidateArticle>& towels() {
  static const std::vector<CandidateArticle> cached = make_towels();
  return cached;
}

CandidateArticle hand_built(const std::vector<std::vector<float>>& depths_m) {
  sim::HangingTable table;
  const int n = static_cast<int>(depths_m.size());
  table.vertex_count = n;
  for (const auto& row : depths_m) {
    if (int(row.size()) != n) throw std::invalid_argument("hand_built: table not square");
    table.depth_m.insert(table.depth_m.end(), row.begin(), row.end());
    table.height_m.push_back(*std::max_element(row.begin(), row.end()));
  }
  table.status.assign(size_t(n), uint8_t(sim::SolveStatus::optimal));
  return require(make_candidate("hand_built", std::move(table)));
}

}  // namespace unfurl::estimate::testing
