// Candidate articles from garment files: the mesh the estimator simulates (the paper's size,
// ~300 triangles), its cloth model and its hanging table, computed on the solver pool or read
// from a table cache directory (sim/table_file.hpp, checked against the mesh's fingerprint, so
// a changed garment file or mesher never reuses a stale table).
#pragma once

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/candidate.hpp"
#include "unfurl/garment/garment_spec.hpp"

namespace unfurl::estimate {

struct CandidateOptions {
  int target_triangles = 300;  // the paper's meshes had about 300
  double sigma = 1.03;
  // Where hanging tables are kept (<id>-<fingerprint>.hanging); empty: compute, keep nothing.
  std::string table_cache_dir;
};

// One candidate. Errors name the garment (meshing, a table that did not solve, a cache file that
// cannot be written).
Result<CandidateArticle> build_candidate(const garment::GarmentSpec& spec, ThreadPool& pool,
                                         const CandidateOptions& options = {});

// Every spec in order; `progress(done, total, id)` after each (may be empty).
Result<std::vector<CandidateArticle>> build_candidates(
    std::span<const garment::GarmentSpec> specs, ThreadPool& pool,
    const CandidateOptions& options = {},
    const std::function<void(size_t, size_t, const std::string&)>& progress = {});

}  // namespace unfurl::estimate
