// unfurl-sim: one convex strain-limited simulation (§V) of a mesh or garment held at given points.
//
//   unfurl-sim --mesh FILE.obj [--sigma 1.03] --grasp V=X,Y,Z [--grasp ...]
//              [--backend ipm|sdpa] [--out OUT.obj] --json
//   unfurl-sim --garment FILE.yaml --grasp-landmark NAME [--grasp-landmark NAME --sep-m 0.5]
//              [--area-cm2 15 | --triangles N] ...
//
// Vertex ids are 0-based in OBJ order; the OBJ's positions are the rest shape. In the garment
// form the grippers are at equal height z = 0, the first landmark at y = +sep/2 and the second at
// y = −sep/2 (the paper's §IV two-point view), a single landmark at the origin. Prints one JSON
// object (status, message, objective_m, max_strain, iterations, solve_ms, ...). Exit status: 0
// when the problem was decided (optimal or infeasible), 1 otherwise (bad input, iteration limit,
// numerical failure), 2 on usage errors.
#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "unfurl/core/strings.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/garment/mesh.hpp"
#include "unfurl/sim/ipm_solver.hpp"
#include "unfurl/sim/sdpa_solver.hpp"

namespace {

using unfurl::cat;
using unfurl::Error;
using unfurl::Result;

Result<unfurl::sim::GraspPoint> parse_grasp(const std::string& text) {
  const size_t eq = text.find('=');
  const auto coords = unfurl::split(eq == std::string::npos ? "" : text.substr(eq + 1), ',');
  unfurl::sim::GraspPoint grasp;
  try {
    size_t used = 0;
    grasp.vertex = std::stoi(text.substr(0, eq), &used);
    if (used != eq || coords.size() != 3) throw std::invalid_argument("shape");
    for (int k = 0; k < 3; ++k) {
      grasp.position_m[k] = std::stod(coords[k], &used);
      if (used != coords[k].size()) throw std::invalid_argument("trailing");
    }
  } catch (const std::exception&) {
    return Error{cat("--grasp: expected VERTEX=X,Y,Z (metres), got '", text, "'")};
  }
  return grasp;
}

int fail(bool json, const std::string& message) {
  if (json) {
    std::cout << nlohmann::json{{"status", "invalid_input"}, {"message", message}}.dump(2) << "\n";
  }
  std::cerr << "unfurl-sim: " << message << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Simulate a strain-limited cloth held at given points (convex, paper §V)"};
  std::string mesh_path, backend = "ipm", out_path, cholesky = "supernodal";
  double sigma = 1.03;
  std::vector<std::string> grasp_args;
  bool json = false;
  std::string garment_path;
  std::vector<std::string> landmarks;
  double sep_m = 0, area_cm2 = 15;
  int triangles = 0;
  auto* mesh_option = app.add_option("--mesh", mesh_path, "rest-shape mesh (OBJ, triangles)");
  auto* garment_option = app.add_option("--garment", garment_path, "garment file (YAML)");
  mesh_option->excludes(garment_option);
  app.add_option("--sigma", sigma, "strain limit σ (max singular value of F), >= 1");
  auto* grasp_option =
      app.add_option("--grasp", grasp_args, "VERTEX=X,Y,Z: a grasped vertex and its gripper point");
  auto* landmark_option =
      app.add_option("--grasp-landmark", landmarks, "garment landmark to grasp (one or two)")
          ->needs(garment_option);
  grasp_option->excludes(landmark_option);
  app.add_option("--sep-m", sep_m, "gripper separation for two landmarks, metres");
  auto* area_option = app.add_option("--area-cm2", area_cm2, "garment mesh: max triangle area");
  app.add_option("--triangles", triangles, "garment mesh: about this many triangles")
      ->excludes(area_option);
  app.add_option("--backend", backend, "ipm (ours) or sdpa (reference)")
      ->check(CLI::IsMember({"ipm", "sdpa"}));
  app.add_option("--cholesky", cholesky, "ipm factorisation: cholmod, eigen or supernodal")
      ->check(CLI::IsMember({"cholmod", "eigen", "supernodal"}));
  app.add_option("--out", out_path, "write the simulated configuration as OBJ");
  app.add_flag("--json", json, "print the result as JSON");
  CLI11_PARSE(app, argc, argv);

  if (mesh_path.empty() == garment_path.empty()) {
    std::cerr << "unfurl-sim: give exactly one of --mesh and --garment\n";
    return 2;
  }
  std::vector<unfurl::sim::GraspPoint> grasps;
  Result<unfurl::garment::Mesh> mesh = Error{""};
  if (!garment_path.empty()) {
    auto spec = unfurl::garment::load_garment(garment_path);
    if (!spec) return fail(json, spec.error().message);
    auto garment = triangles > 0 ? unfurl::garment::build_garment_mesh_near(*spec, triangles)
                                 : unfurl::garment::build_garment_mesh(*spec, area_cm2 * 1e-4);
    if (!garment) return fail(json, garment.error().message);
    if (landmarks.empty() || landmarks.size() > 2) {
      return fail(json, "--garment needs one or two --grasp-landmark");
    }
    if (landmarks.size() == 2 && !(sep_m > 0)) {
      return fail(json, cat("--sep-m: two landmarks need a positive separation, got ", sep_m));
    }
    for (size_t k = 0; k < landmarks.size(); ++k) {
      const auto it = garment->landmarks.find(landmarks[k]);
      if (it == garment->landmarks.end()) {
        std::string known;
        for (const auto& [name, id] : garment->landmarks) known += " " + name;
        return fail(
            json, cat(garment_path, ": unknown landmark '", landmarks[k], "' (known:", known, ")"));
      }
      const double y = landmarks.size() == 1 ? 0.0 : (k == 0 ? sep_m / 2 : -sep_m / 2);
      grasps.push_back({it->second, Eigen::Vector3d(0, y, 0)});
    }
    mesh = garment->mesh;
    mesh_path = garment_path;
  } else {
    mesh = unfurl::garment::read_obj(mesh_path);
    if (!mesh) return fail(json, mesh.error().message);
    for (const auto& arg : grasp_args) {
      auto grasp = parse_grasp(arg);
      if (!grasp) return fail(json, grasp.error().message);
      grasps.push_back(*grasp);
    }
    if (grasps.empty()) return fail(json, "--mesh needs at least one --grasp");
  }
  auto model = unfurl::sim::ClothModel::create(*mesh, sigma, mesh_path);
  if (!model) return fail(json, model.error().message);
  std::unique_ptr<unfurl::sim::Solver> solver;
  if (backend == "sdpa") {
    solver = std::make_unique<unfurl::sim::SdpaSolver>(*model);
  } else {
    unfurl::sim::IpmOptions options;
    unfurl::sim::parse_cholesky_backend(cholesky, options.backend);
    solver = std::make_unique<unfurl::sim::IpmSolver>(*model, options);
  }
  const unfurl::sim::SimResult r = solver->solve(grasps);
  if (!out_path.empty() && r.positions_m.cols() == mesh->vertex_count()) {
    if (auto status = unfurl::garment::write_obj(out_path, *mesh, &r.positions_m); !status) {
      std::cerr << "unfurl-sim: " << status.error().message << "\n";
      return 1;
    }
  }
  nlohmann::json out{{"status", unfurl::sim::to_string(r.status)},
                     {"message", r.message},
                     {"backend", solver->name()},
                     {"vertices", mesh->vertex_count()},
                     {"triangles", mesh->triangle_count()},
                     {"sigma", sigma},
                     {"objective_m", r.objective_m},
                     {"max_strain", r.max_strain},
                     {"iterations", r.iterations},
                     {"solve_ms", r.solve_ms}};
  if (json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << unfurl::sim::to_string(r.status) << ": objective " << r.objective_m
              << " m, max strain " << r.max_strain << ", " << r.iterations << " iterations, "
              << r.solve_ms << " ms (" << solver->name() << ")\n";
    if (!r.optimal()) std::cout << r.message << "\n";
  }
  const bool decided = r.status == unfurl::sim::SolveStatus::optimal ||
                       r.status == unfurl::sim::SolveStatus::infeasible;
  return decided ? 0 : 1;
}
