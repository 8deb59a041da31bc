// The simulator benchmark of issue #2: our interior-point method against SDPA on identical
// two-point problems of every test garment at the paper's mesh size (~300 triangles), one
// thread each, in the same run; then the single-point table and `unfurl-tables` on 2 threads.
// Figures, not pass/fail. Run through `make bench` (which sets OPENBLAS_NUM_THREADS=1 for SDPA).
//
//   sim_bench [--garments garments/test] [--problems 50] [--triangles 300] [--tables tshirt_m]
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "unfurl/core/strings.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/garment/geodesic.hpp"
#include "unfurl/sim/ipm_solver.hpp"
#include "unfurl/sim/sdpa_solver.hpp"
#include "unfurl/sim/tables.hpp"

namespace {

using namespace unfurl;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"IPM vs SDPA on identical cloth problems; table timings"};
  std::string garments_dir = "garments/test", tables_garment = "tshirt_m";
  int problems = 50, triangles = 300;
  app.add_option("--garments", garments_dir, "garment directory");
  app.add_option("--problems", problems, "two-point problems per garment");
  app.add_option("--triangles", triangles, "mesh size (about this many triangles)");
  app.add_option("--tables", tables_garment, "garment id for the table timings ('' to skip)");
  CLI11_PARSE(app, argc, argv);

  auto specs = garment::load_garment_dir(garments_dir);
  if (!specs) {
    std::cerr << "sim_bench: " << specs.error().message << "\n";
    return 1;
  }
  std::printf("IPM (ours, 1 thread) vs SDPA 7.3 (1 thread) on %d two-point problems per garment\n",
              problems);
  std::printf(
      "| garment | triangles | IPM sims/s | SDPA sims/s | ratio | IPM Newton steps (mean) "
      "| worst rel. objective diff | status disagreements |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  double total_ipm_s = 0, total_sdpa_s = 0, worst_overall = 0;
  int total_problems = 0;
  std::mt19937 rng(4242);
  for (const auto& spec : *specs) {
    auto mesh = garment::build_garment_mesh_near(spec, triangles);
    if (!mesh) {
      std::cerr << "sim_bench: " << mesh.error().message << "\n";
      return 1;
    }
    auto model = sim::ClothModel::create(mesh->mesh, 1.03, spec.id).value();
    std::uniform_int_distribution<int> vertex(0, model.vertex_count() - 1);
    std::uniform_real_distribution<double> fraction(0.3, 0.9);
    std::vector<std::vector<sim::GraspPoint>> batch;
    while (int(batch.size()) < problems) {
      const int a = vertex(rng), b = vertex(rng);
      if (a == b) continue;
      const double geodesic = garment::geodesic_distances_from(mesh->mesh, a).value()[b];
      const double sep = fraction(rng) * 1.03 * geodesic;
      batch.push_back({{a, {0, sep / 2, 0}}, {b, {0, -sep / 2, 0}}});
    }
    sim::IpmSolver ipm(model);
    sim::SdpaSolver sdpa(model);
    std::vector<sim::SimResult> ours, theirs;
    auto start = Clock::now();
    for (const auto& g : batch) ours.push_back(ipm.solve(g));
    const double ipm_s = seconds_since(start);
    start = Clock::now();
    for (const auto& g : batch) theirs.push_back(sdpa.solve(g));
    const double sdpa_s = seconds_since(start);
    double worst = 0, steps = 0;
    int disagreements = 0;
    for (size_t k = 0; k < batch.size(); ++k) {
      steps += ours[k].iterations;
      if (ours[k].status != theirs[k].status) ++disagreements;
      if (ours[k].optimal() && theirs[k].optimal()) {
        worst = std::max(worst, std::abs(ours[k].objective_m - theirs[k].objective_m) /
                                    std::abs(theirs[k].objective_m));
      }
    }
    std::printf("| %s | %d | %.1f | %.2f | %.0f× | %.1f | %.1e | %d |\n", spec.id.c_str(),
                model.triangle_count(), problems / ipm_s, problems / sdpa_s, sdpa_s / ipm_s,
                steps / problems, worst, disagreements);
    std::fflush(stdout);
    total_ipm_s += ipm_s;
    total_sdpa_s += sdpa_s;
    total_problems += problems;
    worst_overall = std::max(worst_overall, worst);
  }
  std::printf("| **all** | | %.1f | %.2f | **%.0f×** | | %.1e | |\n\n",
              total_problems / total_ipm_s, total_problems / total_sdpa_s,
              total_sdpa_s / total_ipm_s, worst_overall);

  if (tables_garment.empty()) return 0;
  const std::string path = garments_dir + "/" + tables_garment + ".yaml";
  auto spec = garment::load_garment(path);
  if (!spec) {
    std::cerr << "sim_bench: " << spec.error().message << "\n";
    return 1;
  }
  auto mesh = garment::build_garment_mesh_near(*spec, triangles).value();
  auto model = sim::ClothModel::create(mesh.mesh, 1.03, spec->id).value();
  for (int threads : {1, 2}) {
    ThreadPool pool(threads);
    const auto start = Clock::now();
    const auto table = sim::compute_hanging_table(pool, model, sim::ipm_solver_factory());
    std::printf("single-point table, %s (%d vertices, %d triangles), %d thread%s: %.2f s\n",
                spec->id.c_str(), model.vertex_count(), model.triangle_count(), threads,
                threads > 1 ? "s" : "", seconds_since(start));
  }
  const char* bin = std::getenv("UNFURL_BIN");
  const std::string command =
      cat(bin ? bin : "build/bin", "/unfurl-tables --garment ", path, " --triangles ", triangles,
          " --threads 2 --out /tmp/unfurl-bench-tables 2>/dev/null");
  const auto start = Clock::now();
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  char buffer[4096];
  while (pipe && fgets(buffer, sizeof buffer, pipe)) output += buffer;
  const int rc = pipe ? pclose(pipe) : -1;
  if (rc != 0) {
    std::cerr << "sim_bench: `" << command << "` failed (" << rc << ")\n";
    return 1;
  }
  const auto summary = nlohmann::json::parse(output);
  std::printf(
      "unfurl-tables --triangles %d --threads 2, %s: %zu pairs in %.1f s wall "
      "(pairs %.1f s; total incl. geodesics and single-point table %.1f s)\n",
      triangles, spec->id.c_str(), summary["pairs"]["in_shard"].get<size_t>(), seconds_since(start),
      summary["pairs"]["wall_s"].get<double>(), summary["wall_s"].get<double>());
  return 0;
}
