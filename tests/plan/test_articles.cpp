#include "test_articles.hpp"

#include <algorithm>
#include <stdexcept>

#include "test_meshes.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/garment/geodesic.hpp"
#include "unfurl/sim/cloth_model.hpp"

namespace unfurl::plan::testing {

namespace {

SimulatedArticle simulate(const garment::GarmentSpec& spec, int triangles) {
  SimulatedArticle article;
  article.garment = require(garment::build_garment_mesh_near(spec, triangles));
  ThreadPool pool(2);
  article.geodesic_m = require(garment::geodesic_distances(article.garment.mesh, &pool));
  const auto model = require(sim::ClothModel::create(article.garment.mesh, 1.03, spec.id));
  const auto factory = sim::ipm_solver_factory();
  article.hanging = sim::compute_hanging_table(pool, model, factory);
  const Eigen::MatrixXd& geodesic = article.geodesic_m;
  article.pairs = sim::compute_pair_table(pool, model, factory, article.hanging,
                                          [&](int i, int j) { return geodesic(i, j); }, {0, 1});
  return article;
}

}  // namespace

const sim::PairRecord& SimulatedArticle::record(int a, int b) const {
  const int i = std::min(a, b), j = std::max(a, b);
  const int n = pairs.vertex_count;
  const size_t number = size_t(i) * (2 * n - i - 1) / 2 + size_t(j - i - 1);
  const auto& r = pairs.records.at(number);
  if (r.first != i || r.second != j) throw std::logic_error("pair table out of order");
  return r;
}

const SimulatedArticle& small_towel() {
  static const SimulatedArticle cached = [] {
    const auto towel =
        require(garment::load_garment(source_dir() + "/garments/test/hand_towel.yaml"));
    const auto narrow = require(garment::make_variant(towel, "width_m", -0.25));
    const auto small = require(garment::make_variant(narrow, "length_m", -0.50));
    return simulate(small, 100);
  }();
  return cached;
}

}  // namespace unfurl::plan::testing
