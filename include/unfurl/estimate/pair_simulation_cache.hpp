// The two-point simulations of the contour update (§IV-C), cached by (article's mesh, unordered
// pair, separation bucket) so that a grasp state costs one simulation per separation however
// often it is scored (issue #4 §3). The robot sets the separation itself, so observations within
// one run share a bucket, and runs on the same garments reuse each other's simulations. With a
// directory, the cache also persists: a view's pairs are written there (one pair-table file per
// article and bucket, sim/table_file.hpp) and read back by the next process, so only the first run
// on an article pays for its view's simulations (minutes for seven articles).
//
// Canonical frame of a cached configuration: the lower vertex id held at (0, +s/2, 0), the other at
// (0, −s/2, 0), s the bucket's separation, z up. Both grasps lie in the plane x = 0, so the
// optimum lies in it too (solver.hpp); place_pair_configuration() moves it to the real grippers.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>

#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/candidate.hpp"
#include "unfurl/sim/tables.hpp"

namespace unfurl::estimate {

struct PairSimulation {
  sim::SolveStatus status = sim::SolveStatus::numerical_failure;
  double separation_m = 0;       // what it was solved at: the bucket's separation
  Eigen::Matrix3Xf positions_m;  // canonical frame; empty unless status is optimal
};

class PairSimulationCache {
 public:
  // Bucket k holds separations in [(k − ½)·w, (k + ½)·w) and is simulated at k·w. 1 cm moves a
  // hanging hem by about a pixel at the working distance, below the contour's noise.
  // `persist_dir` empty: in memory only. Otherwise fill() reads `persisted_path()` the first
  // time it sees an (article, bucket) and writes it back, merged, after simulating pairs it
  // lacked; a file that does not read back (truncated, another mesh, another bucket) is logged,
  // ignored and replaced.
  explicit PairSimulationCache(double bucket_width_m = 0.01, std::string persist_dir = {});

  double bucket_width_m() const { return bucket_width_m_; }
  int bucket_of(double separation_m) const;
  double separation_of(int bucket) const { return bucket * bucket_width_m_; }

  // The cached simulation of {first, second} (either order) at `bucket`, or null.
  std::shared_ptr<const PairSimulation> find(const CandidateArticle& article, int first, int second,
                                             int bucket) const;
  // Simulates, on the pool (one solver per worker), every pair of `pairs` not yet cached at
  // `bucket` and caches the results, failures included (a failure is an answer, not retried).
  // Returns the number simulated. The article must have a model (std::invalid_argument).
  // `simulated_one` (may be empty) is called from the pool's workers after each simulation.
  size_t fill(ThreadPool& pool, const CandidateArticle& article,
              std::span<const std::pair<int, int>> pairs, int bucket,
              const sim::SolverFactory& make_solver,
              const std::function<void()>& simulated_one = {});

  size_t size() const;
  void clear();

  // <persist_dir>/<article id>-<mesh fingerprint>-view-<separation in mm>mm.pairs
  std::string persisted_path(const CandidateArticle& article, int bucket) const;

 private:
  struct Key {
    uint64_t mesh = 0;
    int low = 0, high = 0, bucket = 0;
    friend bool operator==(const Key&, const Key&) = default;
  };
  struct KeyHash {
    size_t operator()(const Key& key) const;
  };
  Key key_of(const CandidateArticle& article, int first, int second, int bucket) const;
  // Reads the persisted bucket once per process (no-op without a directory).
  void load_persisted(const CandidateArticle& article, int bucket);
  void save_persisted(const CandidateArticle& article, int bucket) const;

  double bucket_width_m_;
  std::string persist_dir_;
  std::set<std::pair<uint64_t, int>> loaded_;  // (mesh, bucket) read from persist_dir_ or tried
  mutable std::mutex mutex_;
  std::unordered_map<Key, std::shared_ptr<const PairSimulation>, KeyHash> entries_;
};

// The cached canonical configuration moved to the grippers: the vertex `left_vertex` at the
// left gripper, `right_vertex` at the right one (either may be the lower id: the configuration is
// mirrored through the plane between them when needed, which the strain limits do not see), the
// pair's midpoint at the grippers' midpoint, its +y along the horizontal direction from the right
// gripper to the left. Requires an optimal simulation.
Eigen::Matrix3Xd place_pair_configuration(const PairSimulation& simulation, int left_vertex,
                                          int right_vertex, const Eigen::Vector3d& left_gripper_m,
                                          const Eigen::Vector3d& right_gripper_m);

}  // namespace unfurl::estimate
