// Typed reads from a parsed YAML document for our configuration files (firmware-config/*.yaml):
// every error names where, as DESIGN.md asks — "file:LINE: field: what, got value".
//
// Example usage:
//   YamlReader reader("firmware-config/pr2.yaml");
//   auto table = reader.child(root, "", "table");
//   if (!table) return table.error();
//   auto centre = reader.vector3((*table)["center_m"], "table.center_m");
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "unfurl/core/result.hpp"

namespace unfurl {

class YamlReader {
 public:
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  // Parses a whole document that must be a mapping: "source:LINE: not valid YAML: …", or
  // "source: expected <what>" for anything but a mapping.
  static Result<YAML::Node> parse_mapping(const std::string& yaml_text, const std::string& source,
                                          const std::string& what);
  const std::string& source() const { return source_; }

  // "file:LINE: " (yaml-cpp's 0-based line made 1-based), just "file: " when unknown.
  std::string where(const YAML::Node& node) const;
  // A node as an error message shows it: 'text', "a list of 3", "a mapping", "(nothing)".
  static std::string shown(const YAML::Node& node);
  Error error(const YAML::Node& node, const std::string& field, const std::string& what) const;

  // parent[key]; `parent_field` is the parent's dotted name ("" for the root).
  Result<YAML::Node> child(const YAML::Node& parent, const std::string& parent_field,
                           const std::string& key) const;
  // Refuses a non-mapping and any key not in `keys` (a misspelt field is never ignored).
  Status known_keys(const YAML::Node& node, const std::string& field,
                    std::initializer_list<std::string_view> keys) const;
  Result<double> number(const YAML::Node& node, const std::string& field) const;
  Result<bool> boolean(const YAML::Node& node, const std::string& field) const;
  Result<std::vector<double>> numbers(const YAML::Node& node, const std::string& field,
                                      std::size_t count) const;
  Result<Eigen::Vector3d> vector3(const YAML::Node& node, const std::string& field) const;

 private:
  std::string source_;
};

}  // namespace unfurl
