#include "unfurl/world/cloth_world.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/log.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::world {
namespace {

// At most this many vertices are pinned by one gripper (the nearest to the tool point).
constexpr int kGraspSlots = 32;
// The constraint rows MuJoCo is given (njmax) at most: 4 × edges + 12 × vertices of a
// 370-vertex cloth.
constexpr size_t kMaxConstraintRows = 9000;

std::vector<std::array<int, 2>> unique_edges(const garment::Mesh& mesh) {
  std::set<std::array<int, 2>> edges;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      int a = t[k], b = t[(k + 1) % 3];
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  }
  return {edges.begin(), edges.end()};
}

// For every edge shared by two triangles, the two vertices opposite it: the bending springs
// (the usual hinge connectivity; all two-ring pairs would double the tendons, MuJoCo's main
// cost here, for little difference in how cloth drapes).
std::vector<std::array<int, 2>> bending_pairs(const garment::Mesh& mesh) {
  std::map<std::array<int, 2>, int> opposite;
  std::set<std::array<int, 2>> pairs;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
      const std::array<int, 2> edge{std::min(a, b), std::max(a, b)};
      auto [it, inserted] = opposite.emplace(edge, c);
      if (!inserted && it->second != c) {
        pairs.insert({std::min(c, it->second), std::max(c, it->second)});
      }
    }
  }
  return {pairs.begin(), pairs.end()};
}

// MuJoCo's default warning handler appends to MUJOCO_LOG.TXT in the working directory (a
// service has none it may write); its warnings go to our log instead. Instabilities are also
// caught from mjData's warning counters in advance().
void route_mujoco_warnings() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_warning = [](const char* message) { log::warning(cat("MuJoCo: ", message)); };
  });
}

// MJCF numbers: enough digits that rest lengths survive the round trip.
std::string num(double value) {
  std::ostringstream out;
  out.precision(9);
  out << value;
  return out.str();
}

std::string vec3(const Eigen::Vector3d& v) {
  return cat(num(v.x()), " ", num(v.y()), " ", num(v.z()));
}

bool inside_jaws(const Eigen::Vector3d& local, const JawGeometry& jaws) {
  return std::abs(local.x()) <= jaws.half_gap_m && std::abs(local.y()) <= jaws.half_width_m &&
         local.z() <= jaws.reach_m && local.z() >= -jaws.depth_m;
}

// Real fingers pinch the fabric wherever it passes between them, not only at the mesh's vertices
// (~5 cm apart here, wider than the 3 × 2.4 cm jaws): every layer that crosses the jaws is caught,
// a layer with no vertex inside by the vertex of its crossing triangle nearest the pinch, then held
// where it is (at most about half an edge from the fingers). A triangle is another layer when each
// of its vertices lies at least kOtherLayer_m (rest shape) from every vertex caught so far: a
// fold, not the caught patch's neighbours. Triangles are sampled on a barycentric grid (a 5 cm
// edge in steps of ~6 mm), nearest the jaws' centre first.
std::vector<int> pinched_layer_vertices(const garment::Mesh& mesh, const Eigen::Matrix3Xd& x,
                                        const Eigen::Isometry3d& to_jaws, const JawGeometry& jaws,
                                        std::vector<int> caught) {
  constexpr int kSteps = 8;
  constexpr double kOtherLayer_m = 0.1;
  const auto far_from_caught = [&](int vertex) {
    return std::all_of(caught.begin(), caught.end(), [&](int v) {
      return (mesh.rest_m.col(vertex) - mesh.rest_m.col(v)).norm() >= kOtherLayer_m;
    });
  };
  std::vector<std::pair<double, int>> crossing;  // (distance to the jaws' centre, vertex)
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = to_jaws * Eigen::Vector3d(x.col(t[0]));
    const Eigen::Vector3d b = to_jaws * Eigen::Vector3d(x.col(t[1]));
    const Eigen::Vector3d c = to_jaws * Eigen::Vector3d(x.col(t[2]));
    double best_m = std::numeric_limits<double>::infinity();
    int best_vertex = -1;
    for (int i = 0; i <= kSteps; ++i) {
      for (int j = 0; i + j <= kSteps; ++j) {
        const Eigen::Vector3d p = a + double(i) / kSteps * (b - a) + double(j) / kSteps * (c - a);
        if (!inside_jaws(p, jaws) || p.norm() >= best_m) continue;
        best_m = p.norm();
        const std::array<double, 3> to_corner{(p - a).norm(), (p - b).norm(), (p - c).norm()};
        best_vertex = t[std::min_element(to_corner.begin(), to_corner.end()) - to_corner.begin()];
      }
    }
    if (best_vertex < 0) continue;
    if (std::all_of(t.begin(), t.end(), far_from_caught))
      crossing.emplace_back(best_m, best_vertex);
  }
  std::sort(crossing.begin(), crossing.end());
  std::vector<int> added;
  for (const auto& [distance_m, vertex] : crossing) {
    (void)distance_m;
    if (!far_from_caught(vertex)) continue;
    caught.push_back(vertex);
    added.push_back(vertex);
  }
  return added;
}

}  // namespace

struct ClothWorld::Engine {
  mjModel* model = nullptr;
  mjData* data = nullptr;
  std::vector<int> vertex_body;  // mesh vertex → body id
  std::vector<int> vertex_qpos;  // mesh vertex → first of its three qpos entries
  std::vector<int> vertex_qvel;  // mesh vertex → first of its three dof entries
  std::array<int, 2> gripper_mocap{};
  std::array<int, 2> equality_base{};  // gripper g, slot k → equality equality_base[g] + k
  int bad_qacc_warnings = 0;

  ~Engine() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
  }
};

ClothWorld::~ClothWorld() = default;

double mean_edge_length_m(const garment::Mesh& mesh) {
  const auto edges = unique_edges(mesh);
  double sum = 0;
  for (const auto& [a, b] : edges) sum += (mesh.rest_m.col(a) - mesh.rest_m.col(b)).norm();
  return edges.empty() ? 0.0 : sum / static_cast<double>(edges.size());
}

Eigen::Matrix3Xd layout_flat(const garment::GarmentMesh& garment, const TableBox& table,
                             double sphere_radius_m, const Eigen::Vector2d& centre_xy_m,
                             double yaw_rad) {
  const Eigen::Matrix3Xd& rest = garment.mesh.rest_m;
  const Eigen::Vector3d centroid = rest.rowwise().mean();
  const Eigen::Matrix2d rotation = Eigen::Rotation2Dd(yaw_rad).toRotationMatrix();
  Eigen::Matrix3Xd positions(3, rest.cols());
  for (Eigen::Index v = 0; v < rest.cols(); ++v) {
    // Slightly shrunk, so that no edge starts at its length limit.
    const Eigen::Vector2d uv = 0.98 * (rotation * (rest.col(v) - centroid).head<2>());
    positions.col(v) << centre_xy_m + uv, table.top_z_m() + sphere_radius_m * 1.05;
  }
  return positions;
}

Result<std::unique_ptr<ClothWorld>> ClothWorld::create(const garment::Mesh& mesh,
                                                       const Eigen::Matrix3Xd& initial_positions_m,
                                                       const ClothParameters& parameters,
                                                       const TableBox& table) {
  if (initial_positions_m.cols() != mesh.vertex_count()) {
    return Error{cat("cloth world: ", initial_positions_m.cols(), " initial positions for ",
                     mesh.vertex_count(), " vertices")};
  }
  route_mujoco_warnings();
  std::unique_ptr<ClothWorld> world(new ClothWorld());
  world->mesh_ = mesh;
  world->table_ = table;
  world->edges_ = unique_edges(mesh);
  for (const auto& [a, b] : world->edges_) {
    world->edge_rest_m_.push_back((mesh.rest_m.col(a) - mesh.rest_m.col(b)).norm());
  }
  const auto bends = bending_pairs(mesh);
  double edge_sum_m = 0;
  for (double rest_m : world->edge_rest_m_) edge_sum_m += rest_m;
  const double radius_m = parameters.sphere_radius_per_edge * edge_sum_m /
                          static_cast<double>(std::max<std::size_t>(1, world->edge_rest_m_.size()));
  world->sphere_radius_m_ = radius_m;
  world->slip_force_n_ = parameters.slip_force_n;
  const int n = mesh.vertex_count();
  // Equal vertex masses: the mesher's graded triangles would give some vertices a tenth of the
  // average mass, and MuJoCo's explicit tendon springs on such a particle need a far smaller
  // timestep. The total (the garment's weight) is what matters for how it hangs.
  const double mass_kg = mesh.rest_area_m2() * parameters.areal_density_kg_m2 / n;

  // The model is generated as MJCF and loaded from a memory VFS: MJCF is the interface MuJoCo
  // documents and keeps stable, unlike filling mjModel arrays by hand.
  std::ostringstream xml;
  xml << "<mujoco model=\"cloth\">\n"
      << "<option timestep=\"" << num(parameters.timestep_s)
      << "\" solver=\"CG\" jacobian=\"sparse\" iterations=\"" << parameters.solver_iterations
      << "\" tolerance=\"1e-7\""
      << " gravity=\"0 0 -9.81\"/>\n"
      // Sizes from MEASURED.md (≈ 2 × edges + 6 × vertices), with room for crumpled contact; but
      // MuJoCo 2.2.2 could not make the data of a ~650-vertex cloth with that room ("could not
      // create mjData", the t-shirt at 1200 triangles), so the rows stop at what a ~370-vertex
      // cloth is given.
      << "<size njmax=\"" << std::min<size_t>(4 * world->edges_.size() + 12 * n, kMaxConstraintRows)
      << "\" nconmax=\"" << 6 * n << "\"/>\n"
      << "<default><joint type=\"slide\" damping=\"" << num(parameters.air_damping_n_s_m)
      << "\"/><geom type=\"sphere\" size=\"" << num(radius_m) << "\" friction=\""
      << num(parameters.friction)
      << " 0.005 0.0001\" condim=\"3\" solref=\"0.004 1\" rgba=\"0.8 0.3 0.3 1\"/>"
      << "<tendon width=\"0.001\" solreflimit=\"0.004 1\" solimplimit=\"0.95 0.99 "
         "0.001\"/></default>\n"
      << "<worldbody>\n"
      << "<geom name=\"table\" type=\"box\" pos=\"" << vec3(table.centre_m) << "\" size=\""
      << vec3(table.half_size_m)
      << "\" rgba=\"0.6 0.5 0.4 1\"/>\n"
      // The room's floor: cloth dropped off the table lies there, where a crumple can pick it up
      // again, instead of falling for ever.
      << "<geom name=\"floor\" type=\"plane\" pos=\"0 0 0\" size=\"10 10 0.1\"/>\n";
  for (int v = 0; v < n; ++v) {
    xml << "<body name=\"v" << v << "\" pos=\"" << vec3(initial_positions_m.col(v)) << "\">"
        << "<joint axis=\"1 0 0\"/><joint axis=\"0 1 0\"/><joint axis=\"0 0 1\"/>"
        << "<geom mass=\"" << num(mass_kg) << "\"/><site name=\"s" << v << "\"/></body>\n";
  }
  for (int g = 0; g < 2; ++g) {
    xml << "<body name=\"gripper" << g << "\" mocap=\"true\" pos=\""
        << (g == 0 ? "0.5 0.3 1.5" : "0.5 -0.3 1.5")
        << "\"><geom type=\"box\" size=\"0.02 0.012 0.015\" contype=\"0\" conaffinity=\"0\""
        << " rgba=\"0.2 0.2 0.2 1\"/></body>\n";
  }
  xml << "</worldbody>\n<tendon>\n";
  // Tendon spring lengths default to the length at qpos0 (the initial layout); they are set to
  // the rest lengths after compiling.
  for (std::size_t e = 0; e < world->edges_.size(); ++e) {
    const auto& [a, b] = world->edges_[e];
    xml << "<spatial limited=\"true\" range=\"0 " << num(world->edge_rest_m_[e])
        << "\" stiffness=\"" << num(parameters.compression_stiffness_n_m) << "\" damping=\""
        << num(parameters.tendon_damping_n_s_m) << "\"><site site=\"s" << a << "\"/><site site=\"s"
        << b << "\"/></spatial>\n";
  }
  for (const auto& [a, b] : bends) {
    xml << "<spatial stiffness=\"" << num(parameters.bending_stiffness_n_m) << "\"><site site=\"s"
        << a << "\"/><site site=\"s" << b << "\"/></spatial>\n";
  }
  xml << "</tendon>\n<equality>\n";
  // A fixed number of connect slots per gripper, retargeted at each grasp (eq_obj2id and
  // eq_data are plain model fields): one equality per gripper and vertex made the model
  // several times slower to compile.
  for (int g = 0; g < 2; ++g) {
    for (int slot = 0; slot < kGraspSlots; ++slot) {
      xml << "<connect body1=\"gripper" << g << "\" body2=\"v0\" anchor=\"0 0 0\""
          << " active=\"false\" solref=\"0.004 1\"/>\n";
    }
  }
  xml << "</equality>\n<contact>\n";
  // Vertices closer at rest than two radii never collide: along short edges their spheres would
  // stretch the cloth, and the two sheets of the rest shape coincide — a garment's front and back
  // lie on each other, they do not stand a sphere diameter apart. Vertices farther apart on the
  // garment (any fold) collide as usual.
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if ((mesh.rest_m.col(a) - mesh.rest_m.col(b)).norm() < 2.2 * radius_m) {
        xml << "<exclude body1=\"v" << a << "\" body2=\"v" << b << "\"/>\n";
      }
    }
  }
  xml << "</contact>\n</mujoco>\n";

  const std::string text = xml.str();
  if (const char* dump = std::getenv("UNFURL_WORLD_DUMP_MJCF")) (void)write_file_atomic(dump, text);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), "cloth.xml", static_cast<int>(text.size())) != 0) {
    return Error{"cloth world: MuJoCo VFS has no room for the model"};
  }
  std::memcpy(vfs->filedata[vfs->nfile - 1], text.data(), text.size());
  char load_error[1000] = "";
  auto engine = std::make_unique<Engine>();
  engine->model = mj_loadXML("cloth.xml", vfs.get(), load_error, sizeof load_error);
  mj_deleteVFS(vfs.get());
  if (!engine->model) return Error{cat("cloth world: MuJoCo rejected the model: ", load_error)};
  engine->data = mj_makeData(engine->model);
  if (!engine->data) return Error{"cloth world: MuJoCo could not allocate its data"};

  mjModel* m = engine->model;
  for (int v = 0; v < n; ++v) {
    const int body = mj_name2id(m, mjOBJ_BODY, cat("v", v).c_str());
    engine->vertex_body.push_back(body);
    const int joint = m->body_jntadr[body];
    engine->vertex_qpos.push_back(m->jnt_qposadr[joint]);
    engine->vertex_qvel.push_back(m->jnt_dofadr[joint]);
  }
  for (int g = 0; g < 2; ++g) {
    const int body = mj_name2id(m, mjOBJ_BODY, cat("gripper", g).c_str());
    engine->gripper_mocap[g] = m->body_mocapid[body];
    engine->equality_base[g] = g * kGraspSlots;
  }
  for (std::size_t e = 0; e < world->edges_.size(); ++e) {
    m->tendon_lengthspring[e] = world->edge_rest_m_[e];
  }
  for (std::size_t k = 0; k < bends.size(); ++k) {
    const auto& [a, b] = bends[k];
    m->tendon_lengthspring[world->edges_.size() + k] =
        (mesh.rest_m.col(a) - mesh.rest_m.col(b)).norm();
  }
  mj_forward(m, engine->data);
  world->engine_ = std::move(engine);
  return world;
}

void ClothWorld::set_gripper_pose(int gripper, const Eigen::Isometry3d& pose) {
  mjData* d = engine_->data;
  const int mocap = engine_->gripper_mocap[gripper];
  const Eigen::Quaterniond q(pose.rotation());
  for (int k = 0; k < 3; ++k) d->mocap_pos[3 * mocap + k] = pose.translation()[k];
  d->mocap_quat[4 * mocap + 0] = q.w();
  d->mocap_quat[4 * mocap + 1] = q.x();
  d->mocap_quat[4 * mocap + 2] = q.y();
  d->mocap_quat[4 * mocap + 3] = q.z();
}

Eigen::Isometry3d ClothWorld::gripper_pose(int gripper) const {
  const mjData* d = engine_->data;
  const int mocap = engine_->gripper_mocap[gripper];
  const Eigen::Quaterniond q(d->mocap_quat[4 * mocap], d->mocap_quat[4 * mocap + 1],
                             d->mocap_quat[4 * mocap + 2], d->mocap_quat[4 * mocap + 3]);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() << d->mocap_pos[3 * mocap], d->mocap_pos[3 * mocap + 1],
      d->mocap_pos[3 * mocap + 2];
  return pose;
}

Grasp ClothWorld::close_gripper(int gripper, const JawGeometry& jaws,
                                const Eigen::Vector3d& jaw_offset_m) {
  open_gripper(gripper);
  const Eigen::Isometry3d to_gripper = gripper_pose(gripper).inverse();
  const Eigen::Isometry3d to_jaws = Eigen::Translation3d(-jaw_offset_m) * to_gripper;
  const Eigen::Matrix3Xd x = positions_m();
  std::vector<std::pair<double, int>> inside;
  for (Eigen::Index v = 0; v < x.cols(); ++v) {
    const Eigen::Vector3d local = to_jaws * Eigen::Vector3d(x.col(v));
    if (inside_jaws(local, jaws)) {
      inside.emplace_back(local.norm(), static_cast<int>(v));
    }
  }
  std::sort(inside.begin(), inside.end());
  std::vector<int> caught;
  for (const auto& [distance_m, v] : inside) caught.push_back(v);
  for (int v : pinched_layer_vertices(mesh_, x, to_jaws, jaws, caught)) {
    inside.emplace_back(std::numeric_limits<double>::infinity(), v);  // after the ones inside
  }
  mjModel* m = engine_->model;
  Grasp grasp;
  if (inside.size() > static_cast<std::size_t>(kGraspSlots)) inside.resize(kGraspSlots);
  for (const auto& [distance_m, v] : inside) {
    (void)distance_m;
    const int eq = engine_->equality_base[gripper] + static_cast<int>(grasp.vertices.size());
    grasp.vertices.push_back(v);
    // The fingers clamp the cloth where it is: anchor each vertex at its current offset in the
    // gripper frame (connect: data[0..2] on body1 = gripper, data[3..5] on body2 = the vertex).
    const Eigen::Vector3d local = to_gripper * Eigen::Vector3d(x.col(v));
    m->eq_obj2id[eq] = engine_->vertex_body[v];
    for (int k = 0; k < 3; ++k) {
      m->eq_data[mjNEQDATA * eq + k] = local[k];
      m->eq_data[mjNEQDATA * eq + 3 + k] = 0.0;
    }
    m->eq_active[eq] = 1;
  }
  grasps_[gripper] = grasp;
  return grasp;
}

void ClothWorld::open_gripper(int gripper) {
  for (int slot = 0; slot < kGraspSlots; ++slot) {
    engine_->model->eq_active[engine_->equality_base[gripper] + slot] = 0;
  }
  grasps_[gripper].vertices.clear();
}

Status ClothWorld::advance(double duration_s) {
  mjModel* m = engine_->model;
  mjData* d = engine_->data;
  const int steps = std::max(1, static_cast<int>(std::lround(duration_s / m->opt.timestep)));
  std::array<Eigen::Vector3d, 2> force_sum_n{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (int s = 0; s < steps; ++s) {
    mj_step(m, d);
    // mj_step silently resets the state after a NaN (MEASURED.md): catch it.
    if (d->warning[mjWARN_BADQACC].number > engine_->bad_qacc_warnings) {
      engine_->bad_qacc_warnings = d->warning[mjWARN_BADQACC].number;
      return Error{cat("cloth world: MuJoCo became unstable at t = ", num(d->time),
                       " s (bad acceleration); the world was reset and is unusable")};
    }
    release_slipping_vertices(force_sum_n);
  }
  for (int g = 0; g < 2; ++g) mean_force_n_[g] = force_sum_n[g] / steps;
  return {};
}

void ClothWorld::release_slipping_vertices(std::array<Eigen::Vector3d, 2>& force_sum_n) {
  const mjModel* m = engine_->model;
  const mjData* d = engine_->data;
  for (int g = 0; g < 2; ++g) {
    auto& held = grasps_[g].vertices;
    if (held.empty()) continue;
    // Equality rows come first in efc; a connect has three, in slot order of this gripper.
    // A connect's rows are the world axes of body1's anchor minus body2's (the gripper's minus
    // the vertex's), so its constraint force is what the vertex pulls the gripper with.
    std::vector<double> force_sq(held.size(), 0.0);
    std::vector<int> axis(held.size(), 0);
    for (int row = 0; row < d->ne; ++row) {
      if (d->efc_type[row] != mjCNSTR_EQUALITY) continue;
      const int slot = d->efc_id[row] - engine_->equality_base[g];
      if (slot < 0 || slot >= static_cast<int>(held.size())) continue;
      force_sq[slot] += d->efc_force[row] * d->efc_force[row];
      force_sum_n[g][axis[slot]++ % 3] += d->efc_force[row];
    }
    const double limit_sq = slip_force_n_ * slip_force_n_;
    bool any = false;
    for (std::size_t slot = 0; slot < held.size(); ++slot) {
      if (force_sq[slot] > limit_sq) any = true;
    }
    if (!any) continue;
    // Keep the slots of the vertices that hold on: compact them to the front.
    std::vector<int> kept;
    std::vector<std::array<double, 3>> anchors;
    for (std::size_t slot = 0; slot < held.size(); ++slot) {
      const int eq = engine_->equality_base[g] + static_cast<int>(slot);
      if (force_sq[slot] > limit_sq) {
        ++slipped_[g];
        last_slip_force_n_[g] = std::sqrt(force_sq[slot]);
        continue;
      }
      kept.push_back(held[slot]);
      anchors.push_back({m->eq_data[mjNEQDATA * eq], m->eq_data[mjNEQDATA * eq + 1],
                         m->eq_data[mjNEQDATA * eq + 2]});
    }
    mjModel* mutable_model = engine_->model;
    for (int slot = 0; slot < kGraspSlots; ++slot) {
      const int eq = engine_->equality_base[g] + slot;
      const bool active = slot < static_cast<int>(kept.size());
      mutable_model->eq_active[eq] = active;
      if (!active) continue;
      mutable_model->eq_obj2id[eq] = engine_->vertex_body[kept[slot]];
      for (int k = 0; k < 3; ++k) mutable_model->eq_data[mjNEQDATA * eq + k] = anchors[slot][k];
    }
    held = kept;
  }
}

Result<double> ClothWorld::settle(double max_duration_s, double window_s, double tolerance_m) {
  const double start_s = time_s();
  const double check_s = 0.1;
  std::vector<std::pair<double, Eigen::Matrix3Xd>> history{{start_s, positions_m()}};
  while (time_s() - start_s < max_duration_s) {
    if (auto status = advance(check_s); !status) return status.error();
    history.emplace_back(time_s(), positions_m());
    while (history.size() > 1 && history.front().first < time_s() - window_s - 1e-9) {
      history.erase(history.begin());
    }
    if (history.back().first - history.front().first >= window_s - 1e-9) {
      double moved_m = 0;
      for (const auto& [t, x] : history) {
        (void)t;
        moved_m = std::max(moved_m, (x - history.back().second).colwise().norm().maxCoeff());
      }
      if (moved_m <= tolerance_m) return time_s() - start_s;
    }
  }
  return time_s() - start_s;
}

double ClothWorld::time_s() const {
  return engine_->data->time;
}

Eigen::Matrix3Xd ClothWorld::positions_m() const {
  const mjData* d = engine_->data;
  const mjModel* m = engine_->model;
  Eigen::Matrix3Xd x(3, mesh_.vertex_count());
  for (int v = 0; v < mesh_.vertex_count(); ++v) {
    const int body = engine_->vertex_body[v];
    // xpos is only current after mj_forward / mj_step's position stage; body_pos + qpos is exact.
    for (int k = 0; k < 3; ++k) {
      x(k, v) = m->body_pos[3 * body + k] + d->qpos[engine_->vertex_qpos[v] + k];
    }
  }
  return x;
}

double ClothWorld::max_stretch() const {
  const Eigen::Matrix3Xd x = positions_m();
  double stretch = 0;
  for (std::size_t e = 0; e < edges_.size(); ++e) {
    const auto& [a, b] = edges_[e];
    stretch = std::max(stretch, (x.col(a) - x.col(b)).norm() / edge_rest_m_[e]);
  }
  return stretch;
}

double ClothWorld::min_clearance_above_table_m() const {
  const Eigen::Matrix3Xd x = positions_m();
  double clearance = std::numeric_limits<double>::infinity();
  for (Eigen::Index v = 0; v < x.cols(); ++v) {
    const Eigen::Vector3d offset = x.col(v) - table_.centre_m;
    if (std::abs(offset.x()) > table_.half_size_m.x() ||
        std::abs(offset.y()) > table_.half_size_m.y()) {
      continue;
    }
    clearance = std::min(clearance, x(2, v) - sphere_radius_m_ - table_.top_z_m());
  }
  return clearance;
}

}  // namespace unfurl::world
