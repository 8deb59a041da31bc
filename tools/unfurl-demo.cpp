// unfurl-demo: what `make demo` runs until the daemon drives a whole run (issue #5):
// 1. a t-shirt from the test catalogue simulated held by its two shoulders and held by one sleeve
//    cuff, each solved by our interior-point method and by SDPA for reference, drawn as PNGs;
// 2. the estimator in the world: a crumpled t-shirt in the MuJoCo world is picked up, its lowest
//    point regrasped twice, spread between both grippers, and the estimator names the article
//    and the held points from the head camera's frames alone, among the seven test articles;
//    scored against the world's ground truth. Pictures: every camera view, the contour alignment.
//
//   unfurl-demo [--garment garments/test/tshirt_m.yaml] [--out out/demo] [--no-sdpa]
//       [--no-world] [--candidates garments/test] [--seed 1] [--tables build/tables]
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/candidate_set.hpp"
#include "unfurl/estimate/estimator_config.hpp"
#include "unfurl/eval/disambiguation.hpp"
#include "unfurl/eval/disambiguation_report.hpp"
#include "unfurl/eval/world_sequence.hpp"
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

// Part 2 of the demo; appends its section to `summary`. The value says whether the estimator got
// the article and both grasp points right; an error, that the run could not be made.
unfurl::Result<bool> identify_in_world(const unfurl::garment::GarmentSpec& truth,
                                       const std::string& candidates_dir,
                                       const std::string& tables_dir, std::uint64_t seed,
                                       const std::string& out_dir, std::ostringstream& summary) {
  using namespace unfurl;
  eval::WorldSequenceSettings settings;
  auto camera = eval::load_head_camera("firmware-config/camera.yaml", "firmware-config/pr2.yaml",
                                       settings.view_target_m);
  if (!camera) return camera.error();
  auto specs = garment::load_garment_dir(candidates_dir);
  if (!specs) return specs.error();
  estimate::EstimatorParameters parameters;
  std::string parameters_note = "placeholder parameters";
  if (auto config = estimate::load_estimator_config("firmware-config/estimator.yaml")) {
    parameters = config->parameters;
    parameters_note = "firmware-config/estimator.yaml (fitted on garments/train)";
  }
  ThreadPool pool(2);
  estimate::CandidateOptions options;
  options.table_cache_dir = tables_dir;
  std::cout << "unfurl-demo: world: candidate articles (meshes, hanging tables)\n";
  auto candidates = estimate::build_candidates(
      *specs, pool, options, [](size_t done, size_t total, const std::string& id) {
        std::cout << "  [" << done << "/" << total << "] " << id << "\n" << std::flush;
      });
  if (!candidates) return candidates.error();
  std::cout << "unfurl-demo: world: crumpling " << truth.id << " (seed " << seed
            << "), pick-up, 2 lowest-point regrasps, spread ...\n"
            << std::flush;
  auto sequences = eval::run_world_sequences(std::span(&truth, 1), 1, seed, *camera, settings, 1);
  if (!sequences[0]) return Error{cat("world: ", sequences[0].error().message)};
  std::cout << "unfurl-demo: world: estimating (every live grasp state of " << candidates->size()
            << " articles is simulated; a few minutes on 2 cores) ...\n"
            << std::flush;
  estimate::PairSimulationCache cache;
  const auto result = eval::score_sequence(
      *sequences[0], *candidates, parameters, cache, pool, {}, [](size_t done, size_t total) {
        std::printf("\r  contour update: %zu / %zu (simulations, then scored states)\033[K", done,
                    total);
        if (done == total) std::printf("\n");
        std::fflush(stdout);
      });
  if (!result.failure.empty()) return Error{cat("estimator: ", result.failure)};
  std::vector<cv::Mat3b> views;
  for (const auto& step : sequences[0]->steps) {
    cv::Mat3b small;
    cv::resize(step.frame, small, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    views.push_back(small);
  }
  cv::Mat3b strip;
  cv::hconcat(views, strip);
  for (const auto& [name, image] :
       {std::pair<std::string, cv::Mat>{"world-views.png", strip},
        {"world-alignment.png", eval::alignment_picture(*sequences[0], result, parameters)}}) {
    if (auto s = vision::write_png(out_dir + "/" + name, image); !s) return s.error();
  }
  const auto& map_id = (*candidates)[result.map_article].id;
  summary << "\n## The estimator in the world\n\n"
          << "A crumpled `" << truth.id << "` (the world's own noisy copy and mesh, seed " << seed
          << ") picked up, its lowest point regrasped twice, then held by both grippers. The "
             "estimator ("
          << parameters_note
          << ") saw only the head camera's frames and the "
             "grippers' poses; candidates: every article of `"
          << candidates_dir << "`.\n\n"
          << "- heights measured:";
  for (double h : result.heights_m) summary << " " << h << " m";
  summary << "\n- grasp states scored at the view: " << result.contour.states << " ("
          << result.contour.simulated << " simulations, " << result.contour.wall_ms / 1000
          << " s on 2 threads)\n"
          << "- MAP: `" << map_id << "` (P = " << result.map_article_probability
          << "), held vertices (" << result.map_grasp.first_vertex << ", "
          << result.map_grasp.second_vertex << "); truth (" << result.truth_vertices[0] << ", "
          << result.truth_vertices[1] << ")\n"
          << "- verdict: article " << (result.article_correct ? "right" : "WRONG")
          << ", grasp error " << result.grasp_error_m << " m ("
          << (result.grasp_correct ? "within" : "NOT within") << " 5 cm)\n\n"
          << "Camera views after each step: ![views](world-views.png)\n\n"
          << "Observed contour (green), the MAP state's predicted contour (magenta), DTW "
             "correspondences (yellow): ![alignment](world-alignment.png)\n";
  std::cout << "unfurl-demo: world: MAP " << map_id << ", article "
            << (result.article_correct ? "right" : "wrong") << ", grasp error "
            << result.grasp_error_m << " m\n";
  return result.grasp_correct;
}

int fail(const std::string& message) {
  std::cerr << "unfurl-demo: " << message << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Simulate a t-shirt held by the shoulders and by a cuff; write pictures"};
  std::string garment_path = "garments/test/tshirt_m.yaml", out_dir = "out/demo";
  bool no_sdpa = false;
  app.add_option("--garment", garment_path, "garment file (YAML)");
  app.add_option("--out", out_dir, "output directory");
  app.add_flag("--no-sdpa", no_sdpa, "skip the SDPA reference solves");
  bool no_world = false;
  std::string candidates_dir = "garments/test", tables_dir = "build/tables";
  std::uint64_t seed = 1;
  app.add_flag("--no-world", no_world, "skip the identification in the world");
  app.add_option("--candidates", candidates_dir, "candidate articles for the estimator");
  app.add_option("--seed", seed, "the world's seed (crumpling, noise)");
  app.add_option("--tables", tables_dir, "hanging-table cache directory");
  CLI11_PARSE(app, argc, argv);

  auto spec = unfurl::garment::load_garment(garment_path);
  if (!spec) return fail(spec.error().message);
  auto garment = unfurl::garment::build_garment_mesh(*spec);
  if (!garment) return fail(garment.error().message);
  auto model = unfurl::sim::ClothModel::create(garment->mesh, 1.03, spec->id);
  if (!model) return fail(model.error().message);
  for (const std::string& dir : {std::string("out"), out_dir}) {
    if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
      return fail(cat("Failed to create ", dir, ": ", std::strerror(errno)));
    }
  }
  std::cout << "unfurl-demo: " << spec->id << " (" << unfurl::garment::to_string(spec->type)
            << "): " << model->vertex_count() << " vertices, " << model->triangle_count()
            << " triangles\n";

  const auto& rest = garment->mesh.rest_m;
  const int left = garment->desired[0], right = garment->desired[1];
  const double rest_sep = (rest.col(left) - rest.col(right)).norm();
  const double sep = 0.9 * rest_sep;  // the shoulders held a little closer than laid flat
  const int cuff = garment->landmarks.at("left_cuff");
  const double top_m = 1.2;  // gripper height above the table
  const std::vector<Scene> scenes = {
      {"shoulders",
       cat("held by the shoulders, ", sep, " m apart (the desired configuration)"),
       {{spec->desired[0], {left, {0, sep / 2, top_m}}},
        {spec->desired[1], {right, {0, -sep / 2, top_m}}}}},
      {"cuff", "held by the left sleeve cuff", {{"left_cuff", {cuff, {0, 0, top_m}}}}},
  };

  unfurl::sim::IpmSolver ipm(*model);
  std::unique_ptr<unfurl::sim::SdpaSolver> sdpa;
  if (!no_sdpa) sdpa = std::make_unique<unfurl::sim::SdpaSolver>(*model);
  std::ostringstream summary;
  summary
      << "# unfurl demo: " << spec->id << "\n\n"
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
    std::cout << "unfurl-demo: " << scene.name << ": solving ..." << std::flush;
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
    const std::string png = scene.name + ".png";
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
          cat(spec->id, " ", scene.title, ": depth below the gripper"), "m");
    } else {
      unfurl::vision::ViewOptions view;
      view.caption = cat(spec->id, " ", scene.title);
      image = unfurl::vision::render_view(r.positions_m, garment->mesh.triangles, markers, view);
    }
    if (auto s = unfurl::vision::write_png(out_dir + "/" + png, image); !s) {
      return fail(s.error().message);
    }
    summary << "| " << scene.name << " | " << unfurl::sim::to_string(r.status) << " | "
            << r.iterations << " | " << r.solve_ms << " | " << sdpa_ms << " | " << r.objective_m
            << " | " << diff << " | " << r.max_strain << " | " << lowest << " | ![" << scene.name
            << "](" << png << ") |\n";
  }
  if (!no_world) {
    auto identified = identify_in_world(*spec, candidates_dir, tables_dir, seed, out_dir, summary);
    if (!identified) return fail(identified.error().message);
    // A wrong estimate is a result, reported in the summary, not a failed demo: the demo fails
    // when a step cannot be made.
    if (!*identified) std::cout << "unfurl-demo: the estimate was wrong this time (summary.md)\n";
  }
  summary << "\nReproduce: `make demo` (or `build/bin/unfurl-demo --garment " << garment_path
          << " --out " << out_dir << " --seed " << seed << "`).\n";
  if (auto s = unfurl::write_file_atomic(out_dir + "/summary.md", summary.str()); !s) {
    return fail(s.error().message);
  }
  std::cout << "unfurl-demo: wrote " << out_dir << "/summary.md and its pictures\n";
  return all_ok ? 0 : 1;
}
