#include "unfurl/core/yaml_reader.hpp"

#include <algorithm>
#include <cmath>

#include "unfurl/core/strings.hpp"

namespace unfurl {

Result<YAML::Node> YamlReader::parse_mapping(const std::string& yaml_text,
                                             const std::string& source, const std::string& what) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return Error{cat(source, e.mark.line >= 0 ? cat(":", e.mark.line + 1) : "",
                     ": not valid YAML: ", e.msg)};
  }
  if (!root || !root.IsMap()) return Error{cat(source, ": expected ", what)};
  return root;
}

std::string YamlReader::where(const YAML::Node& node) const {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return cat(source_, ": ");
  return cat(source_, ":", mark.line + 1, ": ");
}

std::string YamlReader::shown(const YAML::Node& node) {
  if (!node) return "(nothing)";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return cat("a list of ", node.size());
  if (node.IsMap()) return "a mapping";
  return "null";
}

Error YamlReader::error(const YAML::Node& node, const std::string& field,
                        const std::string& what) const {
  return Error{cat(where(node), field, ": ", what)};
}

Result<YAML::Node> YamlReader::child(const YAML::Node& parent, const std::string& parent_field,
                                     const std::string& key) const {
  const std::string field = parent_field.empty() ? key : parent_field + "." + key;
  if (!parent.IsMap()) return error(parent, parent_field, "expected a mapping");
  YAML::Node node = parent[key];
  if (!node) return Error{cat(where(parent), field, ": missing")};
  return node;
}

Status YamlReader::known_keys(const YAML::Node& node, const std::string& field,
                              std::initializer_list<std::string_view> keys) const {
  if (!node.IsMap()) return error(node, field, cat("expected a mapping, got ", shown(node)));
  for (const auto& entry : node) {
    const std::string key = entry.first.Scalar();
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      std::string list;
      for (std::string_view k : keys) list += cat(list.empty() ? "" : ", ", k);
      return error(entry.first, field.empty() ? key : field + "." + key,
                   cat("unknown field (known: ", list, ")"));
    }
  }
  return {};
}

Result<double> YamlReader::number(const YAML::Node& node, const std::string& field) const {
  double value = 0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
    return error(node, field, cat("expected a finite number, got ", shown(node)));
  }
  return value;
}

Result<bool> YamlReader::boolean(const YAML::Node& node, const std::string& field) const {
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
    return error(node, field, cat("expected true or false, got ", shown(node)));
  }
  return value;
}

Result<std::vector<double>> YamlReader::numbers(const YAML::Node& node, const std::string& field,
                                                std::size_t count) const {
  if (!node.IsSequence() || node.size() != count) {
    return error(node, field, cat("expected a list of ", count, " numbers, got ", shown(node)));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) {
    auto value = number(node[i], cat(field, "[", i, "]"));
    if (!value) return value.error();
    out.push_back(*value);
  }
  return out;
}

Result<Eigen::Vector3d> YamlReader::vector3(const YAML::Node& node,
                                            const std::string& field) const {
  auto values = numbers(node, field, 3);
  if (!values) return values.error();
  return Eigen::Vector3d((*values)[0], (*values)[1], (*values)[2]);
}

}  // namespace unfurl
