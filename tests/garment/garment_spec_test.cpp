#include "unfurl/garment/garment_spec.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "unfurl/garment/garment_mesh.hpp"

namespace unfurl::garment {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr const char* kShirt = R"(id: shirt
type: short_sleeve_shirt
measurements:
  chest_width_m: 0.52
  body_length_m: 0.72
  sleeve_length_m: 0.20
desired: [left_shoulder, right_shoulder]
)";

class GarmentFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/unfurl-garment-test-XXXXXX";
    dir_ = mkdtemp(pattern);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }
  // Writes `text` and expects load_garment to fail with the path and every `needle` in the message.
  std::string load_error(const std::string& text) {
    const std::string path = write("bad.yaml", text);
    auto spec = load_garment(path);
    EXPECT_FALSE(spec) << "loaded:\n" << text;
    if (spec) return "";
    EXPECT_THAT(spec.error().message, HasSubstr(path));
    return spec.error().message;
  }

  std::filesystem::path dir_;
};

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST_F(GarmentFiles, LoadsAValidFile) {
  auto spec = load_garment(write("shirt.yaml", kShirt));
  ASSERT_TRUE(spec) << spec.error().message;
  EXPECT_EQ(spec->id, "shirt");
  EXPECT_EQ(spec->type, GarmentType::short_sleeve_shirt);
  EXPECT_DOUBLE_EQ(spec->measurement_m("chest_width_m"), 0.52);
  EXPECT_EQ(spec->desired[1], "right_shoulder");
  EXPECT_EQ(spec->material, "");
}

TEST_F(GarmentFiles, UnknownTypeListsTheKnownOnes) {
  const auto message = load_error(replace(kShirt, "short_sleeve_shirt", "poncho"));
  EXPECT_THAT(message, AllOf(HasSubstr("type"), HasSubstr("poncho"), HasSubstr("towel"),
                             HasSubstr("infant_bodysuit"), HasSubstr("skirt")));
}

TEST_F(GarmentFiles, MissingMeasurement) {
  const auto message = load_error(replace(kShirt, "  sleeve_length_m: 0.20\n", ""));
  EXPECT_THAT(message, AllOf(HasSubstr("measurements.sleeve_length_m"), HasSubstr("missing")));
}

TEST_F(GarmentFiles, NegativeAndZeroMeasurements) {
  EXPECT_THAT(load_error(replace(kShirt, "0.52", "-0.2")),
              AllOf(HasSubstr("measurements.chest_width_m"), HasSubstr("positive")));
  EXPECT_THAT(load_error(replace(kShirt, "0.72", "0")),
              AllOf(HasSubstr("measurements.body_length_m"), HasSubstr("positive")));
}

TEST_F(GarmentFiles, NonNumericMeasurementNamesLine) {
  const auto message = load_error(replace(kShirt, "0.52", "wide"));
  EXPECT_THAT(message, AllOf(HasSubstr("bad.yaml:4:"), HasSubstr("measurements.chest_width_m"),
                             HasSubstr("number"), HasSubstr("wide")));
  EXPECT_THAT(load_error(replace(kShirt, "0.52", "[0.52]")),
              HasSubstr("measurements.chest_width_m"));
  EXPECT_THAT(load_error(replace(kShirt, "0.52", ".nan")), HasSubstr("measurements.chest_width_m"));
}

TEST_F(GarmentFiles, CentimetresAreCaught) {
  EXPECT_THAT(load_error(replace(kShirt, "0.52", "52")),
              AllOf(HasSubstr("measurements.chest_width_m"), HasSubstr("centimetres")));
}

TEST_F(GarmentFiles, WrongMeasurementNamesForTheType) {
  // Pants measurements on a shirt: the first foreign name is reported with the right ones.
  const auto message = load_error(replace(kShirt, "chest_width_m", "waist_width_m"));
  EXPECT_THAT(message, AllOf(HasSubstr("measurements.waist_width_m"),
                             HasSubstr("not a measurement of type short_sleeve_shirt"),
                             HasSubstr("chest_width_m")));
  EXPECT_THAT(load_error(replace(kShirt, "  sleeve_length_m: 0.20\n",
                                 "  sleeve_length_m: 0.20\n  hood_m: 0.3\n")),
              HasSubstr("measurements.hood_m"));
}

TEST_F(GarmentFiles, DuplicateMeasurement) {
  EXPECT_THAT(load_error(replace(kShirt, "  sleeve_length_m: 0.20\n",
                                 "  sleeve_length_m: 0.20\n  sleeve_length_m: 0.21\n")),
              AllOf(HasSubstr("measurements.sleeve_length_m"), HasSubstr("twice")));
}

TEST_F(GarmentFiles, ImpossibleProportions) {
  constexpr const char* kPants = R"(id: pants
type: pants
measurements:
  waist_width_m: 0.41
  outseam_m: 1.04
  inseam_m: 0.81
desired: [left_waist, right_waist]
)";
  ASSERT_TRUE(load_garment(write("pants.yaml", kPants)));
  EXPECT_THAT(load_error(replace(kPants, "0.81", "1.10")),
              AllOf(HasSubstr("measurements.inseam_m"), HasSubstr("shorter than outseam_m")));
  EXPECT_THAT(load_error(replace(kPants, "0.81", "0.99")),
              AllOf(HasSubstr("measurements.inseam_m"), HasSubstr("rise")));
  EXPECT_THAT(load_error(replace(kShirt, "0.20", "0.10")),
              AllOf(HasSubstr("measurements.sleeve_length_m"), HasSubstr("too short")));
  EXPECT_THAT(load_error(replace(kShirt, "0.20", "0.45")),
              AllOf(HasSubstr("measurements.sleeve_length_m"), HasSubstr("longer than")));
  EXPECT_THAT(load_error(replace(kShirt, "0.72", "0.25")), HasSubstr("measurements.body_length_m"));
  constexpr const char* kSkirt = R"(id: skirt
type: skirt
measurements: {waist_width_m: 0.36, hem_width_m: 0.56, length_m: 0.55}
desired: [left_waist, right_waist]
)";
  ASSERT_TRUE(load_garment(write("skirt.yaml", kSkirt)));
  EXPECT_THAT(load_error(replace(kSkirt, "0.56", "0.30")), HasSubstr("measurements.hem_width_m"));
  EXPECT_THAT(load_error(replace(kSkirt, "0.56", "1.60")),
              AllOf(HasSubstr("measurements.hem_width_m"), HasSubstr("45°")));
}

TEST_F(GarmentFiles, UnknownDesiredLandmarkListsTheValidOnes) {
  const auto message = load_error(replace(kShirt, "right_shoulder]", "left_waist]"));
  EXPECT_THAT(message, AllOf(HasSubstr("desired"), HasSubstr("left_waist"), HasSubstr("left_cuff"),
                             HasSubstr("right_armpit")));
  EXPECT_THAT(load_error(replace(kShirt, "[left_shoulder, right_shoulder]", "[neck]")),
              HasSubstr("desired"));
  EXPECT_THAT(load_error(replace(kShirt, "right_shoulder]", "left_shoulder]")),
              AllOf(HasSubstr("desired"), HasSubstr("twice")));
}

TEST_F(GarmentFiles, YamlSyntaxErrorNamesTheLine) {
  const auto message = load_error(
      replace(kShirt, "[left_shoulder, right_shoulder]", "[left_shoulder, right_shoulder"));
  EXPECT_THAT(message, HasSubstr("YAML syntax error"));
  EXPECT_THAT(message, ::testing::ContainsRegex("bad\\.yaml:[0-9]+:[0-9]+:"));
  const auto tabs = load_error("id: x\nmeasurements:\n  a: 1\n b: 2\n");
  EXPECT_THAT(tabs, AllOf(HasSubstr("bad.yaml:4:"), HasSubstr("YAML syntax error")));
}

TEST_F(GarmentFiles, StructuralMistakes) {
  EXPECT_THAT(load_error(replace(kShirt, "id: shirt\n", "")), HasSubstr("id: missing"));
  EXPECT_THAT(load_error(replace(kShirt, "id: shirt", "id: my shirt")), HasSubstr("id:"));
  EXPECT_THAT(load_error(replace(kShirt, "type: short_sleeve_shirt\n", "")),
              HasSubstr("type: missing"));
  EXPECT_THAT(load_error(replace(kShirt, "desired:", "desire:")),
              AllOf(HasSubstr("desire"), HasSubstr("unknown field")));
  EXPECT_THAT(load_error(std::string(kShirt) + "material: {fabric: cotton}\n"),
              HasSubstr("material"));
  EXPECT_THAT(load_error("- just\n- a list\n"), HasSubstr("mapping"));
  EXPECT_THAT(load_error(""), HasSubstr("empty"));
}

TEST(GarmentSpec, MissingFileNamesIt) {
  auto spec = load_garment("/nonexistent/garment.yaml");
  ASSERT_FALSE(spec);
  EXPECT_THAT(spec.error().message, HasSubstr("/nonexistent/garment.yaml"));
}

TEST_F(GarmentFiles, DirectoryRejectsDuplicateIds) {
  write("a.yaml", kShirt);
  write("b.yaml", kShirt);
  auto specs = load_garment_dir(dir_);
  ASSERT_FALSE(specs);
  EXPECT_THAT(specs.error().message, AllOf(HasSubstr("b.yaml"), HasSubstr("already used")));
}

TEST(GarmentSpec, TypeNamesRoundTrip) {
  ASSERT_EQ(all_garment_types().size(), 7u);
  for (GarmentType type : all_garment_types()) {
    EXPECT_EQ(parse_garment_type(to_string(type)), type);
    EXPECT_GE(measurement_names(type).size(), 2u);
    EXPECT_GE(landmark_names(type).size(), 4u);
  }
  EXPECT_FALSE(parse_garment_type("Towel"));
}

TEST(GarmentSpec, VariantChangesExactlyOneMeasurement) {
  auto spec = parse_garment(kShirt, "shirt.yaml");
  ASSERT_TRUE(spec) << spec.error().message;
  auto wider = make_variant(*spec, "chest_width_m", +0.10);
  auto narrower = make_variant(*spec, "chest_width_m", -0.10);
  ASSERT_TRUE(wider) << wider.error().message;
  ASSERT_TRUE(narrower) << narrower.error().message;
  EXPECT_EQ(wider->id, "shirt+chest_width_m+0.10");
  EXPECT_EQ(narrower->id, "shirt+chest_width_m-0.10");
  EXPECT_EQ(make_variant(*spec, "sleeve_length_m", 0.015)->id, "shirt+sleeve_length_m+0.015");
  for (const auto& [name, value] : spec->measurements_m) {
    const double delta = name == "chest_width_m" ? 0.10 : 0.0;
    EXPECT_NEAR(wider->measurement_m(name) - value, delta, 1e-12) << name;
    EXPECT_NEAR(value - narrower->measurement_m(name), delta, 1e-12) << name;
  }
  EXPECT_EQ(wider->type, spec->type);
  EXPECT_EQ(wider->desired, spec->desired);

  // A wider shirt has a larger outline, so more triangles at the same bound.
  auto base_mesh = build_garment_mesh(*spec);
  auto wider_mesh = build_garment_mesh(*wider);
  auto narrower_mesh = build_garment_mesh(*narrower);
  ASSERT_TRUE(base_mesh && wider_mesh && narrower_mesh);
  EXPECT_GT(wider_mesh->outline.area_m2(), base_mesh->outline.area_m2() + 0.05);
  EXPECT_LT(narrower_mesh->outline.area_m2(), base_mesh->outline.area_m2() - 0.05);
  EXPECT_GT(wider_mesh->mesh.triangle_count(), base_mesh->mesh.triangle_count());
  EXPECT_LT(narrower_mesh->mesh.triangle_count(), base_mesh->mesh.triangle_count());
  // Triangles scale with area: the densities agree within 15%.
  const auto density = [](const GarmentMesh& g) {
    return g.mesh.triangle_count() / g.outline.area_m2();
  };
  EXPECT_NEAR(density(*wider_mesh) / density(*base_mesh), 1.0, 0.15);
}

TEST(GarmentSpec, VariantRejectsUnknownFieldAndImpossibleResult) {
  auto spec = parse_garment(kShirt, "shirt.yaml");
  ASSERT_TRUE(spec);
  auto unknown = make_variant(*spec, "inseam_m", 0.1);
  ASSERT_FALSE(unknown);
  EXPECT_THAT(unknown.error().message, AllOf(HasSubstr("shirt.yaml"), HasSubstr("inseam_m")));
  auto negative = make_variant(*spec, "sleeve_length_m", -0.25);
  ASSERT_FALSE(negative);
  EXPECT_THAT(negative.error().message,
              AllOf(HasSubstr("shirt.yaml"), HasSubstr("measurements.sleeve_length_m")));
}

// The shipped catalogue: every article loads and meshes; test and train are disjoint.
std::string garments_dir() {
  if (const char* root = std::getenv("UNFURL_GARMENTS")) return root;
  return "garments";
}

TEST(ShippedGarments, TestAndTrainLoadMeshAndAreDisjoint) {
  auto test = load_garment_dir(garments_dir() + "/test");
  auto train = load_garment_dir(garments_dir() + "/train");
  ASSERT_TRUE(test) << test.error().message;
  ASSERT_TRUE(train) << train.error().message;
  EXPECT_EQ(test->size(), 7u);
  EXPECT_GE(train->size(), 7u);
  std::set<std::string> test_ids;
  std::multiset<GarmentType> test_types;
  std::set<GarmentType> train_types;
  for (const auto& spec : *test) {
    test_ids.insert(spec.id);
    test_types.insert(spec.type);
  }
  for (const auto& spec : *train) {
    EXPECT_FALSE(test_ids.count(spec.id)) << spec.id << " is in both sets";
    train_types.insert(spec.type);
  }
  // The paper's test set: one of each adult type and two infant articles.
  for (GarmentType type : all_garment_types()) {
    EXPECT_EQ(test_types.count(type), 1u) << to_string(type);
    EXPECT_TRUE(train_types.count(type)) << to_string(type) << " missing from train";
  }
  // Train articles differ from every test article in some measurement.
  for (const auto& a : *train) {
    for (const auto& b : *test) EXPECT_FALSE(a.measurements_m == b.measurements_m) << a.id;
  }
  for (const auto* set : {&*test, &*train}) {
    for (const auto& spec : *set) {
      auto garment = build_garment_mesh(spec);
      ASSERT_TRUE(garment) << garment.error().message;
      EXPECT_TRUE(validate(garment->mesh, spec.id)) << spec.id;
    }
  }
}

}  // namespace
}  // namespace unfurl::garment
