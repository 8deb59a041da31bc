// unfurl-demo: what `make demo` runs until the daemon exists (issue #2): a t-shirt from the test
// catalogue simulated held by its two shoulders and held by one sleeve cuff, each solved by our
// interior-point method and by SDPA for reference, drawn front-on as PNGs, with a summary.
//
//   unfurl-demo [--garment garments/test/tshirt_m.yaml] [--out out/demo] [--no-sdpa]
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <sstream>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Simulate a t-shirt held by the shoulders and by a cuff; write pictures"};
  std::string garment_path = "garments/test/tshirt_m.yaml", out_dir = "out/demo";
  bool no_sdpa = false;
  app.add_option("--garment", garment_path, "garment file (YAML)");
  app.add_option("--out", out_dir, "output directory");
  app.add_flag("--no-sdpa", no_sdpa, "skip the SDPA reference solves");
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
  summary << "\nReproduce: `make demo` (or `build/bin/unfurl-demo --garment " << garment_path
          << " --out " << out_dir << "`).\n";
  if (auto s = unfurl::write_file_atomic(out_dir + "/summary.md", summary.str()); !s) {
    return fail(s.error().message);
  }
  std::cout << "unfurl-demo: wrote " << out_dir << "/summary.md, " << out_dir << "/shoulders.png, "
            << out_dir << "/cuff.png\n";
  return all_ok ? 0 : 1;
}
