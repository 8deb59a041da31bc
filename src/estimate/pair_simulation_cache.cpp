#include "unfurl/estimate/pair_simulation_cache.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "unfurl/core/strings.hpp"

namespace unfurl::estimate {

PairSimulationCache::PairSimulationCache(double bucket_width_m) : bucket_width_m_(bucket_width_m) {
  if (!(bucket_width_m > 0) || !std::isfinite(bucket_width_m)) {
    throw std::invalid_argument(cat("PairSimulationCache: bucket width ", bucket_width_m));
  }
}

int PairSimulationCache::bucket_of(double separation_m) const {
  if (!(separation_m > 0) || !std::isfinite(separation_m)) {
    throw std::invalid_argument(cat("PairSimulationCache: separation ", separation_m));
  }
  return static_cast<int>(std::lround(separation_m / bucket_width_m_));
}

size_t PairSimulationCache::KeyHash::operator()(const Key& key) const {
  uint64_t h = key.mesh;
  for (uint64_t part : {uint64_t(uint32_t(key.low)), uint64_t(uint32_t(key.high)),
                        uint64_t(uint32_t(key.bucket))}) {
    h ^= part + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
  }
  return size_t(h);
}

PairSimulationCache::Key PairSimulationCache::key_of(const CandidateArticle& article, int first,
                                                     int second, int bucket) const {
  if (!article.model) {
    throw std::invalid_argument(cat("PairSimulationCache: article ", article.id, " has no model"));
  }
  return Key{article.mesh_fingerprint, std::min(first, second), std::max(first, second), bucket};
}

std::shared_ptr<const PairSimulation> PairSimulationCache::find(const CandidateArticle& article,
                                                                int first, int second,
                                                                int bucket) const {
  const Key key = key_of(article, first, second, bucket);
  std::lock_guard lock(mutex_);
  const auto found = entries_.find(key);
  return found == entries_.end() ? nullptr : found->second;
}

size_t PairSimulationCache::fill(ThreadPool& pool, const CandidateArticle& article,
                                 std::span<const std::pair<int, int>> pairs, int bucket,
                                 const sim::SolverFactory& make_solver,
                                 const std::function<void()>& simulated_one) {
  std::vector<Key> missing;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [first, second] : pairs) {
      const Key key = key_of(article, first, second, bucket);
      if (!entries_.contains(key)) missing.push_back(key);
    }
  }
  std::sort(missing.begin(), missing.end(), [](const Key& a, const Key& b) {
    return std::tie(a.low, a.high) < std::tie(b.low, b.high);
  });
  missing.erase(std::unique(missing.begin(), missing.end()), missing.end());
  if (missing.empty()) return 0;
  const double separation_m = separation_of(bucket);
  std::vector<std::shared_ptr<const PairSimulation>> results(missing.size());
  // In chunks of kChunk pairs (~1 s each on two workers): between them other work queued on the
  // pool runs — the daemon's watchdog probe (daemon/solver_pool.hpp) waited behind a cold
  // view's whole batch (minutes) and tripped the solver-pool heartbeat.
  constexpr size_t kChunk = 512;
  for (size_t begin = 0; begin < missing.size(); begin += kChunk) {
    const size_t count = std::min(kChunk, missing.size() - begin);
    sim::run_batch(pool, *article.model, make_solver, count,
                   [&, begin](size_t offset, sim::Solver& solver) {
                     const size_t k = begin + offset;
                     const std::vector<sim::GraspPoint> grasps{
                         {missing[k].low, Eigen::Vector3d(0, separation_m / 2, 0)},
                         {missing[k].high, Eigen::Vector3d(0, -separation_m / 2, 0)}};
                     const sim::SimResult result = solver.solve(grasps);
                     auto simulation = std::make_shared<PairSimulation>();
                     simulation->status = result.status;
                     simulation->separation_m = separation_m;
                     if (result.optimal())
                       simulation->positions_m = result.positions_m.cast<float>();
                     results[k] = std::move(simulation);
                     if (simulated_one) simulated_one();
                   });
  }
  std::lock_guard lock(mutex_);
  for (size_t k = 0; k < missing.size(); ++k) entries_.emplace(missing[k], std::move(results[k]));
  return missing.size();
}

size_t PairSimulationCache::size() const {
  std::lock_guard lock(mutex_);
  return entries_.size();
}

void PairSimulationCache::clear() {
  std::lock_guard lock(mutex_);
  entries_.clear();
}

Eigen::Matrix3Xd place_pair_configuration(const PairSimulation& simulation, int left_vertex,
                                          int right_vertex, const Eigen::Vector3d& left_gripper_m,
                                          const Eigen::Vector3d& right_gripper_m) {
  if (simulation.status != sim::SolveStatus::optimal || simulation.positions_m.cols() == 0) {
    throw std::invalid_argument("place_pair_configuration: simulation is not optimal");
  }
  Eigen::Vector3d across = left_gripper_m - right_gripper_m;
  across.z() = 0;
  if (across.norm() < 1e-9)
    throw std::invalid_argument("place_pair_configuration: grippers on one vertical");
  across.normalize();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d depth = across.cross(up);
  // The canonical +y holds the lower id; mirror when the lower id is in the right gripper.
  const double mirror = left_vertex < right_vertex ? 1.0 : -1.0;
  const Eigen::Vector3d midpoint = (left_gripper_m + right_gripper_m) / 2;
  Eigen::Matrix3d rotation;
  rotation.col(0) = depth;
  rotation.col(1) = mirror * across;
  rotation.col(2) = up;
  return (rotation * simulation.positions_m.cast<double>()).colwise() + midpoint;
}

}  // namespace unfurl::estimate
