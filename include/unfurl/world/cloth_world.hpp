// The world's cloth: a MuJoCo particle/tendon model generated from any triangle mesh, with a
// table and two kinematic grippers. It is independent of the `sim` module on purpose (issue #3
// §3): the estimator is never tested against its own model.
//
// Model (the recipe measured in MEASURED.md): each vertex is a body with three slide joints and
// a sphere geom (radius ≈ 0.33 × mean edge length, which keeps the cloth from passing through
// itself); each mesh edge is a spatial tendon limited to [0, rest length] with a weak spring
// (limits alone collapse a strip into a rope); bending springs join vertices two edges apart.
// Grippers are mocap bodies; closing one switches on `connect` equalities to every vertex
// inside its jaws — at a fold that includes vertices far apart on the garment, as with a real
// gripper.
//
// To inspect the generated model (e.g. in MuJoCo's `simulate`), set UNFURL_WORLD_DUMP_MJCF=PATH:
// create() then writes the MJCF it compiles to PATH.
//
// Example usage:
//   auto cloth = ClothWorld::create(garment.mesh, layout_on_table(garment.mesh, table), {}, table);
//   cloth->set_gripper_pose(kLeftGripper, pose);
//   cloth->close_gripper(kLeftGripper);
//   cloth->advance(1.0);
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/mesh.hpp"

namespace unfurl::world {

inline constexpr int kLeftGripper = 0;
inline constexpr int kRightGripper = 1;

struct TableBox {
  Eigen::Vector3d centre_m{0.95, 0.0, 0.70};
  Eigen::Vector3d half_size_m{0.35, 0.6, 0.02};
  double top_z_m() const { return centre_m.z() + half_size_m.z(); }
};

struct ClothParameters {
  double areal_density_kg_m2 = 0.18;  // per layer (cotton jersey ≈ 150–200 g/m²)
  double sphere_radius_per_edge = 0.33;
  double compression_stiffness_n_m = 2.0;  // the weak spring along every edge
  double bending_stiffness_n_m = 0.05;     // springs between vertices two edges apart
  double tendon_damping_n_s_m = 0.0;       // explicit in MuJoCo: damping comes from the joints
  double air_damping_n_s_m = 0.002;        // per slide joint (implicit, so always stable)
  // Cloth on cloth (the spheres'; the table's default 1 wins against the cloth, MuJoCo takes the
  // larger). The spheres' bumpy surface interlocks beyond its coefficient: at 0.9 a sweater held
  // by two points stayed bunched a third short of its hang and a t-shirt held by one point kept
  // its folds, which real knitwear shaken out by gravity does not (with it the estimator found 4
  // of 7 test grasps in the world, 6 of 7 at 0.3). Woven cotton on cotton is about 0.3–0.6.
  double friction = 0.3;
  double timestep_s = 0.002;
  int solver_iterations = 30;  // MuJoCo's CG iterations per step (it rarely stops earlier)
  // A pinned vertex whose constraint force exceeds this slips out of the jaws (fingertip friction
  // on one vertex's patch of cloth): a garment yanked hard, or spread wider than it is, pulls out
  // of a gripper as a real one does. Hanging weight (a few newtons over the pinned vertices)
  // stays well below it.
  double slip_force_n = 20.0;
};

// The jaws' grasp volume in the gripper frame, which is the robot model's tool frame: the tool
// point is between the fingertips, z the approach direction, x the closing direction. The fingers
// reach back from the tips towards the palm, so cloth behind the tips is caught (a grasp from above
// at table height closes on every layer of a heap there).
struct JawGeometry {
  double half_gap_m = 0.015;    // half the opening the fingers close over (x)
  double half_width_m = 0.012;  // across the fingers (y)
  double depth_m = 0.05;        // finger length behind the tips (−z)
  double reach_m = 0.01;        // slack ahead of the tips (+z)
};

struct Grasp {
  std::vector<int> vertices;  // pinned, nearest to the tool point first
};

class ClothWorld {
 public:
  // `initial_positions_m` are the vertices' starting positions (3 × N); they must keep spheres
  // apart (see layout_flat). Fails when MuJoCo refuses the generated model.
  static Result<std::unique_ptr<ClothWorld>> create(const garment::Mesh& mesh,
                                                    const Eigen::Matrix3Xd& initial_positions_m,
                                                    const ClothParameters& parameters,
                                                    const TableBox& table);
  ~ClothWorld();
  ClothWorld(const ClothWorld&) = delete;
  ClothWorld& operator=(const ClothWorld&) = delete;

  // Kinematic: the gripper is at `pose` from the next step on. Callers move it in small steps
  // (the drives' velocity limits do that in the served world).
  void set_gripper_pose(int gripper, const Eigen::Isometry3d& pose);
  Eigen::Isometry3d gripper_pose(int gripper) const;
  // Pins every vertex whose centre is inside the jaws, and for each other layer of cloth that
  // crosses them without a vertex inside (a fold), its vertex nearest the pinch; none at all is a
  // miss. The jaws sit at
  // `jaw_offset_m` (gripper frame) from the commanded tool point: a real grasp lands a few
  // millimetres off where it was aimed.
  Grasp close_gripper(int gripper, const JawGeometry& jaws = {},
                      const Eigen::Vector3d& jaw_offset_m = Eigen::Vector3d::Zero());
  void open_gripper(int gripper);
  const Grasp& grasp(int gripper) const { return grasps_[gripper]; }
  // Vertices that have slipped out of each gripper since the world was created.
  int slipped_count(int gripper) const { return slipped_[gripper]; }
  // The constraint force (newtons) of the last vertex that slipped out of the gripper; 0 before.
  double last_slip_force_n(int gripper) const { return last_slip_force_n_[gripper]; }
  // The force the cloth it holds exerts on the gripper (world frame, newtons), averaged over the
  // last advance(): the pinned vertices' constraint forces, summed. Zero when it holds nothing.
  // What its arm's joints feel (robot/tool_force.hpp): a cloth spread taut pulls the grippers
  // together long before it pulls out of them.
  Eigen::Vector3d gripper_force_n(int gripper) const { return mean_force_n_[gripper]; }

  // Advances the physics; an error when MuJoCo reports an instability (it resets silently
  // otherwise) — the world is then unusable.
  Status advance(double duration_s);
  // Advances until no vertex moved more than `tolerance_m` over the last `window_s` (a
  // velocity test never triggers on jittering resting vertices, MEASURED.md), at most
  // `max_duration_s`. Returns the time it took; settling late is not an error.
  Result<double> settle(double max_duration_s, double window_s = 0.5, double tolerance_m = 0.002);

  double time_s() const;
  Eigen::Matrix3Xd positions_m() const;
  const garment::Mesh& mesh() const { return mesh_; }
  double sphere_radius_m() const { return sphere_radius_m_; }
  const TableBox& table() const { return table_; }
  // max over edges of length / rest length.
  double max_stretch() const;
  // Lowest sphere bottom relative to the table top, over vertices above the table's footprint
  // (negative = through the table).
  double min_clearance_above_table_m() const;

 private:
  struct Engine;
  ClothWorld() = default;

  garment::Mesh mesh_;
  std::vector<std::array<int, 2>> edges_;
  std::vector<double> edge_rest_m_;
  TableBox table_;
  double sphere_radius_m_ = 0;
  std::array<Grasp, 2> grasps_;
  std::array<int, 2> slipped_{};
  std::array<double, 2> last_slip_force_n_{};
  double slip_force_n_ = 0;
  std::array<Eigen::Vector3d, 2> mean_force_n_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  // Releases pinned vertices whose connect force exceeds slip_force_n_; adds each gripper's force
  // of this step to `force_sum_n`.
  void release_slipping_vertices(std::array<Eigen::Vector3d, 2>& force_sum_n);
  std::unique_ptr<Engine> engine_;
};

// Rest shape laid flat on the table, centred at (x, y), rotated by yaw (front and back sheets
// coincide, as in the rest shape; their spheres do not collide there).
Eigen::Matrix3Xd layout_flat(const garment::GarmentMesh& garment, const TableBox& table,
                             double sphere_radius_m, const Eigen::Vector2d& centre_xy_m,
                             double yaw_rad);
// Mean edge length of the rest shape.
double mean_edge_length_m(const garment::Mesh& mesh);

}  // namespace unfurl::world
