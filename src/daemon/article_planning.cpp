#include "unfurl/daemon/article_planning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "unfurl/core/strings.hpp"
#include "unfurl/garment/geodesic.hpp"
#include "unfurl/sim/table_file.hpp"

namespace unfurl::daemon {
namespace {

nlohmann::json rounded(const Eigen::Vector3d& v) {
  return {std::round(v.x() * 1e4) / 1e4, std::round(v.y() * 1e4) / 1e4,
          std::round(v.z() * 1e4) / 1e4};
}

constexpr int kPairTableShards = 16;
using PairTableShards = std::vector<sim::PairTable>;

sim::PairTable merge_shards(PairTableShards shards, int vertex_count) {
  sim::PairTable whole;
  whole.vertex_count = vertex_count;
  for (sim::PairTable& shard : shards) {
    for (sim::PairRecord& record : shard.records) whole.records.push_back(std::move(record));
  }
  std::sort(whole.records.begin(), whole.records.end(), [](const auto& a, const auto& b) {
    return std::pair(a.first, a.second) < std::pair(b.first, b.second);
  });
  return whole;
}

std::string vertex_label(const ArticlePlanning& planning, int vertex) {
  if (planning.garment) {
    for (const auto& [name, id] : planning.garment->landmarks) {
      if (id == vertex) return cat(vertex, " (", name, ")");
    }
  }
  return cat(vertex);
}

// How the lay-down goes: where the grippers start laying (the draw back's start, the side drag's
// approach: beside the table's left edge) and let go, the wrist's pitch along the way, and how
// far the base drives sideways for a side drag.
nlohmann::json lay_down_json(const plan::LayDownMotion& motion) {
  using Kind = plan::LayDownWaypoint::Kind;
  const auto find = [&](Kind kind) -> const plan::LayDownWaypoint* {
    for (const auto& w : motion.waypoints) {
      if (w.kind == kind) return &w;
    }
    return nullptr;
  };
  const bool side = motion.way == plan::LayDownWay::side_drag;
  const plan::LayDownWaypoint* start = find(side ? Kind::approach : Kind::start);
  const plan::LayDownWaypoint* release = find(Kind::release);
  if (!start || !release) return nullptr;
  const auto mid = [](const plan::LayDownWaypoint& w) {
    return Eigen::Vector3d((w.left.translation() + w.right.translation()) / 2);
  };
  double lowest = start->pitch_rad, highest = lowest;
  for (const auto& w : motion.waypoints) {
    lowest = std::min(lowest, w.pitch_rad);
    highest = std::max(highest, w.pitch_rad);
  }
  nlohmann::json out = {{"way", plan::to_string(motion.way)},
                        {"start_m", rounded(mid(*start))},
                        {"release_m", rounded(mid(*release))},
                        {"waypoints", motion.waypoints.size()},
                        {"pitch_rad", {lowest, highest}}};
  if (side) {
    out["base_lateral_m"] = {std::round(start->base_lateral_m * 1000) / 1000,
                             std::round(release->base_lateral_m * 1000) / 1000};
  }
  return out;
}

}  // namespace

std::string pair_table_path(const std::string& tables_dir, const estimate::CandidateArticle& c) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(c.mesh_fingerprint));
  return cat(tables_dir, "/", c.id, "-", hex, ".pairs");
}

Result<std::unique_ptr<ArticlePlanning>> prepare_article_planning(
    const estimate::CandidateArticle& candidate, const robot::RobotModel& robot,
    const plan::PlannerConfig& config, const std::string& tables_dir, ThreadPool& pool,
    const std::function<void(size_t, size_t)>& progress) {
  if (!candidate.model || !candidate.garment) {
    return Error{cat(candidate.id, ": no mesh to plan on (a candidate of tables only)")};
  }
  auto planning = std::make_unique<ArticlePlanning>();
  planning->article_id = candidate.id;
  planning->garment = candidate.garment;
  planning->model = candidate.model;
  planning->robot_at_table = robot.with_base_at(0.0, 0.0);
  auto geodesic = garment::geodesic_distances(candidate.garment->mesh, &pool);
  if (!geodesic) return Error{cat(candidate.id, ": geodesics: ", geodesic.error().message)};
  planning->geodesic_m = std::move(*geodesic);
  if (planning->geodesic_m.rows() != candidate.vertex_count()) {
    return Error{cat(candidate.id, ": the garment mesh has ", planning->geodesic_m.rows(),
                     " vertices, its tables ", candidate.vertex_count())};
  }

  const std::string path = tables_dir.empty() ? "" : pair_table_path(tables_dir, candidate);
  bool have_table = false;
  if (!path.empty() && std::filesystem::exists(path)) {
    if (auto read = sim::read_pair_table(path, *candidate.model); read && read->shard_count == 1) {
      planning->pairs = std::move(*read);
      planning->pairs_source = cat("read ", path);
      have_table = true;
    }
    // A table of another mesh, a shard or a damaged file is recomputed and replaced.
  }
  if (!have_table) {
    // In shards, one after another: each is one batch on the pool, short enough for the pool's
    // watchdog probe (queued behind it) and for progress between them.
    const Eigen::MatrixXd& d = planning->geodesic_m;
    const size_t total = sim::pair_count(candidate.vertex_count());
    PairTableShards shards;
    size_t done = 0;
    for (int k = 0; k < kPairTableShards; ++k) {
      sim::PairTable shard = sim::compute_pair_table(
          pool, *candidate.model, sim::ipm_solver_factory(), candidate.hanging,
          [&d](int i, int j) { return d(i, j); }, sim::Shard{k, kPairTableShards});
      done += shard.records.size();
      shards.push_back(std::move(shard));
      if (progress) progress(done, total);
    }
    planning->pairs = merge_shards(std::move(shards), candidate.vertex_count());
    if (!path.empty()) {
      if (auto s = sim::write_pair_table(path, *candidate.model, planning->pairs); !s) {
        return Error{cat(candidate.id, ": keeping the pair table: ", s.error().message)};
      }
      planning->pairs_source = cat("computed, kept in ", path);
    } else {
      planning->pairs_source = "computed (no tables_dir to keep it in)";
    }
  }
  planning->planner = std::make_unique<plan::RegraspPlanner>(planning->geodesic_m, planning->pairs,
                                                             planning->robot_at_table, config);
  planning->planner->set_vertex_names(candidate.garment->landmarks);
  return planning;
}

nlohmann::json plan_to_json(const ArticlePlanning& planning, const plan::GraspState& start,
                            const plan::Plan& plan) {
  nlohmann::json steps = nlohmann::json::array();
  for (const plan::PlanStep& step : plan.steps) {
    nlohmann::json grasps = nlohmann::json::object();
    for (auto [name, target] : {std::pair{"left", &step.left}, std::pair{"right", &step.right}}) {
      grasps[name] = {{"vertex", vertex_label(planning, target->vertex)},
                      {"table_point_m", rounded(target->table_point_m)},
                      {"joint_limit_margin_rad",
                       std::round(target->reach.joint_limit_margin_rad * 1000) / 1000},
                      {"clearance_m", std::round(target->reach.clearance_m * 1000) / 1000},
                      {"base_lateral_m", std::round(target->base_lateral_m * 1000) / 1000}};
    }
    steps.push_back(
        {{"from",
          {vertex_label(planning, step.from.left), vertex_label(planning, step.from.right)}},
         {"to", {vertex_label(planning, step.to.left), vertex_label(planning, step.to.right)}},
         {"grasps", grasps},
         {"lay_down", lay_down_json(step.lay_down)},
         {"cost", std::round(step.cost * 1000) / 1000}});
  }
  const auto& desired = planning.garment->desired;
  return {{"article", planning.article_id},
          {"start", {vertex_label(planning, start.left), vertex_label(planning, start.right)}},
          {"desired", {vertex_label(planning, desired[0]), vertex_label(planning, desired[1])}},
          {"steps", steps},
          {"cost", std::round(plan.cost * 1000) / 1000},
          {"pair_table", planning.pairs_source}};
}

}  // namespace unfurl::daemon
