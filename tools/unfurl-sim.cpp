// unfurl-sim: one convex strain-limited simulation (§V) of a mesh or garment held at given points.
//
//   unfurl-sim --mesh FILE.obj [--sigma 1.03] --grasp V=X,Y,Z [--grasp ...]
//              [--backend ipm|sdpa] [--out OUT.obj] --json
//
// Vertex ids are 0-based in OBJ order; the OBJ's positions are the rest shape. Prints one JSON
// object (status, message, objective_m, max_strain, iterations, solve_ms, ...). Exit status: 0
// when the problem was decided (optimal or infeasible), 1 otherwise (bad input, iteration limit,
// numerical failure), 2 on usage errors.
#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "unfurl/core/strings.hpp"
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
  app.add_option("--mesh", mesh_path, "rest-shape mesh (OBJ, triangles)")->required();
  app.add_option("--sigma", sigma, "strain limit σ (max singular value of F), >= 1");
  app.add_option("--grasp", grasp_args, "VERTEX=X,Y,Z: a grasped vertex and its gripper point")
      ->required();
  app.add_option("--backend", backend, "ipm (ours) or sdpa (reference)")
      ->check(CLI::IsMember({"ipm", "sdpa"}));
  app.add_option("--cholesky", cholesky, "ipm factorisation: cholmod, eigen or supernodal")
      ->check(CLI::IsMember({"cholmod", "eigen", "supernodal"}));
  app.add_option("--out", out_path, "write the simulated configuration as OBJ");
  app.add_flag("--json", json, "print the result as JSON");
  CLI11_PARSE(app, argc, argv);

  auto mesh = unfurl::garment::read_obj(mesh_path);
  if (!mesh) return fail(json, mesh.error().message);
  auto model = unfurl::sim::ClothModel::create(*mesh, sigma, mesh_path);
  if (!model) return fail(json, model.error().message);
  std::vector<unfurl::sim::GraspPoint> grasps;
  for (const auto& arg : grasp_args) {
    auto grasp = parse_grasp(arg);
    if (!grasp) return fail(json, grasp.error().message);
    grasps.push_back(*grasp);
  }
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
