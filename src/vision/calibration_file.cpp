// Reading firmware-config/camera.yaml (the format is described at the top of that file).
#include <yaml-cpp/yaml.h>

#include <Eigen/SVD>
#include <cmath>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/core/yaml_reader.hpp"
#include "unfurl/vision/camera_model.hpp"

namespace unfurl::vision {

namespace {

// Rotations in the file are written with ~16 digits; 1e-6 accepts rounding to 7 and still
// catches a mistyped entry (which is off by far more).
constexpr double kOrthonormalTolerance = 1e-6;

class Reader : public YamlReader {
 public:
  using YamlReader::YamlReader;

  Result<PinholeCamera> camera(const YAML::Node& node, const std::string& name) const {
    if (auto status = known_keys(
            node, name,
            {"width_px", "height_px", "fx_px", "fy_px", "cx_px", "cy_px", "world_from_camera"});
        !status) {
      return status.error();
    }
    PinholeCamera camera;
    for (const auto& [key, out] : {std::pair<const char*, int*>{"width_px", &camera.width},
                                   std::pair<const char*, int*>{"height_px", &camera.height}}) {
      auto node_of = child(node, name, key);
      if (!node_of) return node_of.error();
      auto value = number(*node_of, cat(name, ".", key));
      if (!value) return value.error();
      if (*value < 1 || *value > 100000 || *value != std::floor(*value)) {
        return Error{cat(where(*node_of), name, ".", key,
                         ": must be a positive whole number of pixels, got ", *value)};
      }
      *out = static_cast<int>(*value);
    }
    for (const auto& [key, out] : {std::pair<const char*, double*>{"fx_px", &camera.fx},
                                   std::pair<const char*, double*>{"fy_px", &camera.fy}}) {
      auto node_of = child(node, name, key);
      if (!node_of) return node_of.error();
      auto value = number(*node_of, cat(name, ".", key));
      if (!value) return value.error();
      if (*value <= 0) {
        return Error{cat(where(*node_of), name, ".", key,
                         ": must be a positive focal length in pixels, got ", *value)};
      }
      *out = *value;
    }
    for (const auto& [key, out, size] :
         {std::tuple<const char*, double*, int>{"cx_px", &camera.cx, camera.width},
          std::tuple<const char*, double*, int>{"cy_px", &camera.cy, camera.height}}) {
      auto node_of = child(node, name, key);
      if (!node_of) return node_of.error();
      auto value = number(*node_of, cat(name, ".", key));
      if (!value) return value.error();
      if (*value < -0.5 || *value > size - 0.5) {
        return Error{cat(where(*node_of), name, ".", key, ": the principal point must lie in the ",
                         "image [-0.5, ", size - 0.5, "], got ", *value)};
      }
      *out = *value;
    }

    const std::string pose_field = name + ".world_from_camera";
    auto pose = child(node, name, "world_from_camera");
    if (!pose) return pose.error();
    if (auto status = known_keys(*pose, pose_field, {"rotation", "translation_m"}); !status) {
      return status.error();
    }
    auto translation_node = child(*pose, pose_field, "translation_m");
    if (!translation_node) return translation_node.error();
    auto translation = vector3(*translation_node, pose_field + ".translation_m");
    if (!translation) return translation.error();

    auto rotation_node = child(*pose, pose_field, "rotation");
    if (!rotation_node) return rotation_node.error();
    const std::string rotation_field = pose_field + ".rotation";
    if (!rotation_node->IsSequence() || rotation_node->size() != 3) {
      return Error{cat(where(*rotation_node), rotation_field,
                       ": expected 3 rows of 3 numbers (world_from_camera, row-major)")};
    }
    Eigen::Matrix3d rotation;
    for (int row = 0; row < 3; ++row) {
      auto values = vector3((*rotation_node)[row], cat(rotation_field, "[", row, "]"));
      if (!values) return values.error();
      rotation.row(row) = values->transpose();
    }
    const double off =
        (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (off > kOrthonormalTolerance) {
      return Error{cat(where(*rotation_node), rotation_field, ": not orthonormal (|RᵀR − I| = ",
                       off, ", tolerance ", kOrthonormalTolerance, ")")};
    }
    if (rotation.determinant() < 0) {
      return Error{cat(where(*rotation_node), rotation_field,
                       ": is a reflection (determinant −1), not a rotation; a flipped axis?")};
    }
    // Remove the rounding of the printed digits: the nearest rotation (polar decomposition).
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(rotation,
                                                Eigen::ComputeFullU | Eigen::ComputeFullV);
    camera.world_from_camera = Eigen::Isometry3d::Identity();
    camera.world_from_camera.linear() = svd.matrixU() * svd.matrixV().transpose();
    camera.world_from_camera.translation() = *translation;
    return camera;
  }

  Result<Plane> plane(const YAML::Node& node, const std::string& name) const {
    if (auto status = known_keys(node, name, {"point_m", "normal"}); !status) return status.error();
    auto point_node = child(node, name, "point_m");
    if (!point_node) return point_node.error();
    auto point = vector3(*point_node, name + ".point_m");
    if (!point) return point.error();
    auto normal_node = child(node, name, "normal");
    if (!normal_node) return normal_node.error();
    auto normal = vector3(*normal_node, name + ".normal");
    if (!normal) return normal.error();
    if (normal->norm() < 1e-9) {
      return Error{cat(where(*normal_node), name, ".normal: must not be zero")};
    }
    Plane out{*point, normal->normalized()};
    if (out.normal.z() < 0) out.normal = -out.normal;  // the header promises "pointing up"
    return out;
  }
};

}  // namespace

Result<CameraCalibration> load_camera_calibration(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  YAML::Node root;
  try {
    root = YAML::Load(*text);
  } catch (const YAML::Exception& error) {
    return Error{cat(path, ":", error.mark.line + 1, ": not valid YAML: ", error.msg)};
  }
  const Reader reader(path);
  if (!root.IsMap()) return Error{cat(path, ": expected a mapping with left, right and table")};
  if (auto status = reader.known_keys(root, "", {"left", "right", "table"}); !status) {
    return status.error();
  }
  CameraCalibration calibration;
  for (const auto& [key, out] :
       {std::pair<const char*, PinholeCamera*>{"left", &calibration.stereo.left},
        std::pair<const char*, PinholeCamera*>{"right", &calibration.stereo.right}}) {
    const YAML::Node node = root[key];
    if (!node) return Error{cat(path, ": ", key, ": missing")};
    auto camera = reader.camera(node, key);
    if (!camera) return camera.error();
    *out = *camera;
  }
  const PinholeCamera& left = calibration.stereo.left;
  const PinholeCamera& right = calibration.stereo.right;
  const Eigen::Vector3d offset_in_left =
      left.world_from_camera.linear().transpose() * (right.centre_m() - left.centre_m());
  const YAML::Node right_translation = root["right"]["world_from_camera"]["translation_m"];
  if (offset_in_left.norm() < 1e-3) {
    return Error{cat(reader.where(right_translation),
                     "right.world_from_camera.translation_m: the two cameras coincide (baseline ",
                     offset_in_left.norm(), " m)")};
  }
  if (offset_in_left.x() <= 0) {
    return Error{cat(reader.where(right_translation),
                     "right.world_from_camera.translation_m: the right camera must lie along the "
                     "left camera's +x (image right), but it is at x = ",
                     offset_in_left.x(),
                     " m in the left camera's frame (left and right swapped?)")};
  }
  const YAML::Node table = root["table"];
  if (!table) return Error{cat(path, ": table: missing")};
  auto plane = reader.plane(table, "table");
  if (!plane) return plane.error();
  calibration.table = *plane;
  return calibration;
}

Result<StereoRig> load_stereo_calibration(const std::string& path) {
  auto calibration = load_camera_calibration(path);
  if (!calibration) return calibration.error();
  return calibration->stereo;
}

Result<Plane> load_table_plane(const std::string& path) {
  auto calibration = load_camera_calibration(path);
  if (!calibration) return calibration.error();
  return calibration->table;
}

}  // namespace unfurl::vision
