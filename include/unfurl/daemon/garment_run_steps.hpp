// The RunSteps unfurld runs: the disambiguation part of a run (§IV) done for real on the hardware
// rig — the head camera finds the garment, the arms move through IK joint targets, the grippers
// close on the cloth, and the estimator (estimate::Estimator) updates its belief from the frames.
// plan: the identified article's pair table (tables_dir, or computed and kept there) and the
// RegraspPlanner from the MAP two-gripper state to the garment's desired pair, from that state's
// hang as taut as the real cloth lets the grippers spread it (taut_spread.cpp); no reachable plan
// fails the run with the planner's reason before anything else moves (a hang the arms cannot lay
// down is no state of a plan, lay_down_motion.hpp). reconfigure_step (reconfigure_step.cpp): a plan
// with no steps (the garment already held as desired) is the goal; a step lays the held state
// down along the plan's lay-down motion, finds the next pair on the table by the DTW alignment
// of the predicted and observed contours (Fig. 8), grasps it from above, lifts, backs off and
// hangs it; the last step reaches the goal. Its pictures (the alignment, the new hang) go to
// <state_dir>/runs/<run id>/.
//
// The motions, as the world's scripted sequence makes them (src/world/scene_script.cpp):
// - pick_up: the base at the table (travel 0), head at the table, the heap in both images
//   (segmentation) → the deepest pixel's stereo point by the silhouettes' disparity (table
//   plane as fallback) → from-above grasp 3 cm into the heap; a closing on nothing is followed
//   by grasps further down that pixel's ray (the stereo depth is ~5 cm uncertain); lift as
//   high as reachable, the base backs off (config.hang.base_travel_m), carry to the hang pose
//   (config.hang, tool horizontal).
// - lowest_point_regrasp: the lowest garment pixel in both images → triangulated → the free
//   gripper approaches it sideways, re-reads it before the last 12 cm, closes (3 attempts); the
//   holder lets go and parks; the new holder carries the garment to the hang pose.
// - measure_height / the height before each regrasp: Estimator::observe_height with the camera
//   from the head's measured joints (RobotModel::head_camera_pose). Every hang is observed once.
// - two_point_view: with config.hang.lowest_pair_view (and a below-holder second grasp), first
//   the paper's view of the holder and its lowest point, which tells the pair apart, then the
//   right gripper lets go, the height of the left's hang is observed, and on as below. Then
//   the free gripper takes the lowest point, or the hang
//   config.hang.second_grasp_depth_m below the holder (config.hang.second_grasp: on that image
//   row, the garment pixel nearest below the holder, matched in the right image by its place
//   across its run; a right-hand holder first regrasps the lowest point once more, so that the
//   garment's rest lies beyond the right gripper, over the table's far side in the side drag),
//   while the holder keeps its grasp; both move level and apart across the line
//   of sight (at most 0.9 of that depth for a below-holder pair, which cannot be spread wider
//   than the cloth between), observe_two_gripper_view.
// - identify: the MAP (article, grasp state); confident at config.identify_min_probability.
// Pictures of the run go to StepContext::pictures_dir(): the pick-up's view of the heap, both
// eyes' view of each lowest point caught, the two-point view with the MAP state's prediction,
// the belief over the garment after each observation, and each reconfigure step's.
#pragma once

#include <initializer_list>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "unfurl/daemon/article_planning.hpp"
#include "unfurl/daemon/daemon_config.hpp"
#include "unfurl/daemon/hardware_rig.hpp"
#include "unfurl/daemon/run_steps.hpp"
#include "unfurl/estimate/candidate.hpp"
#include "unfurl/estimate/estimator.hpp"
#include "unfurl/estimate/pair_simulation_cache.hpp"
#include "unfurl/hw/stereo_frame.hpp"
#include "unfurl/plan/grasp_targets.hpp"
#include "unfurl/plan/laid_state_match.hpp"
#include "unfurl/plan/planner_config.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"

namespace unfurl::daemon {

class GarmentRunSteps final : public RunSteps {
 public:
  // `rig` and `config` must outlive the steps; `robot` is copied (its base travel changes).
  // `calibration` gives the cameras' intrinsics and the table plane; the extrinsics come from the
  // head joints at each frame.
  GarmentRunSteps(HardwareRig& rig, const robot::RobotModel& robot, const DaemonConfig& config,
                  vision::CameraCalibration calibration,
                  const estimate::EstimatorParameters& parameters,
                  const plan::PlannerConfig& planner);
  ~GarmentRunSteps() override;

  Status begin(const RunRequest& request, StepContext& ctx) override;
  Result<StepReport> pick_up(StepContext& ctx) override;
  Result<StepReport> lowest_point_regrasp(StepContext& ctx, int index) override;
  Result<StepReport> measure_height(StepContext& ctx) override;
  Result<StepReport> two_point_view(StepContext& ctx) override;
  Result<StepReport> identify(StepContext& ctx) override;
  Result<StepReport> plan(StepContext& ctx) override;
  Result<StepReport> reconfigure_step(StepContext& ctx, int index) override;
  Result<StartFrom> start_over(StepContext& ctx) override;
  Status park(StepContext& ctx) override;
  nlohmann::json belief(int top) const override;
  nlohmann::json plan_summary() const override;

 private:
  // A fresh belief (the uniform prior) and the run's per-attempt bookkeeping.
  void reset_belief(StepContext& ctx);
  struct Frame {
    hw::StereoFrame frame;
    vision::StereoRig cameras;  // as the head pointed when it was taken
  };
  Result<robot::ArmJoints> measured_joints(hw::Side side) const;
  Result<Eigen::Isometry3d> measured_tool(hw::Side side) const;
  // Joint-space move to `q`, every joint arriving together; waits until there (1e-2 rad).
  Status move_arm(hw::Side side, const robot::ArmJoints& q, double speed_rad_s, StepContext& ctx);
  // Both arms at once, arriving together; while both grippers hold the garment, along straight
  // tool lines when the joint-space line would part the grippers (robot/two_arm_motion.hpp).
  Status move_arms(const robot::ArmJoints& left_q, const robot::ArmJoints& right_q,
                   double speed_rad_s, StepContext& ctx);
  Status move_arms_along_joints(const robot::ArmJoints& left_q, const robot::ArmJoints& right_q,
                                double speed_rad_s, StepContext& ctx);
  bool both_holding() const;
  // Both tools' measured poses (left, right): what a view masks the grippers out of.
  Result<std::vector<Eigen::Isometry3d>> measured_tools() const;
  // IK for `target` with the other arm where it is now (collision-checked); the error says why
  // not.
  Result<robot::ArmJoints> reach(hw::Side side, const Eigen::Isometry3d& target,
                                 const char* what) const;
  // Whether an arm reaches the table point seen at `px` from above, and the approach over it, at
  // one of the pick-up's wrist turns (the other arm not checked: the pick-up swings it out).
  bool heap_reachable(const vision::PinholeCamera& camera, const Eigen::Vector2d& px) const;
  // Lifts what `side` holds at the table straight up from `grasp_m`, as high as the arm reaches.
  Status lift_from_table(hw::Side side, const Eigen::Vector3d& grasp_m, const char* what,
                         StepContext& ctx);
  Status move_to(hw::Side side, const Eigen::Isometry3d& target, double speed_rad_s,
                 const char* what, StepContext& ctx);
  // Shakes what `side` holds alone up and down (unfurld.yaml hang.shake_*; hang_shake.cpp) and
  // brings it back where it was; where the arm cannot follow the shake, says so and does not.
  Status shake_hang(hw::Side side, StepContext& ctx);
  // held-probability-N.png: the belief over the likeliest article's rest shape, `after` what.
  void save_belief_picture(StepContext& ctx, const std::string& after);
  // config.park_rad of `side`.
  robot::ArmJoints park_q(hw::Side side) const;
  // The park pose of `side` with the shoulder swung further outwards (garment_run_support.hpp),
  // within the pan's limits: out of the head camera's view of the table's middle.
  robot::ArmJoints swung_out_park_q(hw::Side side) const;
  // Moves the other arm from its park pose to one swung further outwards (garment_run_support.hpp)
  // when `side` reaches every target with it there; false (nothing moved) when it would not.
  Result<bool> swing_other_arm_out(hw::Side side, std::initializer_list<Eigen::Isometry3d> targets,
                                   StepContext& ctx);
  Status point_head(const Eigen::Vector3d& target_m, StepContext& ctx);
  // Drives the base to `travel_m` along its x axis and `lateral_m` along its y axis at once
  // (pr2.yaml base.travel_limits_m, lateral_limits_m); robot_ follows the measured base.
  Status drive_base(double travel_m, double lateral_m, StepContext& ctx);
  Status sync_base();
  Eigen::Vector3d in_world(const Eigen::Vector3d& in_base_m) const;  // at the base's travel now
  // A pair taken at least `frames` camera frames after now (the cloth settles meanwhile).
  Result<Frame> settled_frame(StepContext& ctx, int frames);
  // A pair taken once the hanging garment has stopped swinging: settle_frames after now, then
  // until the left image's garment silhouette has kept its lowest pixel within 3 px and its area
  // within 2% over 5 frames — at most 8 s more (then the latest, with a progress note). A
  // t-shirt carried to the hang swings and unfolds for 3–6 s; 1.5 s of frames was not enough.
  Result<Frame> still_frame(StepContext& ctx);
  Status close_gripper(hw::Side side, bool& holding, StepContext& ctx);
  Status open_gripper(hw::Side side, StepContext& ctx);
  // Every gripper in `sides` reports holding cloth; else which one lost it, `when`.
  Status check_holding(std::initializer_list<hw::Side> sides, const std::string& when);
  // The hang's point `target` (the lowest point, or config.hang.second_grasp_depth_m below the
  // holder) in both images, triangulated; the gripper plane's guess where stereo fails.
  Result<Eigen::Vector3d> hang_point(const Frame& frame, HangPoint target);
  // The head at the table: the crumpled heap's deepest point (stereo) and that pixel's ray.
  struct HeapSighting {
    Eigen::Vector3d point_m;
    vision::Ray ray;
  };
  Result<HeapSighting> heap_point(StepContext& ctx);
  // The free gripper takes `target` of the garment the holder holds.
  Status grasp_hang_point(hw::Side free, HangPoint target, StepContext& ctx);
  Result<nlohmann::json> observe_pending_height(StepContext& ctx);
  // Both grippers holding: spread `half_m` either side of the hang point across the line of
  // sight, observe_two_gripper_view; `name` says which view in messages and its picture's name.
  struct ViewDone {
    estimate::ContourUpdateStats stats;
    nlohmann::json observation;  // the view's record, its picture's path included
  };
  Result<ViewDone> spread_and_view(double half_m, const std::string& name, StepContext& ctx);
  // How far apart the two-point view holds the grippers: config.hang.view_sep at the last
  // one-gripper hang's height.
  double view_separation_m() const;
  // The separations a hang held `held_m` apart is tried laid down from: `held_m`, then
  // hang.lay_down_sep_m when that is a pair cache bucket narrower (the lay-down's first move
  // brings the grippers together).
  std::vector<double> lay_down_separations(double held_m) const;
  // config.hang.lowest_pair_view: the free gripper takes the lowest point, the pair is viewed,
  // the right gripper lets go (Estimator::release), the left carries the hang back to the hang
  // pose and its height is observed. Returns the view's record.
  Result<nlohmann::json> lowest_pair_view(StepContext& ctx);
  // At config.hang.point_m, `offset_m` along the spread axis, at `z_m` when given.
  Eigen::Isometry3d hang_pose(hw::Side side, double offset_m = 0.0,
                              std::optional<double> z_m = std::nullopt) const;
  void snapshot_belief();
  nlohmann::json map_summary() const;
  // The reconfigure step's parts (reconfigure_step.cpp).
  Status lay_down_held(const plan::PlanStep& step, StepContext& ctx);
  // `laid_match` gets the record of the laid state's match (laid_state.cpp), null when there
  // was none.
  Result<plan::LocatedGrasps> locate_next_grasps(const plan::PlanStep& step,
                                                 const plan::LaidDown& laid, int index,
                                                 StepContext& ctx, nlohmann::json& laid_match);
  // Which state lies on the table (plan/laid_state_match.hpp; laid_state.cpp): the states near
  // step.from — at the plan's first step (`index` 0) also the belief's likeliest —, their hangs
  // at the separation `laid` was held at from the pair simulation cache, scored against the seen
  // garment. Nothing (said in the progress) when it cannot be made: the estimate's layout is
  // then used as it is.
  std::optional<plan::LaidStateMatch> match_laid(const plan::PlanStep& step, int index,
                                                 const plan::LaidDown& laid,
                                                 const vision::PinholeCamera& camera,
                                                 const cv::Mat1b& mask,
                                                 std::span<const vision::MaskRegion> exclude,
                                                 StepContext& ctx, nlohmann::json& record);
  // The first lay-down's other articles (plan::LaidStateMatchOptions::other_articles, by their
  // marginal): the belief's likeliest states of each laid as `laid` was (laid_state.cpp), each
  // charged per nat below the identified article's likeliest state (or the estimate, when more
  // likely). The best of them when its score
  // beats `planned_score` (the identified article's best) by other_article_margin; nothing
  // otherwise. Said in the progress and in `record["other_articles"]`.
  struct OtherArticleLayout {
    int article = -1;  // index into candidates_
    plan::LaidStateCandidate laid;
  };
  std::optional<OtherArticleLayout> match_other_articles(
      const plan::PlanStep& step, const plan::LaidDown& laid, double planned_score,
      const vision::PinholeCamera& camera, const cv::Mat1b& mask,
      std::span<const vision::MaskRegion> exclude, StepContext& ctx, nlohmann::json& record);
  // planning_ for `article` instead, the rest of the plan made from `laid` as it lies
  // (plan_from_laid) and put in place from step `index`: its next pair, or nothing with
  // planning_ unchanged (said in the progress and in `record`).
  std::optional<plan::GraspState> plan_for_other_article(
      const OtherArticleLayout& other, size_t index, const vision::PinholeCamera& camera,
      std::span<const vision::MaskRegion> exclude, StepContext& ctx, nlohmann::json& record);
  // plan_ keeps its first `keep` steps and goes on with `rest`, planned from `from` at step
  // `keep` + 1 (a state seen on the table or in the grippers); unfurlctl plan shows it
  // (laid_state.cpp).
  void replace_rest_of_plan(size_t keep, plan::GraspState from, plan::Plan rest);
  // The candidate being planned for and its index, or null (laid_state.cpp).
  const estimate::CandidateArticle* planned_candidate(int* index = nullptr) const;
  // `pairs` of `article` simulated at the pair simulation cache's bucket of `separation_m`, on
  // the solver pool (laid_state.cpp): the bucket, and how many were simulated now.
  std::pair<int, size_t> fill_pair_cache(const estimate::CandidateArticle& article,
                                         std::span<const std::pair<int, int>> pairs,
                                         double separation_m, StepContext& ctx);
  // Another state than the step's lies on the table (match_laid's best): the rest of the plan
  // made again from it as it lies (plan::RegraspPlanner::use_laid_start), its first pair among
  // the vertices `camera` can find on that layout. Nothing (said in the progress, and in
  // `record`) when no plan starts there.
  std::optional<plan::Plan> plan_from_laid(const plan::LaidStateCandidate& laid,
                                           const vision::PinholeCamera& camera,
                                           std::span<const vision::MaskRegion> exclude,
                                           StepContext& ctx, nlohmann::json& record);
  // Which state hangs after a table regrasp (plan/held_state_match.hpp; held_state.cpp): the
  // states near `intended`, simulated at the grippers' separation through the pair simulation
  // cache, hung at the real grippers and scored against `frame`. When one more than 5 cm from
  // the intended pair (the paper's test) fits best, the rest of the plan is made again from it
  // as held; true when the plan changed. Said in the progress and in `record`.
  bool replan_from_held(plan::GraspState intended, const Frame& frame, int index, StepContext& ctx,
                        nlohmann::json& record);
  // `held`'s hang simulated `separation_m` apart, for its next lay-down
  // (plan::RegraspPlanner::use_held_hang); why not, when it cannot be.
  Status use_hang_at(plan::GraspState held, double separation_m);
  // At the separation the last lift's spread left the grippers at.
  Status use_lift_hang(plan::GraspState held) {
    return use_hang_at(held, last_lift_spread_.separation_m);
  }
  // A step that lays `goal` down as the plan holds it and takes the same pair again from the
  // table (reconfigure_step.cpp): the targets on its predicted layout, each in reach; nothing
  // (said in the progress) when the arms cannot lay it down or reach them.
  std::optional<plan::PlanStep> retake_step(plan::GraspState goal, StepContext& ctx);
  int goal_retakes_ = 0;  // retake_step()s added since plan()
  Status grasp_from_table(const plan::LocatedGrasps& located, StepContext& ctx);
  // IK for both arms at once: the left against the right where it is, the right against the
  // left's solution; the error says which arm and why.
  Result<std::pair<robot::ArmJoints, robot::ArmJoints>> reach_both(const Eigen::Isometry3d& left,
                                                                   const Eigen::Isometry3d& right,
                                                                   const char* what) const;
  // Both grippers holding on the table: lift, back off the table, hang no wider than they held
  // the cloth on the table, then spread towards `separation_m` until taut (last_lift_spread_).
  Status lift_to_view(double separation_m, StepContext& ctx);
  // The taut spread (taut_spread.cpp). The force the cloth exerts on a gripper, read from its
  // arm's joint efforts.
  Result<Eigen::Vector3d> measured_tool_force_n(hw::Side side) const;
  // Both grippers holding: how hard the cloth pulls them together along the line between them
  // (newtons, the mean of a few reports).
  Result<double> measured_pull_n(StepContext& ctx);
  struct TautSpread {
    double separation_m = 0;     // where the grippers are left
    double pull_n = 0;           // the pull read there before any back-off
    double start_pull_n = 0;     // the pull read before the spread
    bool taut = false;           // the pull rose hang.taut_pull_n above start_pull_n before up_to_m
    double felt_m = 0;           // taut: the separation it was reached at
    bool reach_limited = false;  // the arms could not spread farther, short of taut and up_to_m
  };
  // Both grippers holding at a hang: they move apart hang.taut_step_m at a time, at their
  // height, up to `up_to_m` or as far as the arms reach, until the pull has risen
  // hang.taut_pull_n above what it was before the spread; from there they move
  // hang.taut_backoff_m back together (no nearer than they started where the arms cannot).
  // Already at or beyond `up_to_m`, nothing moves.
  Result<TautSpread> spread_until_taut(double up_to_m, StepContext& ctx);
  TautSpread last_lift_spread_;  // lift_to_view's
  // Writes `image` as <ctx.pictures_dir()>/<name>.png; the path, or empty (said in the log)
  // when it could not be written.
  std::string save_picture(StepContext& ctx, const std::string& name, const cv::Mat& image);

  HardwareRig& rig_;
  robot::RobotModel robot_;  // its base_travel_m, base_lateral_m follow the drives (sync_base)
  const DaemonConfig& config_;
  vision::CameraCalibration calibration_;
  estimate::EstimatorParameters parameters_;
  plan::PlannerConfig planner_config_;

  std::vector<estimate::CandidateArticle> candidates_;
  std::unique_ptr<estimate::PairSimulationCache> cache_;
  std::unique_ptr<estimate::Estimator> estimator_;
  std::unique_ptr<ArticlePlanning> planning_;  // the identified article's, from plan()
  std::optional<plan::Plan> plan_;
  std::optional<hw::Side> holder_;
  // The garment lies on the table, or is held over it (start_over lifts it from there): before
  // the pick-up backs off, and from a lay-down's release until the next lift backs off.
  bool garment_on_table_ = false;
  bool height_pending_ = false;
  // The last one-gripper hang's height observed: the two-point view's separation follows it
  // (HangConfig::view_sep).
  std::optional<double> last_height_m_;
  std::string last_lowest_;  // how hang_point() found its answer, for the progress line
  Eigen::Vector2d spread_axis_ = Eigen::Vector2d::UnitY();

  mutable std::mutex mutex_;
  nlohmann::json belief_snapshot_;  // top states, for belief() from the control thread
  // The run's pictures (save_picture): the last hang_point() reading's view, and counters.
  cv::Mat3b last_lowest_view_;
  int lowest_points_caught_ = 0;
  int belief_pictures_ = 0;
  nlohmann::json plan_snapshot_;  // plan_to_json of plan_, for plan_summary()
};

}  // namespace unfurl::daemon
