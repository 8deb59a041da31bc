#include "unfurl/garment/garment_spec.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <set>
#include <sstream>
#include <stdexcept>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/garment/outline.hpp"

namespace unfurl::garment {

namespace {

struct TypeInfo {
  GarmentType type;
  std::string_view name;
  std::vector<std::string> measurements;
  std::vector<std::string> landmarks;
};

const std::vector<std::string> kShirtLandmarks = {"left_shoulder", "right_shoulder", "neck",
                                                  "left_cuff",     "right_cuff",     "left_armpit",
                                                  "right_armpit",  "left_hem",       "right_hem"};
const std::vector<std::string> kPantsLandmarks = {"left_waist", "right_waist", "left_cuff",
                                                  "right_cuff", "crotch"};

const std::vector<TypeInfo>& type_table() {
  static const std::vector<TypeInfo> table = [] {
    std::vector<std::string> bodysuit = kShirtLandmarks;
    bodysuit.push_back("crotch");
    return std::vector<TypeInfo>{
        {GarmentType::towel,
         "towel",
         {"width_m", "length_m"},
         {"top_left", "top_right", "bottom_left", "bottom_right"}},
        {GarmentType::short_sleeve_shirt,
         "short_sleeve_shirt",
         {"chest_width_m", "body_length_m", "sleeve_length_m"},
         kShirtLandmarks},
        {GarmentType::long_sleeve_shirt,
         "long_sleeve_shirt",
         {"chest_width_m", "body_length_m", "sleeve_length_m"},
         kShirtLandmarks},
        {GarmentType::pants, "pants", {"waist_width_m", "outseam_m", "inseam_m"}, kPantsLandmarks},
        {GarmentType::skirt,
         "skirt",
         {"waist_width_m", "hem_width_m", "length_m"},
         {"left_waist", "right_waist", "left_hem", "right_hem"}},
        {GarmentType::infant_bodysuit,
         "infant_bodysuit",
         {"chest_width_m", "body_length_m", "sleeve_length_m"},
         bodysuit},
        {GarmentType::infant_pants,
         "infant_pants",
         {"waist_width_m", "outseam_m", "inseam_m"},
         kPantsLandmarks},
    };
  }();
  return table;
}

const TypeInfo& info(GarmentType type) {
  for (const auto& entry : type_table()) {
    if (entry.type == type) return entry;
  }
  throw std::logic_error("garment type missing from the type table");
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

std::string known_types() {
  std::string out;
  for (const auto& entry : type_table()) out += cat(out.empty() ? "" : ", ", entry.name);
  return out;
}

// "file:LINE: " with yaml-cpp's 0-based line made 1-based; just "file: " when unknown.
std::string where(const std::string& source, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return cat(source, ": ");
  return cat(source, ":", mark.line + 1, ": ");
}

bool valid_id(const std::string& id) {
  return !id.empty() && std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
           c == '+';
  });
}

// Everything that does not need the YAML nodes: shared by parse_garment and make_variant.
Status check_values(const GarmentSpec& spec) {
  const TypeInfo& type = info(spec.type);
  // Unknown names first: a misspelt name is the likelier cause of a "missing" one.
  for (const auto& [name, value] : spec.measurements_m) {
    if (std::find(type.measurements.begin(), type.measurements.end(), name) ==
        type.measurements.end()) {
      return Error{cat(spec.source, ": measurements.", name, ": not a measurement of type ",
                       type.name, " (it takes ", join(type.measurements), ")")};
    }
  }
  for (const auto& name : type.measurements) {
    const auto it = spec.measurements_m.find(name);
    if (it == spec.measurements_m.end()) {
      return Error{cat(spec.source, ": measurements.", name, ": missing (type ", type.name,
                       " takes ", join(type.measurements), ")")};
    }
    const double value = it->second;
    if (!std::isfinite(value) || value <= 0) {
      return Error{cat(spec.source, ": measurements.", name, ": must be a positive length in ",
                       "metres, got ", value)};
    }
    if (value > 3.0) {
      return Error{cat(spec.source, ": measurements.", name, ": ", value,
                       " m is not a garment measurement (values are metres; centimetres?)")};
    }
  }
  for (const auto& landmark : spec.desired) {
    if (std::find(type.landmarks.begin(), type.landmarks.end(), landmark) == type.landmarks.end()) {
      return Error{cat(spec.source, ": desired: unknown landmark '", landmark, "' for type ",
                       type.name, " (valid: ", join(type.landmarks), ")")};
    }
  }
  if (spec.desired[0] == spec.desired[1]) {
    return Error{cat(spec.source, ": desired: needs two different landmarks, got '",
                     spec.desired[0], "' twice")};
  }
  if (auto outline = make_outline(spec); !outline) return outline.error();
  return {};
}

Result<GarmentSpec> from_yaml(const YAML::Node& root, const std::string& source) {
  if (!root.IsMap()) {
    return Error{
        cat(where(source, root), "expected a mapping with id, type, measurements and ", "desired")};
  }
  static const std::set<std::string> known_keys = {"id", "type", "measurements", "desired",
                                                   "material"};
  for (const auto& entry : root) {
    const std::string key = entry.first.Scalar();
    if (!known_keys.count(key)) {
      return Error{cat(where(source, entry.first), key,
                       ": unknown field (known: id, type, measurements, desired, material)")};
    }
  }
  GarmentSpec spec;
  spec.source = source;

  const YAML::Node id = root["id"];
  if (!id) return Error{cat(source, ": id: missing")};
  if (!id.IsScalar() || !valid_id(id.Scalar())) {
    return Error{cat(where(source, id), "id: must be a non-empty name of letters, digits and ",
                     "_ . + -, got '", id.IsScalar() ? id.Scalar() : "(not a scalar)", "'")};
  }
  spec.id = id.Scalar();

  const YAML::Node type = root["type"];
  if (!type) return Error{cat(source, ": type: missing (known: ", known_types(), ")")};
  const auto parsed_type = type.IsScalar() ? parse_garment_type(type.Scalar()) : std::nullopt;
  if (!parsed_type) {
    return Error{cat(where(source, type), "type: unknown garment type '",
                     type.IsScalar() ? type.Scalar() : "(not a scalar)",
                     "' (known: ", known_types(), ")")};
  }
  spec.type = *parsed_type;
  const TypeInfo& type_info = info(spec.type);

  const YAML::Node measurements = root["measurements"];
  if (!measurements) {
    return Error{cat(source, ": measurements: missing (a ", type_info.name, " needs ",
                     join(type_info.measurements), ")")};
  }
  if (!measurements.IsMap()) {
    return Error{cat(where(source, measurements), "measurements: expected a mapping of ",
                     join(type_info.measurements), " to metres")};
  }
  for (const auto& entry : measurements) {
    const std::string name = entry.first.Scalar();
    const YAML::Node value = entry.second;
    double metres = 0;
    if (!value.IsScalar() || !YAML::convert<double>::decode(value, metres)) {
      return Error{cat(where(source, value), "measurements.", name, ": expected a number of ",
                       "metres, got '", value.IsScalar() ? value.Scalar() : "(not a scalar)", "'")};
    }
    if (spec.measurements_m.count(name)) {
      return Error{cat(where(source, entry.first), "measurements.", name, ": given twice")};
    }
    spec.measurements_m[name] = metres;
  }

  const YAML::Node desired = root["desired"];
  if (!desired) {
    return Error{cat(source, ": desired: missing (two of ", join(type_info.landmarks), ")")};
  }
  if (!desired.IsSequence() || desired.size() != 2 || !desired[0].IsScalar() ||
      !desired[1].IsScalar()) {
    return Error{cat(where(source, desired), "desired: expected a list of two landmarks, e.g. [",
                     type_info.landmarks[0], ", ", type_info.landmarks[1], "]")};
  }
  spec.desired = {desired[0].Scalar(), desired[1].Scalar()};

  if (const YAML::Node material = root["material"]) {
    if (!material.IsScalar()) {
      return Error{cat(where(source, material), "material: expected free text (a string)")};
    }
    spec.material = material.Scalar();
  }

  if (auto status = check_values(spec); !status) return status.error();
  return spec;
}

std::string format_delta(double delta_m) {
  std::ostringstream out;
  out << std::showpos << std::fixed;
  // Two decimals (centimetres) unless that would merge two different variants.
  int digits = 2;
  while (digits < 6 && std::abs(std::round(delta_m * std::pow(10, digits)) -
                                delta_m * std::pow(10, digits)) > 1e-6) {
    ++digits;
  }
  out << std::setprecision(digits) << delta_m;
  return out.str();
}

}  // namespace

std::string_view to_string(GarmentType type) {
  return info(type).name;
}

std::optional<GarmentType> parse_garment_type(std::string_view name) {
  for (const auto& entry : type_table()) {
    if (entry.name == name) return entry.type;
  }
  return std::nullopt;
}

const std::vector<GarmentType>& all_garment_types() {
  static const std::vector<GarmentType> types = [] {
    std::vector<GarmentType> out;
    for (const auto& entry : type_table()) out.push_back(entry.type);
    return out;
  }();
  return types;
}

const std::vector<std::string>& measurement_names(GarmentType type) {
  return info(type).measurements;
}

const std::vector<std::string>& landmark_names(GarmentType type) {
  return info(type).landmarks;
}

Result<GarmentSpec> parse_garment(std::string_view yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::ParserException& e) {
    return Error{
        cat(source, ":", e.mark.line + 1, ":", e.mark.column + 1, ": YAML syntax error: ", e.msg)};
  }
  if (!root || root.IsNull()) return Error{cat(source, ": empty document")};
  try {
    return from_yaml(root, source);
  } catch (const YAML::Exception& e) {
    // Shapes from_yaml did not foresee (e.g. a mapping used as a key) still name the file.
    return Error{cat(source, ":", e.mark.line + 1, ": ", e.msg)};
  }
}

Result<GarmentSpec> load_garment(const std::string& path) {
  auto text = read_file(path);
  if (!text) return Error{cat(path, ": cannot read: ", text.error().message)};
  return parse_garment(*text, path);
}

Result<std::vector<GarmentSpec>> load_garment_dir(const std::string& dir) {
  std::error_code ec;
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") {
      paths.push_back(entry.path().string());
    }
  }
  if (ec) return Error{cat(dir, ": cannot list garments: ", ec.message())};
  if (paths.empty()) return Error{cat(dir, ": no *.yaml garment files")};
  std::sort(paths.begin(), paths.end());
  std::vector<GarmentSpec> specs;
  std::map<std::string, std::string> id_to_path;
  for (const auto& path : paths) {
    auto spec = load_garment(path);
    if (!spec) return spec.error();
    if (auto [it, inserted] = id_to_path.emplace(spec->id, path); !inserted) {
      return Error{cat(path, ": id: '", spec->id, "' is already used by ", it->second)};
    }
    specs.push_back(std::move(spec).value());
  }
  return specs;
}

Result<GarmentSpec> make_variant(const GarmentSpec& spec, const std::string& field,
                                 double delta_m) {
  const auto& names = measurement_names(spec.type);
  if (std::find(names.begin(), names.end(), field) == names.end()) {
    return Error{cat(spec.source, ": variant: '", field, "' is not a measurement of a ",
                     to_string(spec.type), " (it takes ", join(names), ")")};
  }
  if (!std::isfinite(delta_m)) {
    return Error{cat(spec.source, ": variant: ", field, ": delta is not finite")};
  }
  GarmentSpec variant = spec;
  variant.measurements_m[field] += delta_m;
  variant.id = cat(spec.id, "+", field, format_delta(delta_m));
  variant.source = cat(spec.source, " (variant ", field, format_delta(delta_m), ")");
  if (auto status = check_values(variant); !status) return status.error();
  return variant;
}

}  // namespace unfurl::garment
