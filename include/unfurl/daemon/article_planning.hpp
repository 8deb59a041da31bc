// The planner's side of a run (§VI) for the identified article: its geodesics, its pair table
// (from `tables_dir` when a table of this mesh is there, else computed on the solver pool and
// kept there), and a RegraspPlanner on the robot at the table (base travel 0: the lay-downs and
// the grasps from above happen there, whatever the base does in between).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "unfurl/core/result.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/candidate.hpp"
#include "unfurl/plan/planner_config.hpp"
#include "unfurl/plan/regrasp_planner.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/sim/tables.hpp"

namespace unfurl::daemon {

struct ArticlePlanning {
  std::string article_id;
  std::shared_ptr<const garment::GarmentMesh> garment;
  // The candidate's cloth model: a hang held at a felt separation is simulated on it.
  std::shared_ptr<const sim::ClothModel> model;
  Eigen::MatrixXd geodesic_m;
  sim::PairTable pairs;
  robot::RobotModel robot_at_table;
  std::unique_ptr<plan::RegraspPlanner> planner;  // refers to the members above
  std::string pairs_source;                       // "read <path>" or "computed, kept in <path>"
};

// `<tables_dir>/<id>-<fingerprint hex>.pairs`: the pair table the daemon keeps per mesh.
std::string pair_table_path(const std::string& tables_dir, const estimate::CandidateArticle& c);

// Errors: a candidate without a mesh, geodesics that fail, a pair table that cannot be kept.
// `progress(done, total)` (pairs) is called on the calling thread while a table is computed, in
// sixteen shards: one pool batch each, so the pool's watchdog probe gets through between them.
Result<std::unique_ptr<ArticlePlanning>> prepare_article_planning(
    const estimate::CandidateArticle& candidate, const robot::RobotModel& robot,
    const plan::PlannerConfig& config, const std::string& tables_dir, ThreadPool& pool,
    const std::function<void(size_t done, size_t total)>& progress = {});

// A plan for the run record and `unfurlctl plan`: every step's grasp vertices (with landmark
// names where they have one), table points and reach margins.
nlohmann::json plan_to_json(const ArticlePlanning& planning, const plan::GraspState& start,
                            const plan::Plan& plan);

}  // namespace unfurl::daemon
