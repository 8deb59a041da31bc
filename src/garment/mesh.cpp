#include "unfurl/garment/mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <map>
#include <sstream>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::garment {

double Mesh::rest_area_m2() const {
  double area = 0;
  for (const auto& t : triangles) {
    area += 0.5 *
            (rest_m.col(t[1]) - rest_m.col(t[0])).cross(rest_m.col(t[2]) - rest_m.col(t[0])).norm();
  }
  return area;
}

Status validate(const Mesh& mesh, const std::string& source) {
  const int n = mesh.vertex_count();
  if (n == 0) return Error{cat(source, ": mesh has no vertices")};
  if (mesh.triangles.empty()) return Error{cat(source, ": mesh has no triangles")};
  if (!mesh.rest_m.allFinite()) return Error{cat(source, ": a vertex position is not finite")};
  std::vector<bool> used(n, false);
  std::map<std::pair<int, int>, int> edge_uses;
  for (int e = 0; e < mesh.triangle_count(); ++e) {
    const auto& t = mesh.triangles[e];
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= n) {
        return Error{
            cat(source, ": triangle ", e, ": vertex id ", t[k], " out of range [0, ", n, ")")};
      }
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      return Error{
          cat(source, ": triangle ", e, ": repeats a vertex (", t[0], " ", t[1], " ", t[2], ")")};
    }
    const Eigen::Vector3d e1 = mesh.rest_m.col(t[1]) - mesh.rest_m.col(t[0]);
    const Eigen::Vector3d e2 = mesh.rest_m.col(t[2]) - mesh.rest_m.col(t[0]);
    const double area = 0.5 * e1.cross(e2).norm();
    const double scale = std::max({e1.squaredNorm(), e2.squaredNorm(), 1e-300});
    // Relative test: a sliver whose area is tiny against its edges is as degenerate as a point.
    if (!(area > 1e-9 * scale)) {
      return Error{cat(source, ": triangle ", e, " (vertices ", t[0], " ", t[1], " ", t[2],
                       ") has zero area")};
    }
    for (int k = 0; k < 3; ++k) {
      used[t[k]] = true;
      const int a = t[k], b = t[(k + 1) % 3];
      ++edge_uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  for (int v = 0; v < n; ++v) {
    if (!used[v]) return Error{cat(source, ": vertex ", v, " is in no triangle")};
  }
  for (const auto& [edge, uses] : edge_uses) {
    if (uses > 2) {
      return Error{cat(source, ": mesh is not manifold: edge ", edge.first, "-", edge.second,
                       " is shared by ", uses, " triangles")};
    }
  }
  return {};
}

namespace {

bool parse_double(std::string_view text, double& out) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end;
}

// "12", "12/3", "12/3/4", "12//4" → 12; negative ids count back from the last vertex.
bool parse_face_index(std::string_view text, int vertices_so_far, int& out) {
  const std::string_view head = text.substr(0, text.find('/'));
  int value = 0;
  auto [ptr, ec] = std::from_chars(head.data(), head.data() + head.size(), value);
  if (ec != std::errc() || ptr != head.data() + head.size() || value == 0) return false;
  out = value > 0 ? value - 1 : vertices_so_far + value;
  return true;
}

}  // namespace

Result<Mesh> read_obj(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  std::vector<Eigen::Vector3d> positions;
  Mesh mesh;
  std::istringstream in(*text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream words(line);
    std::string tag;
    if (!(words >> tag) || tag[0] == '#') continue;
    std::vector<std::string> args;
    for (std::string w; words >> w;) args.push_back(w);
    if (tag == "v") {
      Eigen::Vector3d p;
      if (args.size() < 3 || !parse_double(args[0], p.x()) || !parse_double(args[1], p.y()) ||
          !parse_double(args[2], p.z())) {
        return Error{cat(path, ":", line_no, ": vertex needs three numbers: '", line, "'")};
      }
      positions.push_back(p);
    } else if (tag == "f") {
      if (args.size() != 3) {
        return Error{cat(path, ":", line_no, ": face has ", args.size(),
                         " vertices; only triangles are accepted")};
      }
      std::array<int, 3> t{};
      for (int k = 0; k < 3; ++k) {
        if (!parse_face_index(args[k], static_cast<int>(positions.size()), t[k])) {
          return Error{cat(path, ":", line_no, ": bad face index '", args[k], "'")};
        }
      }
      mesh.triangles.push_back(t);
    }
    // vn, vt, o, g, s, usemtl, mtllib: not geometry we use.
  }
  mesh.rest_m.resize(3, static_cast<Eigen::Index>(positions.size()));
  for (size_t i = 0; i < positions.size(); ++i) mesh.rest_m.col(i) = positions[i];
  if (auto status = validate(mesh, path); !status) return status.error();
  return mesh;
}

std::string to_obj(const Mesh& mesh, const Eigen::Matrix3Xd& positions) {
  std::ostringstream out;
  out.precision(9);
  out << "# unfurl mesh: " << mesh.vertex_count() << " vertices, " << mesh.triangle_count()
      << " triangles\n";
  for (Eigen::Index i = 0; i < positions.cols(); ++i) {
    out << "v " << positions(0, i) << ' ' << positions(1, i) << ' ' << positions(2, i) << '\n';
  }
  for (const auto& t : mesh.triangles) {
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  }
  return out.str();
}

Status write_obj(const std::string& path, const Mesh& mesh, const Eigen::Matrix3Xd* positions) {
  return write_file_atomic(path, to_obj(mesh, positions ? *positions : mesh.rest_m));
}

}  // namespace unfurl::garment
