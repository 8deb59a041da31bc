#include "unfurl/eval/observation_file.hpp"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/vision/render.hpp"

namespace unfurl::eval {

namespace {

constexpr const char* kFormat = "unfurl-observations-1";

const char* to_string(StepKind kind) {
  switch (kind) {
    case StepKind::pick_up:
      return "pick_up";
    case StepKind::lowest_point_regrasp:
      return "lowest_point_regrasp";
    case StepKind::second_grasp_and_spread:
      return "second_grasp_and_spread";
    case StepKind::release_and_hang:
      return "release_and_hang";
    case StepKind::below_holder_grasp_and_spread:
      return "below_holder_grasp_and_spread";
  }
  return "?";
}

nlohmann::json matrix_json(const Eigen::Isometry3d& pose) {
  nlohmann::json out = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out.push_back(pose.matrix()(r, c));
  }
  return out;
}

Result<Eigen::Isometry3d> matrix_from(const nlohmann::json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 16) {
    return Error{cat(where, ": must be 16 numbers (a row-major 4×4 pose)")};
  }
  Eigen::Matrix4d m;
  for (int k = 0; k < 16; ++k) {
    if (!value[k].is_number()) return Error{cat(where, "[", k, "]: not a number")};
    m(k / 4, k % 4) = value[k].get<double>();
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0 ||
      m.row(3) != Eigen::RowVector4d(0, 0, 0, 1) || !m.allFinite()) {
    return Error{cat(where, ": not a rigid transform (rotation orthonormal, last row 0 0 0 1)")};
  }
  Eigen::Isometry3d pose;
  pose.matrix() = m;
  return pose;
}

Result<double> number(const nlohmann::json& object, const std::string& key,
                      const std::string& where) {
  if (!object.contains(key)) return Error{cat(where, ".", key, ": missing")};
  if (!object[key].is_number()) return Error{cat(where, ".", key, ": not a number")};
  return object[key].get<double>();
}

nlohmann::json camera_json(const vision::PinholeCamera& c) {
  return {{"width_px", c.width},
          {"height_px", c.height},
          {"fx_px", c.fx},
          {"fy_px", c.fy},
          {"cx_px", c.cx},
          {"cy_px", c.cy},
          {"world_from_camera", matrix_json(c.world_from_camera)}};
}

Result<vision::PinholeCamera> camera_from(const nlohmann::json& camera, const std::string& cw) {
  if (!camera.is_object()) return Error{cat(cw, ": must be an object")};
  auto width = number(camera, "width_px", cw), height = number(camera, "height_px", cw);
  auto fx = number(camera, "fx_px", cw), fy = number(camera, "fy_px", cw);
  auto cx = number(camera, "cx_px", cw), cy = number(camera, "cy_px", cw);
  for (const auto* r : {&width, &height, &fx, &fy, &cx, &cy}) {
    if (!*r) return r->error();
  }
  if (*width < 1 || *height < 1 || *fx <= 0 || *fy <= 0) {
    return Error{cat(cw, ": image size and focal lengths must be positive")};
  }
  vision::PinholeCamera c;
  c.width = int(*width), c.height = int(*height);
  c.fx = *fx, c.fy = *fy, c.cx = *cx, c.cy = *cy;
  auto pose = matrix_from(camera.value("world_from_camera", nlohmann::json()),
                          cat(cw, ".world_from_camera"));
  if (!pose) return pose.error();
  c.world_from_camera = *pose;
  return c;
}

}  // namespace

ObservationSequence observable_part(const WorldSequence& sequence) {
  return {sequence.garment_id,  sequence.seed,         sequence.camera,
          sequence.view_camera, sequence.right_camera, sequence.steps};
}

Status write_observations(const std::string& dir, const ObservationSequence& sequence) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) return Error{cat(dir, ": ", error.message())};
  nlohmann::json doc{{"format", kFormat},
                     {"garment", sequence.garment_id},
                     {"seed", sequence.seed},
                     {"camera", camera_json(sequence.camera)}};
  if (sequence.view_camera) doc["view_camera"] = camera_json(*sequence.view_camera);
  if (sequence.right_camera) doc["right_camera"] = camera_json(*sequence.right_camera);
  doc["steps"] = nlohmann::json::array();
  for (size_t k = 0; k < sequence.steps.size(); ++k) {
    const auto& step = sequence.steps[k];
    const std::string frame = cat("step-", k, ".png");
    if (auto s = vision::write_png(cat(dir, "/", frame), step.frame); !s) return s;
    nlohmann::json entry{{"kind", to_string(step.kind)},
                         {"holding", step.holding == estimate::Gripper::left ? "left" : "right"},
                         {"frame", frame},
                         {"left_tool", matrix_json(step.tool_poses[0])},
                         {"right_tool", matrix_json(step.tool_poses[1])}};
    if (step.kind == StepKind::below_holder_grasp_and_spread) {
      entry["depth_m"] = step.below_holder_depth_m;
    }
    if (sequence.right_camera && !step.right_frame.empty()) {
      const std::string right_frame = cat("step-", k, "-right.png");
      if (auto s = vision::write_png(cat(dir, "/", right_frame), step.right_frame); !s) return s;
      entry["right_frame"] = right_frame;
    }
    doc["steps"].push_back(std::move(entry));
  }
  return write_file_atomic(cat(dir, "/observations.json"), doc.dump(1) + "\n");
}

Result<ObservationSequence> read_observations(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::parse_error& e) {
    return Error{cat(path, ": not valid JSON: ", e.what())};
  }
  if (!doc.is_object() || doc.value("format", "") != kFormat) {
    return Error{cat(path, ": format: must be ", kFormat)};
  }
  ObservationSequence sequence;
  if (doc.contains("garment") && doc["garment"].is_string()) sequence.garment_id = doc["garment"];
  if (doc.contains("seed") && doc["seed"].is_number_unsigned()) sequence.seed = doc["seed"];
  if (!doc.contains("camera") || !doc["camera"].is_object())
    return Error{cat(path, ": camera: missing")};
  auto camera = camera_from(doc["camera"], cat(path, ": camera"));
  if (!camera) return camera.error();
  sequence.camera = *camera;
  if (doc.contains("view_camera")) {
    auto view = camera_from(doc["view_camera"], cat(path, ": view_camera"));
    if (!view) return view.error();
    sequence.view_camera = *view;
  }
  if (doc.contains("right_camera")) {
    auto right = camera_from(doc["right_camera"], cat(path, ": right_camera"));
    if (!right) return right.error();
    sequence.right_camera = *right;
  }
  if (!doc.contains("steps") || !doc["steps"].is_array() || doc["steps"].empty()) {
    return Error{cat(path, ": steps: must be a non-empty list")};
  }
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  for (size_t k = 0; k < doc["steps"].size(); ++k) {
    const auto& s = doc["steps"][k];
    const std::string where = cat(path, ": steps[", k, "]");
    if (!s.is_object()) return Error{cat(where, ": must be an object")};
    ObservedStep step;
    const std::string kind = s.value("kind", "");
    bool known = false;
    for (StepKind k :
         {StepKind::pick_up, StepKind::lowest_point_regrasp, StepKind::second_grasp_and_spread,
          StepKind::release_and_hang, StepKind::below_holder_grasp_and_spread}) {
      if (kind == to_string(k)) step.kind = k, known = true;
    }
    if (!known) {
      return Error{cat(where, ".kind: '", kind,
                       "' (known: pick_up, lowest_point_regrasp, second_grasp_and_spread, "
                       "release_and_hang, below_holder_grasp_and_spread)")};
    }
    if (step.kind == StepKind::below_holder_grasp_and_spread) {
      auto depth = number(s, "depth_m", where);
      if (!depth) return depth.error();
      if (!(*depth > 0 && *depth < 2)) {
        return Error{cat(where, ".depth_m: ", *depth, " (a depth below the holder, 0 to 2 m)")};
      }
      step.below_holder_depth_m = *depth;
    }
    const std::string holding = s.value("holding", "");
    if (holding != "left" && holding != "right") {
      return Error{cat(where, ".holding: '", holding, "' (left or right)")};
    }
    step.holding = holding == "left" ? estimate::Gripper::left : estimate::Gripper::right;
    auto left = matrix_from(s.value("left_tool", nlohmann::json()), cat(where, ".left_tool"));
    if (!left) return left.error();
    auto right = matrix_from(s.value("right_tool", nlohmann::json()), cat(where, ".right_tool"));
    if (!right) return right.error();
    step.tool_poses = {*left, *right};
    const std::string frame = s.value("frame", "");
    const std::string frame_path = (base / frame).string();
    step.frame = cv::imread(frame_path, cv::IMREAD_COLOR);
    if (frame.empty() || step.frame.empty()) {
      return Error{cat(where, ".frame: '", frame, "' is not a readable image (", frame_path, ")")};
    }
    const vision::PinholeCamera& seen_by =
        is_two_gripper_view(step.kind) ? sequence.two_gripper_camera() : sequence.camera;
    if (step.frame.cols != seen_by.width || step.frame.rows != seen_by.height) {
      return Error{cat(where, ".frame: ", step.frame.cols, "×", step.frame.rows, ", the camera is ",
                       seen_by.width, "×", seen_by.height)};
    }
    if (s.contains("right_frame")) {
      const auto& name = s["right_frame"];
      if (!sequence.right_camera) {
        return Error{cat(where, ".right_frame: given, but the file has no right_camera")};
      }
      if (is_two_gripper_view(step.kind)) {
        return Error{cat(where, ".right_frame: the two-gripper view has no right frame")};
      }
      const std::string right_name = name.is_string() ? name.get<std::string>() : "";
      const std::string right_path = (base / right_name).string();
      if (!right_name.empty()) step.right_frame = cv::imread(right_path, cv::IMREAD_COLOR);
      if (step.right_frame.empty()) {
        return Error{cat(where, ".right_frame: ", name.dump(), " is not a readable image (",
                         right_path, ")")};
      }
      const vision::PinholeCamera& right = *sequence.right_camera;
      if (step.right_frame.cols != right.width || step.right_frame.rows != right.height) {
        return Error{cat(where, ".right_frame: ", step.right_frame.cols, "×", step.right_frame.rows,
                         ", the right camera is ", right.width, "×", right.height)};
      }
    }
    sequence.steps.push_back(std::move(step));
  }
  return sequence;
}

const char* to_string(BeliefUpdate update) {
  switch (update) {
    case BeliefUpdate::lowest_point_regrasp:
      return "lowest-point regrasp";
    case BeliefUpdate::height:
      return "height";
    case BeliefUpdate::second_grasp:
      return "second grasp";
    case BeliefUpdate::two_gripper_view:
      return "two-gripper view";
    case BeliefUpdate::release:
      return "release";
  }
  return "?";
}

Result<ReplayOutcome> replay(const ObservationSequence& sequence, estimate::Estimator& estimator,
                             bool stop_before_view, const AfterUpdate& after_update) {
  ReplayOutcome outcome;
  const auto updated = [&](size_t k, BeliefUpdate update) {
    if (after_update) after_update(k, update, estimator);
  };
  for (size_t k = 0; k < sequence.steps.size(); ++k) {
    const ObservedStep& step = sequence.steps[k];
    const int holder = step.holding == estimate::Gripper::left ? 0 : 1;
    if (step.kind == StepKind::lowest_point_regrasp) {
      if (auto s = estimator.lowest_point_regrasp(); !s) {
        return Error{cat("step ", k + 1, ": ", s.error().message)};
      }
      updated(k, BeliefUpdate::lowest_point_regrasp);
    }
    if (step.kind == StepKind::release_and_hang) {
      if (auto s =
              estimator.release(step.holding == estimate::Gripper::left ? estimate::Gripper::right
                                                                        : estimate::Gripper::left);
          !s) {
        return Error{cat("step ", k + 1, ": ", s.error().message)};
      }
      updated(k, BeliefUpdate::release);
    }
    if (!is_two_gripper_view(step.kind)) {
      const std::array<Eigen::Isometry3d, 1> other{step.tool_poses[1 - holder]};
      auto height =
          estimator.observe_height(sequence.height_frames(step), step.tool_poses[holder], other);
      if (!height) return Error{cat("step ", k + 1, ": ", height.error().message)};
      updated(k, BeliefUpdate::height);
      continue;
    }
    const Status grasped =
        step.kind == StepKind::second_grasp_and_spread
            ? estimator.second_grasp(step.holding)
            : estimator.second_grasp_below(
                  step.holding, estimate::BelowHolderGrasp{.depth_m = step.below_holder_depth_m});
    if (!grasped) return Error{cat("step ", k + 1, ": ", grasped.error().message)};
    updated(k, BeliefUpdate::second_grasp);
    outcome.states_before_view = estimator.belief().live_state_count();
    // The last view's belief is what stop_before_view hands back.
    const bool last_view =
        std::none_of(sequence.steps.begin() + std::ptrdiff_t(k) + 1, sequence.steps.end(),
                     [](const ObservedStep& later) { return is_two_gripper_view(later.kind); });
    if (stop_before_view && last_view) return outcome;
    auto stats = estimator.observe_two_gripper_view(sequence.two_gripper_camera(), step.frame,
                                                    step.tool_poses[0], step.tool_poses[1]);
    if (!stats) return Error{cat("step ", k + 1, ": two-gripper view: ", stats.error().message)};
    updated(k, BeliefUpdate::two_gripper_view);
    outcome.contour = *stats;
  }
  return outcome;
}

}  // namespace unfurl::eval
