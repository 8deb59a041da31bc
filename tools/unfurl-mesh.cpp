// unfurl-mesh: a garment file → its two-sided mesh, as JSON (docs/garments.md).
//
//   unfurl-mesh --garment garments/test/tshirt_m.yaml --json
//   unfurl-mesh --garment FILE --area-cm2 15 --variant chest_width_m=+0.10 --obj out.obj --json
//   unfurl-mesh --garment FILE --geodesic 3,17 --json
//
// Exit status: 0 on success, 1 on a bad garment or failed computation (message on stderr), 2 on
// a usage error.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "unfurl/core/strings.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/garment/geodesic.hpp"

namespace {

using namespace unfurl;
using namespace unfurl::garment;

int fail(const std::string& message) {
  std::cerr << "unfurl-mesh: " << message << '\n';
  return 1;
}

// "chest_width_m=+0.10" → (field, delta).
std::optional<std::pair<std::string, double>> parse_variant(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return std::nullopt;
  try {
    size_t used = 0;
    const double delta = std::stod(text.substr(eq + 1), &used);
    if (used != text.size() - eq - 1) return std::nullopt;
    return std::make_pair(text.substr(0, eq), delta);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::optional<std::pair<int, int>> parse_pair(const std::string& text) {
  const auto parts = split(text, ',');
  if (parts.size() != 2) return std::nullopt;
  try {
    size_t used0 = 0, used1 = 0;
    const int i = std::stoi(parts[0], &used0), j = std::stoi(parts[1], &used1);
    if (used0 != parts[0].size() || used1 != parts[1].size()) return std::nullopt;
    return std::make_pair(i, j);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Builds a garment's two-sided mesh from its YAML file (docs/garments.md)."};
  std::string garment_path, obj_path, variant_text, geodesic_text;
  double area_cm2 = kDefaultMaxTriangleArea_m2 * 1e4;
  bool json = false, all_pairs = false;
  app.add_option("--garment", garment_path, "garment file (garments/*/*.yaml)")->required();
  app.add_option("--area-cm2", area_cm2, "largest triangle area of the planar mesh, cm²")
      ->capture_default_str();
  app.add_option("--obj", obj_path, "write the rest-shape mesh (OBJ order = vertex ids)");
  app.add_option("--variant", variant_text,
                 "change one measurement, FIELD=DELTA in metres (e.g. chest_width_m=+0.10)");
  app.add_option("--geodesic", geodesic_text, "also print the exact geodesic distance I,J");
  app.add_flag("--all-pairs", all_pairs,
               "also compute the N×N geodesic matrix; prints its time and largest entry");
  app.add_flag("--json", json, "print one JSON object (default: a one-line summary)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  std::optional<std::pair<std::string, double>> variant;
  if (!variant_text.empty() && !(variant = parse_variant(variant_text))) {
    std::cerr << "unfurl-mesh: --variant: expected FIELD=DELTA, got '" << variant_text << "'\n";
    return 2;
  }
  std::optional<std::pair<int, int>> geodesic_pair;
  if (!geodesic_text.empty() && !(geodesic_pair = parse_pair(geodesic_text))) {
    std::cerr << "unfurl-mesh: --geodesic: expected I,J, got '" << geodesic_text << "'\n";
    return 2;
  }

  auto spec = load_garment(garment_path);
  if (!spec) return fail(spec.error().message);
  if (variant) {
    spec = make_variant(*spec, variant->first, variant->second);
    if (!spec) return fail(spec.error().message);
  }
  auto garment = build_garment_mesh(*spec, area_cm2 * 1e-4);
  if (!garment) return fail(garment.error().message);
  const Mesh& mesh = garment->mesh;

  nlohmann::ordered_json out;
  out["id"] = spec->id;
  out["type"] = std::string(to_string(spec->type));
  out["measurements_m"] = spec->measurements_m;
  out["max_triangle_area_m2"] = garment->max_triangle_area_m2;
  out["vertices"] = mesh.vertex_count();
  out["outline_vertices"] = garment->outline_vertex_count;
  out["triangles"] = mesh.triangle_count();
  // Both sheets: twice the outline's area.
  out["area_m2"] = mesh.rest_area_m2();
  out["landmarks"] = garment->landmarks;
  out["desired"] = {garment->desired[0], garment->desired[1]};
  if (geodesic_pair) {
    const auto [i, j] = *geodesic_pair;
    if (i < 0 || i >= mesh.vertex_count() || j < 0 || j >= mesh.vertex_count()) {
      return fail(
          cat("--geodesic ", i, ",", j, ": vertex ids must be in [0, ", mesh.vertex_count(), ")"));
    }
    auto row = geodesic_distances_from(mesh, i);
    if (!row) return fail(row.error().message);
    out["geodesic_m"] = (*row)(j);
  }
  if (all_pairs) {
    ThreadPool pool(2);
    const auto start = std::chrono::steady_clock::now();
    auto matrix = geodesic_distances(mesh, &pool);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!matrix) return fail(matrix.error().message);
    out["all_pairs_seconds"] = seconds;
    out["all_pairs_threads"] = pool.size();
    // A loop, not maxCoeff(): g++ 12 warns falsely (-Wmaybe-uninitialized) in Eigen's AVX-512 max.
    double largest = 0;
    for (Eigen::Index k = 0; k < matrix->size(); ++k)
      largest = std::max(largest, matrix->data()[k]);
    out["geodesic_max_m"] = largest;
  }
  if (!obj_path.empty()) {
    if (auto status = write_obj(obj_path, mesh); !status) return fail(status.error().message);
  }
  if (json) {
    std::cout << out.dump(2) << '\n';
  } else {
    std::cout << spec->id << ": " << mesh.vertex_count() << " vertices, " << mesh.triangle_count()
              << " triangles, " << mesh.rest_area_m2() << " m² (both sheets)\n";
  }
  return 0;
}
