#include "unfurl/estimate/pair_simulation_cache.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "unfurl/core/log.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/sim/table_file.hpp"

namespace unfurl::estimate {

PairSimulationCache::PairSimulationCache(double bucket_width_m, std::string persist_dir)
    : bucket_width_m_(bucket_width_m), persist_dir_(std::move(persist_dir)) {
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
  load_persisted(article, bucket);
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
  {
    std::lock_guard lock(mutex_);
    for (size_t k = 0; k < missing.size(); ++k) entries_.emplace(missing[k], std::move(results[k]));
  }
  save_persisted(article, bucket);
  return missing.size();
}

std::string PairSimulationCache::persisted_path(const CandidateArticle& article, int bucket) const {
  char fingerprint[17];
  std::snprintf(fingerprint, sizeof fingerprint, "%016llx",
                static_cast<unsigned long long>(article.mesh_fingerprint));
  const long separation_mm = std::lround(separation_of(bucket) * 1000);
  return cat(persist_dir_, "/", article.id, "-", fingerprint, "-view-", separation_mm, "mm.pairs");
}

void PairSimulationCache::load_persisted(const CandidateArticle& article, int bucket) {
  if (persist_dir_.empty()) return;
  {
    std::lock_guard lock(mutex_);
    if (!loaded_.emplace(article.mesh_fingerprint, bucket).second) return;
  }
  const std::string path = persisted_path(article, bucket);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return;
  auto table = sim::read_pair_table(path, *article.model);
  if (!table) {
    // The reader's message names the file.
    log::warning(cat("pair simulations: ", table.error().message,
                     "; not used, simulated again and replaced"));
    return;
  }
  const double separation_m = separation_of(bucket);
  std::vector<std::pair<Key, std::shared_ptr<const PairSimulation>>> read;
  read.reserve(table->records.size());
  for (size_t k = 0; k < table->records.size(); ++k) {
    const sim::PairRecord& record = table->records[k];
    if (std::abs(record.separation_m - separation_m) > 1e-6) {
      log::warning(cat("pair simulations ", path, ": record ", k, " (", record.first, ", ",
                       record.second, ") is at separation ", record.separation_m, " m, not ",
                       separation_m, " m; not used, simulated again and replaced"));
      return;
    }
    const bool optimal = record.status == sim::SolveStatus::optimal;
    if (optimal != !record.positions_m.empty()) {
      log::warning(cat("pair simulations ", path, ": record ", k, " (", record.first, ", ",
                       record.second, ") is ", optimal ? "optimal without" : "not optimal but has",
                       " positions; not used, simulated again and replaced"));
      return;
    }
    auto simulation = std::make_shared<PairSimulation>();
    simulation->status = record.status;
    simulation->separation_m = separation_m;
    if (optimal) {
      simulation->positions_m =
          Eigen::Map<const Eigen::Matrix3Xf>(record.positions_m.data(), 3, table->vertex_count);
    }
    read.emplace_back(key_of(article, record.first, record.second, bucket), std::move(simulation));
  }
  std::lock_guard lock(mutex_);
  for (auto& [key, simulation] : read) entries_.emplace(key, std::move(simulation));
}

void PairSimulationCache::save_persisted(const CandidateArticle& article, int bucket) const {
  if (persist_dir_.empty()) return;
  sim::PairTable table;
  table.vertex_count = article.vertex_count();
  {
    std::lock_guard lock(mutex_);
    for (const auto& [key, simulation] : entries_) {
      if (key.mesh != article.mesh_fingerprint || key.bucket != bucket) continue;
      sim::PairRecord record;
      record.first = key.low;
      record.second = key.high;
      record.separation_m = static_cast<float>(simulation->separation_m);
      record.status = simulation->status;
      if (simulation->status == sim::SolveStatus::optimal) {
        const Eigen::Matrix3Xf& p = simulation->positions_m;
        record.positions_m.assign(p.data(), p.data() + p.size());
      }
      table.records.push_back(std::move(record));
    }
  }
  std::sort(table.records.begin(), table.records.end(),
            [](const sim::PairRecord& a, const sim::PairRecord& b) {
              return std::tie(a.first, a.second) < std::tie(b.first, b.second);
            });
  std::error_code ec;
  std::filesystem::create_directories(persist_dir_, ec);
  // A cache that cannot be written costs the next process time, not this one its answer.
  if (auto written = sim::write_pair_table(persisted_path(article, bucket), *article.model, table);
      !written) {
    log::warning(cat("pair simulations not kept: ", written.error().message));
  }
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
