// A garment as the user describes it (§VII-A: "the user measures three dimensions on the garment,
// identifies the clothing type"): its type, tape measurements in metres and the two landmarks
// of its desired configuration. The file schema (garments/*.yaml) is documented, with one
// example per type, in docs/garments.md.
//
// Contract: a GarmentSpec returned by load_garment / parse_garment / make_variant is valid — its
// type is known, it has exactly the measurements of its type, each finite and in (0, 3] m, its
// desired landmarks are two distinct landmarks of the type, and make_outline() succeeds on it.
// Every failure is an Error whose message starts with the file name (or the `source` given) and
// names the field.
//
// Example usage:
//   auto spec = load_garment("garments/test/tshirt_m.yaml");
//   if (!spec) { log::error(spec.error().message); return 1; }
//   auto wider = make_variant(*spec, "chest_width_m", +0.10);  // §VII-B, experiment 2
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "unfurl/core/result.hpp"

namespace unfurl::garment {

enum class GarmentType {
  towel,               // rectangle, held by two corners
  short_sleeve_shirt,  // t-shirt
  long_sleeve_shirt,   // sweater, long-sleeved shirt
  pants,               // trousers, jeans and shorts (an inseam of any length)
  skirt,               // a trapezoid from waist to hem
  infant_bodysuit,     // short-sleeved body with a crotch flap
  infant_pants,        // like pants, with an infant's proportions
};

std::string_view to_string(GarmentType type);
std::optional<GarmentType> parse_garment_type(std::string_view name);
const std::vector<GarmentType>& all_garment_types();

// The measurement names a type takes (all end in _m), in the order the documentation lists them.
const std::vector<std::string>& measurement_names(GarmentType type);
// The named outline points of a type, which `desired` may use.
const std::vector<std::string>& landmark_names(GarmentType type);

struct GarmentSpec {
  std::string id;  // unique within a catalogue; [A-Za-z0-9_.+-]+
  GarmentType type = GarmentType::towel;
  std::map<std::string, double> measurements_m;  // exactly measurement_names(type)
  std::array<std::string, 2> desired;            // two distinct landmark names
  std::string material;                          // free-text notes, may be empty
  std::string source;                            // the file it came from, for messages

  // Programmer error (throws std::out_of_range) when `name` is not a measurement of the type.
  double measurement_m(const std::string& name) const { return measurements_m.at(name); }
};

// Parses one garment document; `source` names it in every message.
Result<GarmentSpec> parse_garment(std::string_view yaml_text, const std::string& source);
Result<GarmentSpec> load_garment(const std::string& path);
// Every *.yaml file in `dir` (not recursive), sorted by file name. Fails on the first bad file,
// on an empty directory and on two files with the same id.
Result<std::vector<GarmentSpec>> load_garment_dir(const std::string& dir);

// The same garment with one measurement changed by `delta_m` (the paper's experiment 2 uses
// ±0.10 m). The id gets the suffix "+<field><signed delta>", e.g. "tshirt_m+chest_width_m+0.10".
// Fails when `field` is not a measurement of the type or the result is not a valid garment.
Result<GarmentSpec> make_variant(const GarmentSpec& spec, const std::string& field, double delta_m);

}  // namespace unfurl::garment
