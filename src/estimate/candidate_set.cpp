#include "unfurl/estimate/candidate_set.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "unfurl/core/strings.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/sim/cloth_model.hpp"
#include "unfurl/sim/table_file.hpp"
#include "unfurl/sim/tables.hpp"

namespace unfurl::estimate {

Result<CandidateArticle> build_candidate(const garment::GarmentSpec& spec, ThreadPool& pool,
                                         const CandidateOptions& options) {
  auto mesh = garment::build_garment_mesh_near(spec, options.target_triangles);
  if (!mesh) return Error{cat("candidate ", spec.id, ": ", mesh.error().message)};
  auto garment = std::make_shared<const garment::GarmentMesh>(std::move(mesh).value());
  auto model = sim::ClothModel::create(garment->mesh, options.sigma, spec.id);
  if (!model) return Error{cat("candidate ", spec.id, ": ", model.error().message)};
  auto shared_model = std::make_shared<const sim::ClothModel>(std::move(model).value());

  std::string cache_path;
  if (!options.table_cache_dir.empty()) {
    char fingerprint[17];
    std::snprintf(fingerprint, sizeof fingerprint, "%016llx",
                  static_cast<unsigned long long>(sim::mesh_fingerprint(*shared_model)));
    cache_path = cat(options.table_cache_dir, "/", spec.id, "-", fingerprint, ".hanging");
  }
  std::optional<sim::HangingTable> table;
  if (!cache_path.empty() && std::filesystem::exists(cache_path)) {
    // A cached table that does not read back (truncated, another mesh) is recomputed, not used.
    if (auto cached = sim::read_hanging_table(cache_path, *shared_model))
      table = std::move(*cached);
  }
  if (!table) {
    table = sim::compute_hanging_table(pool, *shared_model, sim::ipm_solver_factory());
    if (!cache_path.empty()) {
      std::error_code ignored;
      std::filesystem::create_directories(options.table_cache_dir, ignored);
      if (auto written = sim::write_hanging_table(cache_path, *shared_model, *table); !written) {
        return Error{cat("candidate ", spec.id, ": ", written.error().message)};
      }
    }
  }
  auto candidate = make_candidate(spec.id, std::move(*table), shared_model);
  if (!candidate) return candidate.error();
  candidate->garment = std::move(garment);
  return candidate;
}

Result<std::vector<CandidateArticle>> build_candidates(
    std::span<const garment::GarmentSpec> specs, ThreadPool& pool, const CandidateOptions& options,
    const std::function<void(size_t, size_t, const std::string&)>& progress) {
  std::vector<CandidateArticle> candidates;
  for (const auto& spec : specs) {
    auto candidate = build_candidate(spec, pool, options);
    if (!candidate) return candidate.error();
    candidates.push_back(std::move(candidate).value());
    if (progress) progress(candidates.size(), specs.size(), spec.id);
  }
  return candidates;
}

}  // namespace unfurl::estimate
