// GarmentRunSteps::reconfigure_step: one step of the plan (§VI, Fig. 8) on the hardware rig.
//  1. Lay the held state down (plan::LayDownMotion of the plan step, planned on the robot at the
//     table): the carry joints lift the garment in front of the table, the base drives up to it
//     (the garment crosses the edge clear of it), the grippers draw it back and down at 45°,
//     open, rise, and the arms park out of the head's view.
//  2. Find the next grasp points on the real cloth: the head looks at the laid garment, the frame
//     is segmented, and plan::locate_grasp_targets aligns the predicted on-table contour of the
//     laid state to the observed one and follows the alignment to the next pair's pixels, then
//     to the table plane. The picture of it goes beside the run record.
//  3. Grasp both from above, lift, back off the table (dragging the garment off its edge) and
//     hang the new pair at the view height, as far apart as its pair-table hang (the next
//     lay-down's carry holds it so).
//  4. Re-observe: a frame of the new hang, kept as a picture; the run record gets the step's
//     figures (the grasp points' distance from the planner's prediction, the alignment cost).
#include <algorithm>
#include <filesystem>

#include "garment_run_support.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/garment_run_steps.hpp"
#include "unfurl/estimate/observation.hpp"
#include "unfurl/plan/grasp_targets_picture.hpp"
#include "unfurl/robot/reach.hpp"
#include "unfurl/sim/ipm_solver.hpp"
#include "unfurl/vision/render.hpp"
#include "unfurl/vision/segmentation.hpp"

namespace unfurl::daemon {
namespace {

using namespace run_support;

// Tool point heights over the table a lift from a table grasp tries, highest first (the
// garment's bottom clears the table's edge more easily when the base backs off).
constexpr double kTableLiftHeights_m[] = {0.60, 0.50, 0.40, 0.30};
// A waypoint's base place differing by more than this is driven to.
constexpr double kBaseMoved_m = 1e-3;
// Intersection over union below which a laid garment is not where it was laid (the laid-state
// match's best candidate; the demo's and the e2e runs' matches that led on covered 0.21–0.89).
constexpr double kMinLaidOverlap = 0.1;
// Intersection over union below which the hang at the desired pair is not taken as the goal
// (the held state match's score of the desired pair's own hang). The e2e towel hangs whose best
// state was within 14 cm of the pair meant covered 0.65–0.80; seed 72's last, which ended done
// with the grippers 86 cm from the desired pair, 0.43. A first choice, not fitted.
constexpr double kMinGoalHangOverlap = 0.5;
// The desired pair by the plan is doubted when another state more than kSameGrasp_m off it
// covers the seen hang better by this much (the 2026-12-24 demo: the shoulders' hang 74%, a state
// 13.9 cm off 83.5%; the world held a point 9.8 cm from a shoulder). A first choice, not fitted.
constexpr double kGoalDoubtMargin = 0.05;
// Retakes of a doubted desired pair per plan.
constexpr int kMaxGoalRetakes = 2;
// Tilts of a table grasp's tool about the world's x axis (each leaning inwards, grasp_from_table).
constexpr double kTableGraspTilts_rad[] = {0.0, 0.3, 0.5};

// A from-above grasp pose turned `yaw_rad` about the vertical and tilted `tilt_rad` inwards (the
// left tool towards −y, the right towards +y).
Eigen::Isometry3d turned_grasp(Eigen::Isometry3d pose, hw::Side side, double yaw_rad,
                               double tilt_rad) {
  pose.linear() =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(side == hw::Side::left ? -tilt_rad : tilt_rad, Eigen::Vector3d::UnitX()) *
      pose.linear();
  return pose;
}

}  // namespace

std::string GarmentRunSteps::save_picture(StepContext& ctx, const std::string& name,
                                          const cv::Mat& image) {
  const std::string dir = ctx.pictures_dir();
  if (dir.empty()) return {};
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::string path = cat(dir, "/", name, ".png");
  if (ec) {
    ctx.progress(cat("picture ", path, " not written: ", ec.message()));
    return {};
  }
  if (auto s = vision::write_png(path, image); !s) {
    ctx.progress(cat("picture ", path, " not written: ", s.error().message));
    return {};
  }
  return path;
}

Status GarmentRunSteps::lay_down_held(const plan::PlanStep& step, StepContext& ctx) {
  const auto& waypoints = step.lay_down.waypoints;
  if (waypoints.size() < 4) {
    return Error{"the plan has no lay-down motion (planner.yaml grasp.check_reach is off)"};
  }
  // Each waypoint: the base drives to where it was planned, the arms holding their joints (the
  // draw back's carry is made backed off, in front of the table, and the base drives up with the
  // garment held so; the side drag drags by driving), then the arms move.
  using Kind = plan::LayDownWaypoint::Kind;
  for (const plan::LayDownWaypoint& w : waypoints) {
    if (std::abs(w.base_travel_m - robot_.base_travel_m) > kBaseMoved_m ||
        std::abs(w.base_lateral_m - robot_.base_lateral_m) > kBaseMoved_m) {
      if (auto s = drive_base(w.base_travel_m, w.base_lateral_m, ctx); !s) {
        return Error{cat("driving to the ", plan::to_string(w.kind), ": ", s.error().message)};
      }
    }
    if (w.kind == Kind::retreat) {
      for (hw::Side side : {hw::Side::left, hw::Side::right}) {
        if (auto s = open_gripper(side, ctx); !s) return s;
      }
      holder_.reset();
      garment_on_table_ = true;
    }
    const bool carrying = w.kind == Kind::carry || w.kind == Kind::start || w.kind == Kind::lower ||
                          w.kind == Kind::turn;
    if (auto s = move_arms(w.left_q, w.right_q, carrying ? kCarrySpeed_rad_s : kApproachSpeed_rad_s,
                           ctx);
        !s) {
      return Error{cat(plan::to_string(w.kind), ": ", s.error().message)};
    }
    // Cloth pulled out of a gripper (a hang spread wider than the garment held: a wrong
    // identification) is said at once, the other gripper still holding it (start_over hangs it
    // from there), not found on the table after the release.
    if (carrying && holder_) {
      if (auto s = check_holding({hw::Side::left, hw::Side::right},
                                 cat("during the lay-down's ", plan::to_string(w.kind)));
          !s) {
        return s;
      }
    }
  }
  return park(ctx);
}

Result<plan::LocatedGrasps> GarmentRunSteps::locate_next_grasps(const plan::PlanStep& step,
                                                                const plan::LaidDown& laid,
                                                                int index, StepContext& ctx,
                                                                nlohmann::json& laid_match) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  int on_table = 0;
  for (Eigen::Index v = 0; v < laid.positions_m.cols(); ++v) {
    if (!laid.on_table[size_t(v)]) continue;
    centre += laid.positions_m.col(v);
    ++on_table;
  }
  if (on_table == 0) return Error{"the laid-down prediction has no vertex on the table"};
  centre /= on_table;
  if (auto s = point_head(centre, ctx); !s) return s.error();
  // Parked, the grippers hang over the table's near half, in the head's view of what was laid
  // there: their dark blob joined the laid pants' silhouette (e2e seed 14). Swung out, and what
  // is still in view masked out, as in every other view.
  if (auto s = move_arms(swung_out_park_q(hw::Side::left), swung_out_park_q(hw::Side::right),
                         kCarrySpeed_rad_s, ctx);
      !s) {
    return Error{cat("swinging the arms out of the view: ", s.error().message)};
  }
  auto frame = settled_frame(ctx, config_.settle_frames);
  if (!frame) return frame.error();
  auto tools = measured_tools();
  if (!tools) return tools.error();
  const auto exclude = estimate::gripper_regions(frame->cameras.left, *tools);
  const cv::Mat3b image = to_mat(frame->frame.left);
  const cv::Mat1b mask = vision::segment_garment(image, {}, exclude);
  laid_match = nullptr;
  std::optional<plan::LaidStateMatch> match;
  if (planner_config_.match_laid_state) {
    match = match_laid(step, index, laid, frame->cameras.left, mask, exclude, ctx, laid_match);
  }
  // The points are kept where grasp_from_table can take them: on the table top, the grasp and
  // the lower of its approaches in reach at one of its wrist turns (the other arm is checked
  // there, with the order of the two grasps; e2e towel seed 72: a grasp in reach whose approach
  // was not, 3 cm short).
  plan::GraspTargetOptions grasp_options;
  grasp_options.table_top = robot_.table;
  grasp_options.reachable = [this](robot::Side side, const Eigen::Isometry3d& pose) {
    const hw::Side arm = side == robot::Side::left ? hw::Side::left : hw::Side::right;
    for (const double yaw_rad : kTableGraspYaws_rad) {
      for (const double tilt_rad : kTableGraspTilts_rad) {
        if (reaches_grasp_and_approach(robot_, side, turned_grasp(pose, arm, yaw_rad, tilt_rad),
                                       kPreGraspHeight_m / 2)) {
          return true;
        }
      }
    }
    return false;
  };
  const auto locate_on = [&](const plan::LaidDown& expected, plan::GraspState next) {
    return plan::locate_grasp_targets(frame->cameras.left, calibration_.table, expected,
                                      planning_->garment->mesh.triangles, mask, next,
                                      planner_config_.grasp, grasp_options, exclude);
  };
  // What was found goes beside the run record: the alignment, or the laid garment it failed on.
  const auto pictured = [&](Result<plan::LocatedGrasps> found) -> Result<plan::LocatedGrasps> {
    if (!found) {
      save_picture(ctx, cat("step-", index + 1, "-laid"), image);
      return found.error();
    }
    save_picture(ctx, cat("step-", index + 1, "-alignment"),
                 plan::draw_located_grasps(image, *found));
    return found;
  };
  // The identified article can be wrong (the t-shirt taken for the skirt or the towel in about
  // half the demos): at the first lay-down the likeliest states of the articles next in the
  // belief are laid down too, and one that covers the seen garment clearly better is planned
  // for instead. Before the overlap floor below: a wrong article's layouts can all miss.
  if (match && index == 0) {
    if (auto other = match_other_articles(step, laid, match->best().score, frame->cameras.left,
                                          mask, exclude, ctx, laid_match)) {
      auto next = plan_for_other_article(*other, size_t(index), frame->cameras.left, exclude, ctx,
                                         laid_match);
      if (next) {
        laid_match["used"] = "other_article";
        return pictured(locate_on(other->laid.laid, *next));
      }
    }
  }
  // Covering almost none of the seen garment, no state near the estimate lies where it was laid:
  // the cloth slid or fell on the way down (the towel at e2e seed 71, 47–57 cm from the plan and
  // partly over the table's edge), and an alignment to it would send the jaws anywhere.
  if (match && match->best().overlap < kMinLaidOverlap) {
    save_picture(ctx, cat("step-", index + 1, "-laid"), image);
    return Error{cat("the garment seen on the table is not where it was laid: no state near (",
                     step.from.left, ", ", step.from.right, ") covers more than ",
                     std::round(match->best().overlap * 1000) / 10, "% of it (at least ",
                     kMinLaidOverlap * 100, "%)")};
  }
  const bool matched_other = match && match->best().state != step.from;
  // The plan's next pair was chosen on the estimate's layout; on another state's, the planner
  // chooses again among what that layout shows (the towel at e2e seed 71: the better-covering
  // state hid the plan's next corner under a fold, and the jaws closed on nothing where the
  // estimate's layout had it).
  if (matched_other) {
    if (auto replanned =
            plan_from_laid(match->best(), frame->cameras.left, exclude, ctx, laid_match)) {
      auto on_best = locate_on(match->best().laid, replanned->steps.front().to);
      if (on_best) {
        replace_rest_of_plan(size_t(index), match->best().state, std::move(*replanned));
        laid_match["used"] = "replanned";
        return pictured(std::move(on_best));
      }
      ctx.progress(cat("laid state: the new plan's next pair on (", match->best().state.left, ", ",
                       match->best().state.right, ")'s layout: ", on_best.error().message));
    }
  }
  auto located = locate_on(matched_other ? match->best().laid : laid, step.to);
  // The better-fitting state can hide a vertex of the next pair inside its outline (the demo's
  // t-shirt: a shoulder 29 px in, past max_vertex_to_contour_px): the plan was made for the
  // estimate's layout, whose outline has it, so that one is tried before giving up.
  if (!located && matched_other) {
    ctx.progress(cat("laid state: on (", match->best().state.left, ", ", match->best().state.right,
                     ")'s layout: ", located.error().message, "; on the estimate's"));
    laid_match["used"] = "estimate";
    located = locate_on(laid, step.to);
  } else if (matched_other) {
    laid_match["used"] = "best";
  }
  return pictured(std::move(located));
}

Status GarmentRunSteps::grasp_from_table(const plan::LocatedGrasps& located, StepContext& ctx) {
  const plan::LocatedGrasp* grasps[2] = {&located.left, &located.right};
  // A point found on cloth that hangs over the table's edge back-projects onto the table's plane
  // beyond the table (the demo: both of a pair 12 cm in front of the near edge, refused by the
  // IK as a wrist collision): said as what it is.
  for (const plan::LocatedGrasp* g : grasps) {
    if (!plan::over_table_top(robot_.table, g->point_m)) {
      const Eigen::Vector3d p = g->point_m;
      return Error{cat("vertex ", g->vertex, " was found at (", p.x(), ", ", p.y(),
                       "), off the table top: the cloth there hangs over the table's edge")};
    }
  }
  // One arm grasps (above, down, close), then the other, each reach checked against the other
  // arm where it will be; the order and the approach height are the first of these for which
  // all four poses are reachable before anything moves (the planner checked the two grasp poses
  // together, not the approaches: a right wrist above its point collided with the left forearm
  // at its grasp).
  auto parked_left = measured_joints(hw::Side::left);
  if (!parked_left) return parked_left.error();
  auto parked_right = measured_joints(hw::Side::right);
  if (!parked_right) return parked_right.error();
  struct Move {
    hw::Side side;
    robot::ArmJoints q;
    bool close;
  };
  std::vector<Move> sequence;
  std::string refusal;
  // Points close together near the centre line put one wrist into the other straight above them
  // (the pants' waist corners, e2e seed 17: 7 cm): the tools then tilt, each approach leaning
  // inwards so that its wrist stands further out (about the world's x axis through the point).
  // A point the plan found reachable may lie where the real cloth puts it a few centimetres out
  // of it at the planned yaw (the demo's t-shirt: both arms' IK ended 7 and 13 mm from their
  // grasps at (0.75, 0.32) and (0.73, 0.43)): the wrist then turns about the vertical.
  for (const double yaw_rad : kTableGraspYaws_rad) {
    if (!sequence.empty()) break;
    for (const double tilt_rad : kTableGraspTilts_rad) {
      for (const hw::Side first : {hw::Side::left, hw::Side::right}) {
        for (const double approach_m : {kPreGraspHeight_m, kPreGraspHeight_m / 2}) {
          std::array<robot::ArmJoints, 2> at = {*parked_left, *parked_right};
          std::vector<Move> moves;
          bool reachable = true;
          for (int k = 0; k < 2 && reachable; ++k) {
            const hw::Side side = k == 0 ? first : other(first);
            const int i = static_cast<int>(side);
            const Eigen::Isometry3d grasp = turned_grasp(grasps[i]->pose, side, yaw_rad, tilt_rad);
            Eigen::Isometry3d above = grasp;
            above.translation().z() += approach_m;
            for (const auto& [pose, close] : {std::pair{above, false}, std::pair{grasp, true}}) {
              const robot::ReachAnswer answer = robot::check_reach(robot_, robot_side(side), pose,
                                                                   &at[static_cast<size_t>(1 - i)]);
              if (!answer.reachable) {
                const Eigen::Vector3d p = pose.translation();
                refusal = cat("the ", name_of(side), " arm cannot reach (", p.x(), ", ", p.y(),
                              ", ", p.z(), "): ", answer.reason);
                reachable = false;
                break;
              }
              at[static_cast<size_t>(i)] = answer.q;
              moves.push_back({side, answer.q, close});
            }
          }
          if (reachable) {
            sequence = std::move(moves);
            break;
          }
        }
        if (!sequence.empty()) break;
      }
      if (!sequence.empty()) break;
    }
  }
  if (sequence.empty()) return Error{refusal};
  for (size_t k = 0; k < sequence.size(); ++k) {
    const Move& move = sequence[k];
    const double speed = move.close ? kApproachSpeed_rad_s : kCarrySpeed_rad_s;
    if (auto s = move_arm(move.side, move.q, speed, ctx); !s) return s;
    if (!move.close) continue;
    bool holding = false;
    if (auto s = close_gripper(move.side, holding, ctx); !s) return s;
    if (holding) continue;
    const plan::LocatedGrasp& grasp = *grasps[static_cast<int>(move.side)];
    const Eigen::Vector3d p = grasp.point_m;
    const std::string missed =
        cat("the ", name_of(move.side), " gripper closed on nothing at vertex ", grasp.vertex, " (",
            p.x(), ", ", p.y(), ", ", p.z(), ")");
    // The seen outline can sit a little beyond the real cloth (folded cloth lies higher than
    // plan::GraspTargetOptions::cloth_surface_m; the 2026-12-24 demo: the nearest cloth 2.5 cm
    // from the jaws, caught by this retry). Once more, as far again into the seen cloth as the
    // grasp was inset from the outline.
    const Eigen::Vector3d inwards = grasp.point_m - grasp.edge_point_m;
    if (k == 0 || inwards.norm() < 1e-4) return Error{missed};
    ctx.progress(
        cat(missed, "; once more ", std::round(inwards.norm() * 1000) / 10, " cm further in"));
    if (auto s = open_gripper(move.side, ctx); !s) return s;
    if (auto s = move_arm(move.side, sequence[k - 1].q, kApproachSpeed_rad_s, ctx); !s) return s;
    Eigen::Isometry3d deeper = robot_.tool_pose(robot_side(move.side), move.q);
    deeper.translation() += Eigen::Vector3d(inwards.x(), inwards.y(), 0);
    auto deeper_q = reach(move.side, deeper, "the deeper grasp");
    if (!deeper_q) return Error{cat(missed, "; ", deeper_q.error().message)};
    if (auto s = move_arm(move.side, *deeper_q, kApproachSpeed_rad_s, ctx); !s) return s;
    if (auto s = close_gripper(move.side, holding, ctx); !s) return s;
    if (!holding)
      return Error{
          cat(missed, ", and again ", std::round(inwards.norm() * 1000) / 10, " cm further in")};
  }
  return {};
}

Result<std::pair<robot::ArmJoints, robot::ArmJoints>> GarmentRunSteps::reach_both(
    const Eigen::Isometry3d& left, const Eigen::Isometry3d& right, const char* what) const {
  // The left arm against the right where it is, the right against the left's solution; else
  // the other way round (an IK solution found against where one arm is now can put its wrist
  // where the other's goes: the infant pants' waist corners at the final hang, e2e seed 20).
  Result<std::pair<robot::ArmJoints, robot::ArmJoints>> left_first = Error{""};
  if (auto left_q = reach(hw::Side::left, left, what); !left_q) {
    left_first = left_q.error();
  } else if (const robot::ReachAnswer right_answer =
                 robot::check_reach(robot_, robot::Side::right, right, &*left_q);
             !right_answer.reachable) {
    left_first = Error{cat(what, ": the right arm: ", right_answer.reason)};
  } else {
    return std::pair{*left_q, right_answer.q};
  }
  if (auto right_q = reach(hw::Side::right, right, what); right_q) {
    const robot::ReachAnswer left_answer =
        robot::check_reach(robot_, robot::Side::left, left, &*right_q);
    if (left_answer.reachable) return std::pair{left_answer.q, *right_q};
  }
  return left_first;
}

Status GarmentRunSteps::lift_to_view(double separation_m, StepContext& ctx) {
  // Straight up, tool down, as high as both arms reach there.
  auto left_tool = measured_tool(hw::Side::left);
  if (!left_tool) return left_tool.error();
  auto right_tool = measured_tool(hw::Side::right);
  if (!right_tool) return right_tool.error();
  // Grasps close together can put a wrist into the other forearm straight above them (the
  // infant pants' waist corners, seed 15): the grippers then also move apart as they lift, up to
  // the separation they will hang at (the cloth between them is not stretched past it), and turn
  // about the vertical.
  const Eigen::Vector2d apart = (left_tool->translation() - right_tool->translation()).head<2>();
  const double held_m = apart.norm();
  const Eigen::Vector2d outwards =
      held_m > 1e-6 ? Eigen::Vector2d(apart / held_m) : Eigen::Vector2d::UnitY();
  Result<std::pair<robot::ArmJoints, robot::ArmJoints>> lift = Error{"no lift height tried"};
  Result<std::pair<robot::ArmJoints, robot::ArmJoints>> first_refusal = Error{""};
  for (double height_m : kTableLiftHeights_m) {
    for (double spread_m : {0.0, 0.05, 0.10}) {
      if (spread_m > 0 && held_m + spread_m > separation_m) break;
      for (double turn_rad : {0.0, 0.4, -0.4}) {
        Eigen::Isometry3d left = *left_tool, right = *right_tool;
        left.translation().head<2>() += 0.5 * spread_m * outwards;
        right.translation().head<2>() -= 0.5 * spread_m * outwards;
        left.translation().z() = right.translation().z() = robot_.table_top_z_m() + height_m;
        left.linear() = Eigen::AngleAxisd(turn_rad, Eigen::Vector3d::UnitZ()) * left.linear();
        right.linear() = Eigen::AngleAxisd(-turn_rad, Eigen::Vector3d::UnitZ()) * right.linear();
        lift = reach_both(left, right, "lift");
        if (lift) break;
        if (first_refusal.error().message.empty()) first_refusal = lift;
      }
      if (lift) break;
    }
    if (lift) break;
  }
  // The straight lift's refusal says most about why (the variations are fallbacks).
  if (!lift) return first_refusal.error();
  if (auto s = move_arms(lift->first, lift->second, kApproachSpeed_rad_s, ctx); !s) {
    return Error{cat("lift: ", s.error().message)};
  }
  holder_ = hw::Side::left;  // both hold; holder_ names the one a later lowest-point step keeps
  // Back first, then sideways to where the next lay-down starts (it is planned from there).
  garment_on_table_ = false;
  if (auto s = drive_base(config_.hang.base_travel_m, robot_.base_lateral_m, ctx); !s) {
    return Error{cat("backing off the table: ", s.error().message)};
  }
  if (auto s = drive_base(config_.hang.base_travel_m, 0.0, ctx); !s) {
    return Error{cat("driving back in front of the table: ", s.error().message)};
  }
  if (auto s = point_head(in_world(config_.hang.view_look_at_m), ctx); !s) return s;
  // No wider than the table grasps were apart (the cloth between them lay flat there), then
  // felt towards `separation_m`: the points taken are where the camera found them, not
  // necessarily the planned ones (today's demo: spread blindly to 0.35 m, the cloth slipped).
  // Grasps close on the table can be too close to hang: the wrists, side by side at the hang,
  // collide (the demo: table grasps ~3 cm apart after a bad alignment). Then 2 cm wider at a
  // time, up to `separation_m`.
  const double first_half_m = std::min(separation_m, held_m) / 2;
  const auto hang_at = [&](double half) {
    return reach_both(hang_pose(hw::Side::left, half, config_.hang.view_z_m),
                      hang_pose(hw::Side::right, -half, config_.hang.view_z_m), "to the hang");
  };
  double half_m = first_half_m;
  auto hang = hang_at(half_m);
  const auto narrowest_refusal = hang;
  while (!hang && half_m + 0.01 < separation_m / 2) {
    half_m = std::min(half_m + 0.01, separation_m / 2);
    hang = hang_at(half_m);
  }
  if (!hang) return narrowest_refusal.error();
  if (half_m > first_half_m) {
    ctx.progress(cat("lift: hung ", std::round(2 * half_m * 100) / 100, " m apart, not ",
                     std::round(2 * first_half_m * 100) / 100, " m: the arms collide closer"));
  }
  if (auto s = move_arms(hang->first, hang->second, kCarrySpeed_rad_s, ctx); !s) return s;
  auto spread = spread_until_taut(separation_m, ctx);
  if (!spread) return spread.error();
  last_lift_spread_ = *spread;
  return {};
}

Status GarmentRunSteps::use_hang_at(plan::GraspState held, double separation_m) {
  if (!planning_->model) {
    return Error{cat("no model of ", planning_->article_id, " to simulate the hang")};
  }
  sim::IpmSolver solver(*planning_->model);
  sim::PairRecord hang = sim::simulate_pair(solver, held.left, held.right, separation_m);
  if (hang.status != sim::SolveStatus::optimal) {
    return Error{cat("the hang held ", separation_m, " m apart: ", sim::to_string(hang.status))};
  }
  return planning_->planner->use_held_hang(std::move(hang));
}

std::optional<plan::PlanStep> GarmentRunSteps::retake_step(plan::GraspState goal,
                                                           StepContext& ctx) {
  plan::RegraspPlanner& planner = *planning_->planner;
  const std::string pair = cat("(", goal.left, ", ", goal.right, ")");
  // Taut short of its pair-table hang, it is laid down from the hang as held (as any next
  // lay-down after a lift, below in reconfigure_step).
  if (last_lift_spread_.taut) (void)use_lift_hang(goal);
  if (!planner.lay_down_motion(goal)) {
    const std::string as_held = planner.lay_down_motion(goal).error().message;
    // Too deep to lay down so (the t-shirt's shoulders hang 0.70 m deep 0.44 m apart): held
    // hang.lay_down_sep_m apart, as the first lay-down falls back to (Plan), the lay-down's first
    // move bringing the grippers together.
    const double closer_m = config_.hang.lay_down_sep_m;
    const Status narrower = use_hang_at(goal, closer_m);
    if (!narrower || !planner.lay_down_motion(goal)) {
      ctx.progress(
          cat("held state: ", pair, " is not laid down again: ", as_held, "; nor held ", closer_m,
              " m apart: ",
              narrower ? planner.lay_down_motion(goal).error().message : narrower.error().message));
      return std::nullopt;
    }
    ctx.progress(cat("held state: ", pair, " cannot be laid down as held; held ", closer_m,
                     " m apart it can"));
  }
  const Result<plan::LayDownMotion>& motion = planner.lay_down_motion(goal);
  auto laid = planner.laid_down(goal);
  if (!laid) {
    ctx.progress(cat("held state: ", pair, " is not laid down again: ", laid.error().message));
    return std::nullopt;
  }
  plan::PlanStep step;
  step.from = step.to = goal;
  step.lay_down = *motion;
  step.left = planner.target(*laid, goal.left, robot::Side::left);
  step.right = planner.target(*laid, goal.right, robot::Side::right, &step.left.reach.q);
  for (const plan::GraspTarget* t : {&step.left, &step.right}) {
    if (!t->reach.reachable) {
      ctx.progress(cat("held state: ", pair, " is not laid down again: vertex ", t->vertex,
                       " laid out of reach: ", t->reach.reason));
      return std::nullopt;
    }
  }
  step.cost = planner.config().cost.per_regrasp;
  return step;
}

Result<StepReport> GarmentRunSteps::reconfigure_step(StepContext& ctx, int index) {
  if (!plan_ || !planning_) return Error{"reconfigure: no plan"};
  if (plan_->steps.empty()) {
    if (auto s = check_holding({hw::Side::left, hw::Side::right}, "at the desired pair"); !s) {
      return s.error();
    }
    StepReport report;
    report.summary = "the garment is held at its desired pair: nothing to regrasp";
    report.goal_reached = true;
    return report;
  }
  size_t count = plan_->steps.size();
  if (index < 0 || size_t(index) >= count) {
    return Error{cat("reconfigure: step ", index + 1, " of a ", count, "-step plan")};
  }
  // A copy: locating the next grasps can plan the rest again (plan_from_laid).
  plan::PlanStep step = plan_->steps[size_t(index)];
  std::string what = cat("reconfigure step ", index + 1, " of ", count);
  auto laid = planning_->planner->laid_down(step.from);
  if (!laid) return Error{cat(what, ": ", laid.error().message)};

  ctx.progress(cat(what, ": laying (", step.from.left, ", ", step.from.right, ") down, ",
                   std::round(laid->depth_m * 100) / 100, " m deep, by the ",
                   plan::to_string(laid->way)));
  if (auto s = lay_down_held(step, ctx); !s) {
    return Error{cat(what, ": lay down: ", s.error().message)};
  }
  if (ctx.stop_requested()) return Error{cat(what, ": stopped after the lay-down")};
  // The head looks and the arms grasp from where the planner checked the grasps' reach.
  if (auto s = drive_base(0.0, step.left.base_lateral_m, ctx); !s) {
    return Error{cat(what, ": to the grasp place: ", s.error().message)};
  }

  ctx.progress(
      cat(what, ": finding vertices ", step.to.left, " and ", step.to.right, " on the table"));
  nlohmann::json laid_match;
  auto located = locate_next_grasps(step, *laid, index, ctx, laid_match);
  if (!located) return Error{cat(what, ": locating the next grasp: ", located.error().message)};
  if (plan_->steps[size_t(index)].from != step.from) {
    step = plan_->steps[size_t(index)];
    count = plan_->steps.size();
    what = cat("reconfigure step ", index + 1, " of ", count);
  }
  // How far the real cloth lies from the prediction: the seen outline points against the laid
  // model's vertices.
  const double left_off_m = (located->left.edge_point_m - step.left.table_point_m).norm();
  const double right_off_m = (located->right.edge_point_m - step.right.table_point_m).norm();
  ctx.progress(cat(what, ": seen ", std::round(left_off_m * 1000) / 10, " and ",
                   std::round(right_off_m * 1000) / 10,
                   " cm from where the plan predicted them; grasping"));
  if (auto s = grasp_from_table(*located, ctx); !s) {
    return Error{cat(what, ": regrasp: ", s.error().message)};
  }

  // The next lay-down's carry holds the new pair at its pair-table separation; the last one
  // hangs so too (as the paper's desired configuration is defined: the pair's two-point hang).
  double separation_m = config_.hang.lay_down_sep_m;
  if (auto next = planning_->planner->laid_down(step.to); next) separation_m = next->separation_m;
  if (auto s = lift_to_view(separation_m, ctx); !s) {
    return Error{cat(what, ": lift: ", s.error().message)};
  }
  auto frame = settled_frame(ctx, config_.settle_frames);
  if (!frame) return Error{cat(what, ": ", frame.error().message)};
  if (auto s = check_holding({hw::Side::left, hw::Side::right}, "after the lift"); !s) {
    return Error{cat(what, ": ", s.error().message)};
  }
  const std::string held_picture =
      save_picture(ctx, cat("step-", index + 1, "-held"), to_mat(frame->frame.left));

  // The hang is another look at what the jaws took, and so is where the cloth went taut (the
  // held state match weighs both): a wrong pair held is planned from again.
  nlohmann::json held_match;
  const bool replanned =
      planner_config_.match_laid_state && replan_from_held(step.to, *frame, index, ctx, held_match);
  if (replanned) count = plan_->steps.size();
  // The desired pair by the plan, but another state fits the hang clearly better and no plan
  // starts from it as held (replan_from_held; in the demo its hang could not be laid down): the
  // desired pair is laid down as the plan holds it and taken again from the table, where the
  // laid-state match sees what really lies there and plans from it.
  bool retaking = false;
  if (!replanned && size_t(index) + 1 == count && held_match.is_object() &&
      held_match.value("best_off_m", 0.0) > kSameGrasp_m &&
      held_match.value("best_overlap", 0.0) >=
          held_match.value("intended_overlap", 1.0) + kGoalDoubtMargin &&
      goal_retakes_ < kMaxGoalRetakes) {
    if (auto retake = retake_step(step.to, ctx)) {
      ++goal_retakes_;
      plan::Plan rest;
      rest.cost = retake->cost;
      rest.steps.push_back(std::move(*retake));
      replace_rest_of_plan(count, step.to, std::move(rest));
      count = plan_->steps.size();
      retaking = true;
    }
  }
  // Taut short of the pair table's hang, the pair meant still held: the next lay-down is planned
  // again from the hang as held.
  if (!replanned && !retaking && last_lift_spread_.taut && size_t(index) + 1 < count) {
    ctx.progress(cat(what, ": the cloth went taut ",
                     std::round(last_lift_spread_.felt_m * 100) / 100, " m apart, short of ",
                     std::round(separation_m * 100) / 100,
                     " m: the next lay-down from the hang held ",
                     std::round(last_lift_spread_.separation_m * 100) / 100, " m apart"));
    if (auto s = use_lift_hang(step.to); !s) return Error{cat(what, ": ", s.error().message)};
    const Result<plan::LayDownMotion>& motion = planning_->planner->lay_down_motion(step.to);
    if (!motion) {
      return Error{cat(what, ": the hang held ", last_lift_spread_.separation_m,
                       " m apart cannot be laid down: ", motion.error().message)};
    }
    plan_->steps[size_t(index) + 1].lay_down = *motion;
  }

  StepReport report;
  report.goal_reached = size_t(index) + 1 == count;
  // The goal is what the camera sees, not what the plan meant: a desired pair whose hang does not
  // look like the seen one ends the attempt (the garment is held, so the next one starts at the
  // lowest-point regrasps).
  // Nor is it a pair whose cloth the lift's spread contradicts (the 2026-12-24 demo: a t-shirt
  // taken for the towel ended `done` holding the towel's top corners, 0.5 m apart along the
  // cloth, where the cloth went taut 0.09 m apart).
  if (report.goal_reached && !replanned && held_match.value("agreeing", -1) == 0 &&
      !held_match.value("intended_agrees", true)) {
    return Error{cat(what, ": holding (", step.to.left, ", ", step.to.right, ") by the plan, but ",
                     held_match.value("spread", std::string("the lift's spread")),
                     " does not fit its cloth: not taken as the desired pair")};
  }
  if (report.goal_reached && !replanned && held_match.contains("intended_overlap")) {
    const double overlap = held_match["intended_overlap"].get<double>();
    if (overlap < kMinGoalHangOverlap) {
      return Error{cat(what, ": holding (", step.to.left, ", ", step.to.right,
                       ") by the plan, but its hang covers ", std::round(overlap * 1000) / 10,
                       "% of the seen one (at least ", kMinGoalHangOverlap * 100,
                       "%): not taken as the desired pair")};
    }
  }
  // The laid garment's outline took the plan to another article (match_other_articles).
  const std::string switched =
      laid_match.is_object() && laid_match.value("used", std::string()) == "other_article"
          ? cat(" of ", planning_->article_id, " (not ",
                laid_match["article"].value("from", std::string("?")),
                ": its layout on the table fitted better)")
          : std::string();
  report.summary =
      cat(what, ": now holding (", step.to.left, ", ", step.to.right, ")", switched,
          report.goal_reached ? ", the desired pair" : "",
          replanned ? cat(" by the plan; by its hang (", held_match["best"][0].get<int>(), ", ",
                          held_match["best"][1].get<int>(), "), planned again")
                    : std::string(),
          retaking ? cat(", the desired pair by the plan; by its hang (",
                         held_match["best"][0].get<int>(), ", ", held_match["best"][1].get<int>(),
                         "): laid down to be taken again")
                   : std::string());
  const auto grasp_json = [](const plan::LocatedGrasp& g, const plan::GraspTarget& planned) {
    return nlohmann::json{
        {"vertex", g.vertex},
        {"edge_point_m", vec(g.edge_point_m)},
        {"grasp_point_m", vec(g.point_m)},
        {"planned_m", vec(planned.table_point_m)},
        {"off_plan_m", std::round((g.edge_point_m - planned.table_point_m).norm() * 1e4) / 1e4},
        {"vertex_to_contour_px", g.vertex_to_contour_px},
        {"moved_onto_cloth_px", std::round(g.moved_onto_cloth_px * 10) / 10}};
  };
  report.observation = {{"kind", "reconfigure_step"},
                        {"step", index + 1},
                        {"from", {step.from.left, step.from.right}},
                        {"to", {step.to.left, step.to.right}},
                        {"laid_depth_m", std::round(laid->depth_m * 1e4) / 1e4},
                        {"lay_down_pitch_rad", step.lay_down.pitch_rad},
                        {"alignment_cost", located->alignment.cost},
                        {"left", grasp_json(located->left, step.left)},
                        {"right", grasp_json(located->right, step.right)},
                        {"separation_m", separation_m},
                        {"frame", frame->frame.sequence}};
  if (!laid_match.is_null()) report.observation["laid_match"] = laid_match;
  if (!held_match.is_null()) report.observation["held_match"] = held_match;
  if (!held_picture.empty()) report.observation["picture"] = held_picture;
  return report;
}

}  // namespace unfurl::daemon
