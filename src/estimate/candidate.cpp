#include "unfurl/estimate/candidate.hpp"

#include <cmath>

#include "unfurl/core/strings.hpp"
#include "unfurl/sim/table_file.hpp"

namespace unfurl::estimate {

Result<CandidateArticle> make_candidate(std::string id, sim::HangingTable hanging,
                                        std::shared_ptr<const sim::ClothModel> model) {
  const auto where = [&](const std::string& field) {
    return cat("candidate ", id, ": hanging table: ", field);
  };
  const int n = hanging.vertex_count;
  if (n <= 0) return Error{cat(where("vertex_count"), ": must be positive, got ", n)};
  if (hanging.depth_m.size() != size_t(n) * size_t(n)) {
    return Error{cat(where("depth_m"), ": ", hanging.depth_m.size(), " values for ", n,
                     " vertices (expected ", size_t(n) * size_t(n), ")")};
  }
  if (hanging.height_m.size() != size_t(n) || hanging.status.size() != size_t(n)) {
    return Error{cat(where("height_m/status"), ": ", hanging.height_m.size(), "/",
                     hanging.status.size(), " values for ", n, " vertices")};
  }
  for (int i = 0; i < n; ++i) {
    const auto status = static_cast<sim::SolveStatus>(hanging.status[i]);
    if (status != sim::SolveStatus::optimal) {
      return Error{cat(where("status"), ": held vertex ", i, ": ", sim::to_string(status),
                       " (recompute the table)")};
    }
    if (!std::isfinite(hanging.height_m[i]) || hanging.height_m[i] < 0) {
      return Error{cat(where("height_m"), ": held vertex ", i, ": ", hanging.height_m[i])};
    }
    for (int j = 0; j < n; ++j) {
      if (!std::isfinite(hanging.depth(i, j))) {
        return Error{cat(where("depth_m"), ": held vertex ", i, ", vertex ", j, ": not finite")};
      }
    }
  }
  if (model && model->vertex_count() != n) {
    return Error{cat("candidate ", id, ": model has ", model->vertex_count(),
                     " vertices, its hanging table ", n)};
  }
  const uint64_t fingerprint = model ? sim::mesh_fingerprint(*model) : 0;
  return CandidateArticle{std::move(id), std::move(hanging), std::move(model), fingerprint,
                          nullptr};
}

}  // namespace unfurl::estimate
