// unfurl-tables: the simulation tables of one article (sim/tables.hpp), on the solver pool.
//
//   unfurl-tables --garment FILE.yaml --out DIR [--threads 2] [--shard K/N]
//                 [--area-cm2 15 | --triangles 300]
//
// Writes DIR/<id>.hanging.tbl (single-point table) and DIR/<id>.pairs.<K>-of-<N>.tbl (this
// shard's two-point grasps), atomically, and prints a JSON summary. Shards are disjoint and their
// union is the whole table, so a batch scheduler can run K = 0..N-1 on different machines.
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "unfurl/core/strings.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/garment/geodesic.hpp"
#include "unfurl/sim/table_file.hpp"
#include "unfurl/sim/tables.hpp"

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int fail(const std::string& message) {
  std::cerr << "unfurl-tables: " << message << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Compute an article's single-point and two-point simulation tables"};
  std::string garment_path, out_dir, shard_text = "0/1";
  int threads = 2;
  double area_cm2 = 15;
  app.add_option("--garment", garment_path, "garment file (YAML)")->required();
  app.add_option("--out", out_dir, "output directory (created if missing)")->required();
  app.add_option("--threads", threads, "solver threads")->check(CLI::Range(1, 64));
  app.add_option("--shard", shard_text, "K/N: compute only shard K of N of the pair table");
  int triangles = 0;
  auto* area_option = app.add_option("--area-cm2", area_cm2, "maximum triangle area, cm²");
  app.add_option("--triangles", triangles, "mesh with about this many triangles instead")
      ->excludes(area_option);
  CLI11_PARSE(app, argc, argv);

  const auto start = std::chrono::steady_clock::now();
  auto shard = unfurl::sim::parse_shard(shard_text);
  if (!shard) return fail(shard.error().message);
  auto spec = unfurl::garment::load_garment(garment_path);
  if (!spec) return fail(spec.error().message);
  auto garment = triangles > 0 ? unfurl::garment::build_garment_mesh_near(*spec, triangles)
                               : unfurl::garment::build_garment_mesh(*spec, area_cm2 * 1e-4);
  if (!garment) return fail(garment.error().message);
  auto model = unfurl::sim::ClothModel::create(garment->mesh, 1.03, spec->id);
  if (!model) return fail(model.error().message);
  if (::mkdir(out_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    return fail(unfurl::cat("Failed to create ", out_dir, ": ", std::strerror(errno)));
  }

  unfurl::ThreadPool pool(threads);
  auto geodesic = unfurl::garment::geodesic_distances(garment->mesh, &pool);
  if (!geodesic) return fail(geodesic.error().message);
  const double geodesic_s = seconds_since(start);

  const auto factory = unfurl::sim::ipm_solver_factory();
  const auto hanging_start = std::chrono::steady_clock::now();
  const auto hanging = unfurl::sim::compute_hanging_table(pool, *model, factory);
  const double hanging_s = seconds_since(hanging_start);
  int hanging_optimal = 0;
  for (auto s : hanging.status) hanging_optimal += s == uint8_t(unfurl::sim::SolveStatus::optimal);

  const bool tty = isatty(STDERR_FILENO);
  std::mutex progress_mutex;
  size_t last_percent = 0;
  const auto pairs_start = std::chrono::steady_clock::now();
  const auto pairs = unfurl::sim::compute_pair_table(
      pool, *model, factory, hanging, [&](int i, int j) { return (*geodesic)(i, j); }, *shard,
      [&](size_t done, size_t total) {
        const size_t percent = 100 * done / std::max<size_t>(total, 1);
        std::lock_guard lock(progress_mutex);
        if (percent == last_percent && done != total) return;
        if (!tty && percent % 10 != 0 && done != total) return;
        last_percent = percent;
        std::cerr << (tty ? "\r" : "") << "unfurl-tables: " << spec->id << " pairs " << done << "/"
                  << total << " (" << percent << "%, " << int(seconds_since(pairs_start)) << " s)"
                  << (tty && done != total ? "" : "\n");
      });
  const double pairs_s = seconds_since(pairs_start);
  std::map<std::string, int> status_counts;
  for (const auto& r : pairs.records) ++status_counts[unfurl::sim::to_string(r.status)];

  const std::string hanging_path = out_dir + "/" + spec->id + ".hanging.tbl";
  const std::string pairs_path =
      unfurl::cat(out_dir, "/", spec->id, ".pairs.", shard->index, "-of-", shard->count, ".tbl");
  if (auto s = unfurl::sim::write_hanging_table(hanging_path, *model, hanging); !s) {
    return fail(s.error().message);
  }
  if (auto s = unfurl::sim::write_pair_table(pairs_path, *model, pairs); !s) {
    return fail(s.error().message);
  }
  nlohmann::json summary{{"garment", spec->id},
                         {"vertices", model->vertex_count()},
                         {"triangles", model->triangle_count()},
                         {"threads", threads},
                         {"shard", shard_text},
                         {"geodesic_s", geodesic_s},
                         {"hanging",
                          {{"solves", hanging.vertex_count},
                           {"optimal", hanging_optimal},
                           {"wall_s", hanging_s},
                           {"file", hanging_path}}},
                         {"pairs",
                          {{"total_pairs", unfurl::sim::pair_count(model->vertex_count())},
                           {"in_shard", pairs.records.size()},
                           {"status", status_counts},
                           {"wall_s", pairs_s},
                           {"file", pairs_path}}},
                         {"wall_s", seconds_since(start)}};
  std::cout << summary.dump(2) << "\n";
  return 0;
}
