// unfurl-demo: what `make demo` runs.
// 1. unfurld end to end: a fresh MuJoCo world (`unfurl-world serve`) with a crumpled t-shirt and
//    a fresh unfurld on its loopback bus, driven over the control socket (start, then status
//    until the run ends) exactly as unfurl-eval end-to-end runs it; the report (report.md) shows
//    the run's timeline, the belief after every observation, the estimate and the plan against
//    the world's truth, and unfurld's own pictures (every camera view it acted on, the belief
//    over the garment after each observation). Exits 1 unless the garment reached its desired
//    configuration.
// 2. the simulator: the same garment simulated held by its desired pair and by one of those
//    points, by our interior-point method and by SDPA for reference, drawn as PNGs
//    (simulator.md).
//
//   unfurl-demo [--garment garments/test/tshirt_m.yaml] [--seed 1] [--out out/demo]
//       [--candidates garments/test] [--article ID ...] [--tables build/tables] [--bin build/bin]
//       [--firmware firmware-config] [--no-run] [--no-sim] [--no-sdpa]
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/eval/end_to_end.hpp"
#include "unfurl/eval/run_report.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/sim/ipm_solver.hpp"
#include "unfurl/sim/sdpa_solver.hpp"
#include "unfurl/vision/render.hpp"

namespace {

using unfurl::cat;

struct Scene {
  std::string name, title;
  std::vector<std::pair<std::string, unfurl::sim::GraspPoint>> grasps;  // landmark → grasp
};

int fail(const std::string& message) {
  std::cerr << "unfurl-demo: " << message << "\n";
  return 1;
}

bool failed(const std::string& message) {
  fail(message);
  return false;
}

// Part 2: the simulator pictures and table of simulator.md. False when a solve failed.
bool simulate(const unfurl::garment::GarmentSpec& spec, const std::string& garment_path,
              bool no_sdpa, const std::string& out_dir) {
  auto garment = unfurl::garment::build_garment_mesh(spec);
  if (!garment) return failed(garment.error().message);
  auto model = unfurl::sim::ClothModel::create(garment->mesh, 1.03, spec.id);
  if (!model) return failed(model.error().message);
  std::cout << "unfurl-demo: simulator: " << spec.id << " ("
            << unfurl::garment::to_string(spec.type) << "): " << model->vertex_count()
            << " vertices, " << model->triangle_count() << " triangles\n";
  const auto& rest = garment->mesh.rest_m;
  const int left = garment->desired[0], right = garment->desired[1];
  const double rest_sep = (rest.col(left) - rest.col(right)).norm();
  const double sep = 0.9 * rest_sep;  // held a little closer than laid flat
  const double top_m = 1.2;           // gripper height above the table
  const std::vector<Scene> scenes = {
      {"desired",
       cat("held by ", spec.desired[0], " and ", spec.desired[1], ", ", sep,
           " m apart (the desired configuration)"),
       {{spec.desired[0], {left, {0, sep / 2, top_m}}},
        {spec.desired[1], {right, {0, -sep / 2, top_m}}}}},
      {"one-point", cat("held by ", spec.desired[0]), {{spec.desired[0], {left, {0, 0, top_m}}}}},
  };
  unfurl::sim::IpmSolver ipm(*model);
  std::unique_ptr<unfurl::sim::SdpaSolver> sdpa;
  if (!no_sdpa) sdpa = std::make_unique<unfurl::sim::SdpaSolver>(*model);
  std::ostringstream summary;
  summary
      << "# The simulator: " << spec.id << "\n\n"
      << "Convex strain-limited simulation (paper §V, σ = 1.03) of `" << garment_path
      << "`: " << model->vertex_count() << " vertices, " << model->triangle_count()
      << " triangles (max area 15 cm²). Grippers " << top_m << " m above the table.\n\n"
      << "| scene | status | Newton steps | ipm ms | sdpa ms | Σz (m) | |Δ| vs SDPA | max strain "
         "| lowest point below grippers (m) | picture |\n"
      << "|---|---|---|---|---|---|---|---|---|---|\n";
  bool all_ok = true;
  for (const auto& scene : scenes) {
    std::vector<unfurl::sim::GraspPoint> grasps;
    std::vector<unfurl::vision::Marker> markers;
    for (const auto& [name, g] : scene.grasps) {
      grasps.push_back(g);
      markers.push_back({g.position_m, cv::Scalar(40, 40, 230), name});
    }
    std::cout << "unfurl-demo: simulator: " << scene.name << ": solving ..." << std::flush;
    const auto r = ipm.solve(grasps);
    std::cout << " " << unfurl::sim::to_string(r.status) << " in " << r.iterations
              << " Newton steps, " << r.solve_ms << " ms" << std::flush;
    std::string sdpa_ms = "-", diff = "-";
    if (sdpa) {
      const auto ref = sdpa->solve(grasps);
      sdpa_ms = cat(ref.solve_ms);
      diff = cat(std::abs(ref.objective_m - r.objective_m));
      std::cout << "; SDPA " << unfurl::sim::to_string(ref.status) << " in " << ref.solve_ms
                << " ms";
    }
    std::cout << "\n";
    if (!r.optimal()) {
      all_ok = false;
      summary << "| " << scene.name << " | " << unfurl::sim::to_string(r.status) << ": "
              << r.message << " | | | | | | | | |\n";
      continue;
    }
    Eigen::Index lowest_vertex;
    const double lowest = top_m - r.positions_m.row(2).minCoeff(&lowest_vertex);
    const std::string png = "simulator-" + scene.name + ".png";
    cv::Mat image;
    if (grasps.size() == 1) {
      // One grasp: the optimum is the vertical line below it (§V), so show where each point of
      // the laid-out garment ends up — its depth below the gripper, the §IV-A d_ij.
      const Eigen::VectorXd depth = (top_m - r.positions_m.row(2).array()).matrix().transpose();
      std::vector<unfurl::vision::Marker> flat = {
          {rest.col(grasps[0].vertex), cv::Scalar(40, 40, 230), scene.grasps[0].first},
          {rest.col(lowest_vertex), cv::Scalar(230, 200, 40), "lowest point"}};
      image = unfurl::vision::render_value_map(
          rest, garment->mesh.triangles, depth, flat,
          cat(spec.id, " ", scene.title, ": depth below the gripper"), "m");
    } else {
      unfurl::vision::ViewOptions view;
      view.caption = cat(spec.id, " ", scene.title);
      image = unfurl::vision::render_view(r.positions_m, garment->mesh.triangles, markers, view);
    }
    if (auto s = unfurl::vision::write_png(out_dir + "/" + png, image); !s) {
      return failed(s.error().message);
    }
    summary << "| " << scene.name << " | " << unfurl::sim::to_string(r.status) << " | "
            << r.iterations << " | " << r.solve_ms << " | " << sdpa_ms << " | " << r.objective_m
            << " | " << diff << " | " << r.max_strain << " | " << lowest << " | ![" << scene.name
            << "](" << png << ") |\n";
  }
  if (auto s = unfurl::write_file_atomic(out_dir + "/simulator.md", summary.str()); !s) {
    return failed(s.error().message);
  }
  return all_ok;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "unfurld brings a crumpled garment into its desired configuration in the world; a report "
      "with pictures"};
  std::string garment_path = "garments/test/tshirt_m.yaml", out_dir = "out/demo";
  std::string candidates_dir = "garments/test", tables_dir = "build/tables", bin_dir = "build/bin",
              firmware_dir = "firmware-config";
  std::vector<std::string> articles;
  std::uint64_t seed = 1;
  bool no_sdpa = false, no_run = false, no_sim = false;
  int timeout_s = 1800;
  app.add_option("--garment", garment_path, "the garment the world crumples (YAML)");
  app.add_option("--seed", seed, "the world's seed (crumpling, noise, grasps)");
  app.add_option("--out", out_dir, "output directory (report.md, simulator.md, pictures)");
  app.add_option("--candidates", candidates_dir, "the catalogue unfurld chooses among");
  app.add_option("--article", articles, "restrict the candidates (as unfurlctl start --article)");
  app.add_option("--tables", tables_dir, "hanging and pair tables (computed once, then kept)");
  app.add_option("--bin", bin_dir, "where unfurl-world and unfurld are");
  app.add_option("--firmware", firmware_dir, "pr2.yaml, camera.yaml, planner.yaml, unfurld.yaml");
  app.add_option("--timeout", timeout_s, "give the run up after this many seconds");
  app.add_flag("--no-run", no_run, "skip the unfurld run");
  app.add_flag("--no-sim", no_sim, "skip the simulator pictures");
  app.add_flag("--no-sdpa", no_sdpa, "skip the SDPA reference solves");
  CLI11_PARSE(app, argc, argv);

  auto spec = unfurl::garment::load_garment(garment_path);
  if (!spec) return fail(spec.error().message);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return fail(cat(out_dir, ": cannot create: ", ec.message()));
  const bool simulated = no_sim || simulate(*spec, garment_path, no_sdpa, out_dir);
  if (no_run) return simulated ? 0 : 1;

  const auto absolute = [](const std::string& p) { return std::filesystem::absolute(p).string(); };
  unfurl::eval::EndToEndSetup setup;
  setup.bin_dir = absolute(bin_dir);
  setup.firmware_dir = absolute(firmware_dir);
  setup.candidates_dir = absolute(candidates_dir);
  setup.articles = articles;
  setup.tables_dir = absolute(tables_dir);
  setup.work_dir = absolute(out_dir + "/run");
  setup.run_timeout_s = timeout_s;
  std::cout << "unfurl-demo: a crumpled " << spec->id << " (world seed " << seed
            << "); unfurld chooses among "
            << (articles.empty() ? "every article of " + candidates_dir
                                 : cat(articles.size(), " article(s) of ", candidates_dir))
            << " (first runs compute the tables under " << tables_dir << ")\n"
            << std::flush;
  auto run = unfurl::eval::run_end_to_end(setup, absolute(garment_path), seed,
                                          [](const std::string& line) {
                                            std::cout << "  " << line << "\n" << std::flush;
                                          });
  if (!run) return fail(run.error().message);
  std::string command = cat("build/bin/unfurl-demo --garment ", garment_path, " --seed ", seed,
                            " --candidates ", candidates_dir);
  for (const auto& a : articles) command += " --article " + a;
  if (auto s = unfurl::eval::write_run_report(out_dir, *run, candidates_dir, command,
                                              no_sim ? "" : "simulator.md");
      !s) {
    return fail(s.error().message);
  }
  std::cout << "unfurl-demo: "
            << (run->success()
                    ? "the garment reached its desired configuration"
                    : cat("the run did not reach the desired configuration (", run->result, ", ",
                          run->reached, run->cause.empty() ? "" : ": " + run->cause, ")"))
            << "; report: " << out_dir << "/report.md\n";
  // Issue #5: the demo exits non-zero unless the garment reached its desired configuration (the
  // report says why not).
  return simulated && run->success() ? 0 : 1;
}
